"""Trains Stable-Baselines3's PPO on MountainCarContinuous-v0 with RL-Zoo's
hyperparameters (its hyperparams/ppo.yml: gSDE, normalised observations
and rewards; the harness's zoo-mountaincarcontinuous-ppo), for comparison
with

    rlcore-harness reproduce --full --seeds 5 --only zoo-mountaincarcontinuous-ppo

on whether every seed reaches the flag. For each seed it prints the mean
greedy return over --episodes evaluation episodes (observations normalised
by the training statistics, frozen) and the CPU seconds of `learn`. Torch
runs on the CPU with one thread. Needs `pip install stable-baselines3
gymnasium`.
"""

import argparse
import time

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import VecNormalize


def run(seed, episodes):
    env = VecNormalize(
        make_vec_env("MountainCarContinuous-v0", n_envs=1, seed=seed), gamma=0.9999
    )
    model = PPO(
        "MlpPolicy",
        env,
        batch_size=256,
        n_steps=8,
        gamma=0.9999,
        learning_rate=7.77e-05,
        ent_coef=0.00429,
        clip_range=0.1,
        n_epochs=10,
        gae_lambda=0.9,
        max_grad_norm=5,
        vf_coef=0.19,
        use_sde=True,
        policy_kwargs=dict(log_std_init=-3.29, ortho_init=False),
        seed=seed,
        device="cpu",
        verbose=0,
    )
    c = time.process_time()
    model.learn(total_timesteps=20_000)
    cpu = time.process_time() - c
    eval_env = gym.make("MountainCarContinuous-v0")
    returns = []
    for episode in range(episodes):
        obs, _ = eval_env.reset(seed=10_000 + episode)
        done, total = False, 0.0
        while not done:
            norm = env.normalize_obs(np.asarray(obs)[None, :])
            action, _ = model.predict(norm, deterministic=True)
            obs, reward, terminated, truncated, _ = eval_env.step(action[0])
            total += reward
            done = terminated or truncated
        returns.append(total)
    return float(np.mean(returns)), cpu


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--episodes", type=int, default=10)
    args = parser.parse_args()
    torch.set_num_threads(1)
    means = []
    for seed in range(args.seeds):
        mean, cpu = run(seed, args.episodes)
        means.append(mean)
        print(f"seed {seed}: greedy mean {mean:.1f} over {args.episodes} episodes, learn {cpu:.1f} s CPU", flush=True)
    sd = float(np.std(means, ddof=1)) if len(means) > 1 else 0.0
    print(f"SB3 PPO MountainCarContinuous-v0 (RL-Zoo's preset): {np.mean(means):.1f} ± {sd:.1f} over {len(means)} seeds")


if __name__ == "__main__":
    main()
