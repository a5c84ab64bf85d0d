#!/usr/bin/env python3
"""A random agent in amm.Env: prints the detected poles after every step.

    PYTHONPATH=build/python python3 examples/python/random_agent.py [--seed S] [--layout L]

Each step picks uniformly among the executable actions (info["action_mask"]); the
reward is the number of poles seen for the first time (docs/PYTHON.md).
"""

import argparse

import numpy as np

import amm


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default=None, help="scenario YAML (default: the built-in quick scenario)")
    ap.add_argument("--layout", default="circular")
    ap.add_argument("--split", default="test", choices=["train", "test"])
    ap.add_argument("--env", type=int, default=None, help="environment of the split (default: drawn from the seed)")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()

    env = amm.Env(args.scenario, layout=args.layout, split=args.split, method="random")
    options = None if args.env is None else {"env": args.env}
    obs, info = env.reset(seed=args.seed, options=options)
    rng = np.random.default_rng(args.seed)
    print(f"{env!r}, environment {info['env']}: {info['poles']} poles")
    print(f"step   0: detected {info['detected']:4d} ({100 * info['detected'] / info['poles']:5.1f} %)")
    total = 0.0
    while True:
        allowed = np.flatnonzero(info["action_mask"])
        action = int(rng.choice(allowed)) if allowed.size else 0  # nothing executable: the robot stays
        obs, reward, terminated, truncated, info = env.step(action)
        total += reward
        pct = 100 * info["detected"] / info["poles"]
        print(f"step {info['step']:3d}: action {action:2d}, reward {reward:3.0f}, "
              f"detected {info['detected']:4d} ({pct:5.1f} %), {info['landmarks']} landmarks in the local map")
        if terminated or truncated:
            break
    print(f"total reward {total:.0f}")


if __name__ == "__main__":
    main()
