#!/usr/bin/env python3
"""MaskablePPO (sb3-contrib) on amm/Road-v0, CPU: train, then compare with random.

    python3 examples/python/train_maskable_ppo.py [--steps 20000] [--seed 0] [--out model.zip]

The environment is used as it is: flat float32 observations for an MLP, masks from
env.action_masks(), no wrapper of our own (docs/PYTHON.md, "Stable-Baselines3").
"""
import argparse

import gymnasium as gym
import numpy as np
from sb3_contrib import MaskablePPO

import amm  # registers amm/Circular-v0, amm/Road-v0, amm/Rectangular-v0

p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("--steps", type=int, default=20000)
p.add_argument("--seed", type=int, default=0)
p.add_argument("--episodes", type=int, default=10, help="test episodes per policy")
p.add_argument("--out", help="save the trained model here (.zip)")
args = p.parse_args()

env = gym.make("amm/Road-v0", split="train", obs_mode="flat")
model = MaskablePPO("MlpPolicy", env, n_steps=500, batch_size=100, seed=args.seed, device="cpu", verbose=0)
model.learn(total_timesteps=args.steps)
if args.out:
    model.save(args.out)

test = gym.make("amm/Road-v0", split="test", obs_mode="flat")
for name, act in [("maskable_ppo", lambda o, i: model.predict(o, action_masks=test.unwrapped.action_masks(), deterministic=True)[0]),
                  ("random", amm.policies.random(test, seed=args.seed))]:
    detected = []
    for k in range(args.episodes):
        obs, info = test.reset(seed=1000 + k)  # the same start poses for both policies
        done = False
        while not done:
            obs, reward, terminated, truncated, info = test.step(act(obs, info))
            done = terminated or truncated
        detected.append(100.0 * info["detected"] / info["poles"])
    print(f"{name}: detected {np.mean(detected):.1f} % at t = {info['step']} (mean of {args.episodes} test episodes)")
