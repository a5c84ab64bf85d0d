#!/usr/bin/env python3
"""What amm.Env.step() costs over the C++ step it wraps (docs/PYTHON.md, "Speed").

    PYTHONPATH=build/python python3 examples/python/bench_step.py [--episodes 20] [--method M]

For each episode: a random policy's actions are recorded once; then the same episode
(same seed, environment and actions) is played (a) through env.step() from Python and
(b) by the C++ Episode alone (context() + step(), the work env.step() also does, timed in
C++ without the GIL). The difference per step is the cost of the Python layer: the
argument check and building the observation and info dicts of NumPy arrays. Best of
--repeat runs of each, so other processes on the machine disturb it less.

That difference of two ~100 us numbers is noisy on a loaded machine, so the script also
times the Python layer alone: building the same (obs, info) again one step before the
end of an episode (EnvCore.observe(): a call into C++ that does what step() does after
the C++ step; step() adds only the Python method around it and the integer check).
"""

import argparse
import time

import numpy as np

import amm


def record_actions(env, seed, k):
    rng = np.random.default_rng(seed)
    _, info = env.reset(seed=seed, options={"env": k})
    actions = []
    for _ in range(env.max_steps):
        allowed = np.flatnonzero(info["action_mask"])
        a = int(rng.choice(allowed)) if allowed.size else 0
        actions.append(a)
        _, _, _, truncated, info = env.step(a)
        if truncated:
            break
    return actions


def python_seconds(env, seed, k, actions):
    env.reset(seed=seed, options={"env": k})
    step = env.step
    t0 = time.perf_counter()
    for a in actions:
        step(a)
    return time.perf_counter() - t0


def timed(fn, n):
    t0 = time.perf_counter()
    for _ in range(n):
        fn()
    return time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default=None)
    ap.add_argument("--layout", default="circular")
    ap.add_argument("--method", default="lmd_rrt_axis_origin")
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()

    env = amm.Env(args.scenario, layout=args.layout, method=args.method)
    steps = 0
    py_total = native_total = 0.0
    for e in range(args.episodes):
        seed, k = 1000 + e, e % env.split_size
        actions = record_actions(env, seed, k)
        py = min(python_seconds(env, seed, k, actions) for _ in range(args.repeat))
        native = min(env._core.native_seconds(seed, k, actions) for _ in range(args.repeat))
        py_total += py
        native_total += native
        steps += len(actions)
    py_us, native_us = 1e6 * py_total / steps, 1e6 * native_total / steps

    # The layer alone: observe() rebuilds obs and info (and is a call into C++ like step()).
    n = 500
    core = env._core
    env.reset(seed=seed, options={"env": k})
    for a in actions[:-1]:  # one step before the end: a full local map, still running
        env.step(a)
    build = min(timed(core.observe, n) for _ in range(4 * args.repeat)) / n
    print(f"{args.method} on {env.layout}, {steps} steps over {args.episodes} episodes (best of {args.repeat}):")
    print(f"  env.step() from Python  {py_us:8.2f} us/step")
    print(f"  C++ Episode alone       {native_us:8.2f} us/step")
    print(f"  overhead of env.step()  {py_us - native_us:8.2f} us/step (the difference)")
    print(f"  building obs + info     {1e6 * build:8.2f} us/step (measured alone, with the call into C++)")


if __name__ == "__main__":
    main()
