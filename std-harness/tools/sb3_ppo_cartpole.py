"""Times Stable-Baselines3's PPO on CartPole-v1 with RL-Zoo's hyperparameters
(the harness's zoo-cartpole-v1-ppo), for comparison with

    rlcore-harness train --preset zoo-cartpole-v1-ppo --seed 0

Prints the wall and CPU seconds of `learn` (100,000 steps), the part spent
in the update (`PPO.train`), and the seconds per update epoch (one pass of
minibatches over the rollout). Torch runs on the CPU with one thread unless
--threads says otherwise. Needs `pip install stable-baselines3 gymnasium`.
"""

import argparse
import time

import gymnasium as gym
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env


def linear(start):
    return lambda progress_remaining: progress_remaining * start


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--steps", type=int, default=100_000)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    env = make_vec_env("CartPole-v1", n_envs=8, seed=args.seed)
    model = PPO(
        "MlpPolicy",
        env,
        n_steps=32,
        batch_size=256,
        gae_lambda=0.8,
        gamma=0.98,
        n_epochs=20,
        ent_coef=0.0,
        learning_rate=linear(1e-3),
        clip_range=linear(0.2),
        seed=args.seed,
        device="cpu",
        verbose=0,
    )
    spent = {"wall": 0.0, "cpu": 0.0, "calls": 0}
    train = model.train

    def timed_train():
        w, c = time.perf_counter(), time.process_time()
        train()
        spent["wall"] += time.perf_counter() - w
        spent["cpu"] += time.process_time() - c
        spent["calls"] += 1

    model.train = timed_train
    w, c = time.perf_counter(), time.process_time()
    model.learn(total_timesteps=args.steps)
    wall, cpu = time.perf_counter() - w, time.process_time() - c
    epochs = spent["calls"] * model.n_epochs
    eval_env = gym.make("CartPole-v1")
    returns = []
    for episode in range(20):
        obs, _ = eval_env.reset(seed=10_000 + episode)
        done, total = False, 0.0
        while not done:
            action, _ = model.predict(obs, deterministic=True)
            obs, reward, terminated, truncated, _ = eval_env.step(action)
            total += reward
            done = terminated or truncated
        returns.append(total)
    print(f"SB3 PPO CartPole-v1, {args.steps} steps, {args.threads} torch thread(s)")
    print(f"learn: {wall:.2f} s wall, {cpu:.2f} s CPU")
    print(f"updates: {spent['calls']} ({epochs} epochs), {spent['wall']:.2f} s wall, {spent['cpu']:.2f} s CPU")
    print(f"per update epoch: {1e3 * spent['cpu'] / epochs:.2f} ms CPU")
    print(f"greedy mean over 20 episodes: {sum(returns) / len(returns):.1f}")


if __name__ == "__main__":
    main()
