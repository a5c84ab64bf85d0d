#!/usr/bin/env python3
"""Tabular Q-learning on the local map descriptor (obs["lmd_bits"]), in NumPy.

    PYTHONPATH=build/python python3 examples/python/q_learning.py [--train-envs 100] [--epochs 2]

Trains one episode per training environment (epsilon-greedy over the executable
actions, reward = newly detected poles), then plays every test environment greedily and
with the random policy from the same start poses (same seeds) and prints the detected
poles of both. The state is the first --bits bits of the 64-bit descriptor (bits of its
positive half: signs of random projections of which cells around the ICS hold a
landmark), so the table has 2^bits rows of 24 actions. All the simulation is amm's C++; this file is the learner.
"""

import argparse
import time

import numpy as np

import amm


def state_of(obs, bits, weights):
    return int(obs["lmd_bits"][:bits] @ weights)


def masked_argmax(q, mask, rng):
    allowed = np.flatnonzero(mask)
    if allowed.size == 0:
        return 0  # nothing executable: the robot stays whatever the action
    best = allowed[q[allowed] == q[allowed].max()]
    return int(rng.choice(best))


def run_episode(env, seed, k, policy, q, bits, weights, rng, alpha=0.0, gamma=0.9, epsilon=0.0, learn=False):
    obs, info = env.reset(seed=seed, options={"env": k})
    s = state_of(obs, bits, weights)
    while True:
        mask = info["action_mask"]
        if policy == "random" or rng.random() < epsilon:
            allowed = np.flatnonzero(mask)
            a = int(rng.choice(allowed)) if allowed.size else 0
        else:
            a = masked_argmax(q[s], mask, rng)
        obs, r, terminated, truncated, info = env.step(a)
        s2 = state_of(obs, bits, weights)
        if learn and mask.any():
            nxt = info["action_mask"]
            target = r if (terminated or truncated or not nxt.any()) else r + gamma * q[s2][nxt].max()
            q[s, a] += alpha * (target - q[s, a])
        s = s2
        if terminated or truncated:
            return 100.0 * info["detected"] / info["poles"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default=None, help="scenario YAML (default: the built-in quick scenario)")
    ap.add_argument("--layout", default="circular")
    ap.add_argument("--train-envs", type=int, default=100)
    ap.add_argument("--test-envs", type=int, default=None, help="default: all of the test split")
    ap.add_argument("--epochs", type=int, default=2)
    ap.add_argument("--bits", type=int, default=12)
    ap.add_argument("--alpha", type=float, default=0.2)
    ap.add_argument("--gamma", type=float, default=0.9)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()

    t0 = time.perf_counter()
    train = amm.Env(args.scenario, layout=args.layout, split="train", method="lmd_code")
    test = amm.Env(args.scenario, layout=args.layout, split="test", method="lmd_code")
    n_train = min(args.train_envs, train.split_size)
    n_test = test.split_size if args.test_envs is None else min(args.test_envs, test.split_size)
    weights = (1 << np.arange(args.bits)).astype(np.int64)
    q = np.zeros((1 << args.bits, train.num_actions))
    rng = np.random.default_rng(args.seed)

    steps = 0
    for epoch in range(args.epochs):
        for k in range(n_train):
            episode = epoch * n_train + k
            epsilon = 1.0 / (0.05 * episode + 1.0)
            run_episode(train, args.seed * 1000003 + episode, k, "q", q, args.bits, weights, rng,
                        alpha=args.alpha, gamma=args.gamma, epsilon=epsilon, learn=True)
            steps += train.max_steps
    t_train = time.perf_counter() - t0
    visited = int((q != 0).any(axis=1).sum())
    print(f"trained on {n_train} training environments x {args.epochs} epochs ({steps} steps) in {t_train:.1f} s; "
          f"{visited} of {q.shape[0]} states visited")

    results = {"q-learning": [], "random": []}
    for k in range(n_test):
        for policy in results:
            # The same seed: both policies start test environment k from the same pose.
            results[policy].append(run_episode(test, 777 + k, k, "q" if policy != "random" else "random", q,
                                               args.bits, weights, np.random.default_rng(k)))
    for policy, pct in results.items():
        print(f"test detection at the last step, {policy:>10}: {np.mean(pct):6.2f} % "
              f"(mean over {n_test} test environments)")
    print(f"total {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    main()
