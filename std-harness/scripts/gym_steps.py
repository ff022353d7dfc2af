"""Gymnasium's single-thread steps per second, with the loop that
`rlcore-harness bench-envs` times on the ports: random actions from the
action space, reset on terminated or truncated.

Usage: python3 gym_steps.py ENV_ID STEPS    (prints: ENV_ID STEPS SECONDS)
Needs: pip install "gymnasium[classic-control]==1.4.0"
"""
import sys
import time

import gymnasium as gym


def main():
    env_id, steps = sys.argv[1], int(sys.argv[2])
    env = gym.make(env_id)
    env.action_space.seed(0)
    env.reset(seed=0)
    start = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
    elapsed = time.perf_counter() - start
    print(env_id, steps, elapsed)


if __name__ == "__main__":
    main()
