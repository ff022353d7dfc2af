#!/usr/bin/env python3
"""Gymnasium's steps per second for the Box2D environments, measured the way
`rlcore-harness bench-box2d` measures the ports: one environment, uniform
random actions, reset when an episode ends, resets included in the time.

Usage (with gymnasium[box2d]==1.4.0 installed):
    python3 std-harness/tools/gym_box2d_speed.py [STEPS]
"""
import sys
import time

import gymnasium as gym
import numpy as np


def measure(env_id, steps, seed):
    env = gym.make(env_id)
    env.reset(seed=seed)
    env.action_space.seed(seed)
    episodes = 1
    start = time.perf_counter()
    for _ in range(steps):
        _, _, term, trunc, _ = env.step(env.action_space.sample())
        if term or trunc:
            env.reset()
            episodes += 1
    seconds = time.perf_counter() - start
    return steps / seconds, episodes


def main():
    steps = int(sys.argv[1]) if len(sys.argv) > 1 else 20000
    for env_id in ["LunarLander-v3", "LunarLanderContinuous-v3", "BipedalWalker-v3"]:
        rate, episodes = measure(env_id, steps, 0)
        print(f"{env_id:<26} {steps:>9} {episodes:>8} {rate:>12.0f}")


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
