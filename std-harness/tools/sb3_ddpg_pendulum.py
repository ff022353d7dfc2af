#!/usr/bin/env python3
"""Stable-Baselines3's DDPG on Pendulum-v1 with RL-Zoo's hyperparameters
(rl_zoo3/hyperparams/ddpg.yml: 20,000 steps, [400, 300], batch 256, replay
200,000, learning starts 10,000, Gaussian noise 0.1, learning rate 1e-3,
gamma 0.98, one gradient step per environment step), timed the way
`rlcore-harness bench-ac --agent ddpg --preset zoo` times rlcore: the
training call only, process CPU time and wall time.

Usage (pip install stable-baselines3 "gymnasium[classic-control]==1.4.0"):
    python3 std-harness/tools/sb3_ddpg_pendulum.py [--threads N] [--seed S]

--threads sets torch's intra-op threads (1 for a one-core comparison with
rlcore, whose core is single-threaded; torch's default is every core).
"""
import argparse
import time

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import DDPG
from stable_baselines3.common.noise import NormalActionNoise


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--threads", type=int, default=0)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--steps", type=int, default=20_000)
    args = parser.parse_args()
    if args.threads > 0:
        torch.set_num_threads(args.threads)
    env = gym.make("Pendulum-v1")
    actions = env.action_space.shape[0]
    model = DDPG(
        "MlpPolicy", env, gamma=0.98, buffer_size=200_000, learning_starts=10_000,
        batch_size=256, learning_rate=1e-3, train_freq=1, gradient_steps=1,
        action_noise=NormalActionNoise(np.zeros(actions), 0.1 * np.ones(actions)),
        policy_kwargs={"net_arch": [400, 300]}, seed=args.seed, device="cpu", verbose=0)
    wall, cpu = time.perf_counter(), time.process_time()
    model.learn(total_timesteps=args.steps)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    returns = []
    for episode in range(10):
        obs, _ = env.reset(seed=10_000 + episode)
        done, total = False, 0.0
        while not done:
            action, _ = model.predict(obs, deterministic=True)
            obs, reward, terminated, truncated, _ = env.step(action)
            total += reward
            done = terminated or truncated
        returns.append(total)
    print(f"sb3 {__import__('stable_baselines3').__version__} torch {torch.__version__} "
          f"threads {torch.get_num_threads()}: {args.steps} steps, wall {wall:.1f} s, "
          f"cpu {cpu:.1f} s, greedy return {np.mean(returns):.1f} +- {np.std(returns):.1f}")


if __name__ == "__main__":
    main()
