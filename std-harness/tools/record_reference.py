#!/usr/bin/env python3
"""Records the Gymnasium episodes that the ports replay in the tests
(std-harness/tests/data/gymnasium-1.4.0/), in the format that
std-harness/src/reference.rs reads.

Usage (from the repository root, with the bridge's virtualenv that .ci/run
makes, or any Python with gymnasium[classic-control,box2d]==1.4.0):

    target/gym-venv/bin/python std-harness/tools/record_reference.py OUT_DIR \
        --seeds 0-9 --box2d-seeds 0-4 --heuristic-episodes 100

Those arguments give the committed set, byte for byte. Other seeds give
more cases; the tests replay any folder named by RLCORE_REFERENCE_DIR.

For each environment E it writes OUT_DIR/E.jsonl, one episode a line:

    env, seed, policy   the id, the seed of reset(), and how actions were
                        chosen: "random" (numpy default_rng(seed + 1000)),
                        "balance" (CartPole only: push the way the pole
                        falls, so the episode reaches the time limit) or
                        "heuristic" (Gymnasium's own controllers, Box2D)
    obs0, reset_tape    reset()'s observation, and every number it drew
                        from env.np_random, in order
    state0              classic control: env.unwrapped.state after reset
    steps[i]            action, obs, reward, terminated, truncated, and
                        tape: the numbers drawn inside that step

and, for the Box2D environments, OUT_DIR/E.heuristic.json: the returns and
lengths of whole heuristic episodes for seeds 0..N-1. Observations are
float32 widened to float64 exactly; Box2D trajectories stop after
--box2d-max-steps steps (the heuristic statistics never do).
"""
import argparse
import json
import os
import sys

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding

CLASSIC = ("CartPole-v1", "MountainCar-v0", "MountainCarContinuous-v0",
           "Pendulum-v1", "Acrobot-v1")
BOX2D = ("LunarLander-v3", "LunarLanderContinuous-v3", "BipedalWalker-v3")


class RecordingGenerator:
    """Stands in front of an environment's numpy Generator and keeps every
    number it returns. Only the draws Gymnasium's environments make are
    forwarded, so that a new kind of draw fails loudly instead of going
    unrecorded."""

    def __init__(self, generator):
        self._generator = generator
        self._drawn = []

    def _keep(self, value):
        self._drawn.extend(np.asarray(value).ravel().tolist())
        return value

    def uniform(self, *args, **kwargs):
        return self._keep(self._generator.uniform(*args, **kwargs))

    def integers(self, *args, **kwargs):
        return self._keep(self._generator.integers(*args, **kwargs))

    def random(self, *args, **kwargs):
        return self._keep(self._generator.random(*args, **kwargs))

    def normal(self, *args, **kwargs):
        return self._keep(self._generator.normal(*args, **kwargs))

    def __getattr__(self, name):
        raise AttributeError(f"np_random.{name} is not recorded")

    def drawn(self):
        """The numbers drawn since the last call."""
        drawn, self._drawn = self._drawn, []
        return drawn


def floats(x):
    return np.asarray(x, dtype=np.float64).ravel().tolist()


def action_json(action):
    if isinstance(action, (int, np.integer)):
        return int(action)
    return floats(action)


def seed_and_record(env, seed):
    """Seeds the environment as reset(seed=seed) does and puts a recorder in
    front of its generator; reset() without a seed then keeps it."""
    inner = env.unwrapped
    generator, inner._np_random_seed = seeding.np_random(seed)
    inner._np_random = RecordingGenerator(generator)
    return inner._np_random


class BipedalWalkerHeuristic:
    """The demo controller at the end of Gymnasium's bipedal_walker.py as a
    callable from observation to action: a three-phase gait (stand on one
    leg, put the other down, push off) with proportional joint targets."""

    STAND, PUT_DOWN, PUSH_OFF = 1, 2, 3
    SPEED, KNEE = 0.29, 0.1

    def __init__(self):
        self.phase = self.STAND
        self.moving, self.supporting = 0, 1
        self.knee = self.KNEE

    def __call__(self, s):
        hip_target, knee_target = [None, None], [None, None]
        moving, supporting = 4 + 5 * self.moving, 4 + 5 * self.supporting
        if self.phase == self.STAND:
            hip_target[self.moving], knee_target[self.moving] = 1.1, -0.6
            self.knee += 0.03
            if s[2] > self.SPEED:
                self.knee += 0.03
            self.knee = min(self.knee, self.KNEE)
            knee_target[self.supporting] = self.knee
            if s[supporting] < 0.10:
                self.phase = self.PUT_DOWN
        if self.phase == self.PUT_DOWN:
            hip_target[self.moving], knee_target[self.moving] = 0.1, self.KNEE
            knee_target[self.supporting] = self.knee
            if s[moving + 4]:
                self.phase = self.PUSH_OFF
                self.knee = min(s[moving + 2], self.KNEE)
        if self.phase == self.PUSH_OFF:
            knee_target[self.moving], knee_target[self.supporting] = self.knee, 1.0
            if s[supporting + 2] > 0.88 or s[2] > 1.2 * self.SPEED:
                self.phase = self.STAND
                self.moving = 1 - self.moving
                self.supporting = 1 - self.moving
        hip, knee = [0.0, 0.0], [0.0, 0.0]
        for leg, (h, k) in enumerate(((4, 6), (9, 11))):
            if hip_target[leg]:
                hip[leg] = 0.9 * (hip_target[leg] - s[h]) - 0.25 * s[h + 1]
            if knee_target[leg]:
                knee[leg] = 4.0 * (knee_target[leg] - s[k]) - 0.25 * s[k + 1]
        for leg in (0, 1):
            hip[leg] -= 0.9 * (0 - s[0]) - 1.5 * s[1]
            knee[leg] -= 15.0 * s[3]
        action = np.array([hip[0], knee[0], hip[1], knee[1]], dtype=np.float64)
        return np.clip(0.5 * action, -1.0, 1.0).astype(np.float32)


def policy_for(env, env_id, policy, seed):
    """A function from observation to action."""
    if policy == "heuristic":
        if env_id.startswith("LunarLander"):
            from gymnasium.envs.box2d.lunar_lander import heuristic
            inner = env.unwrapped
            return lambda obs: heuristic(inner, obs)
        return BipedalWalkerHeuristic()
    if policy == "balance":
        return lambda obs: int(obs[2] + 0.5 * obs[3] > 0.0)
    draws = np.random.default_rng(seed + 1000)
    space = env.action_space
    if isinstance(space, gym.spaces.Discrete):
        return lambda obs: int(draws.integers(space.n))
    return lambda obs: draws.uniform(space.low, space.high).astype(np.float32)


def episode(env, env_id, seed, policy, max_steps=None, head=None, tail=None):
    """One episode on `env` from reset(seed). `head` gives fields that go
    before the observation, `tail(record, env)` adds fields after reset."""
    env.action_space.seed(seed)
    recorder = seed_and_record(env, seed)
    obs, _ = env.reset()
    record = {"env": env_id, **(head or {}), "seed": seed, "policy": policy,
              "obs0": floats(obs), "reset_tape": recorder.drawn(), "steps": []}
    if env_id in CLASSIC:
        record["state0"] = floats(env.unwrapped.state)
    if tail is not None:
        tail(record, env)
    act = policy_for(env, env_id, policy, seed)
    while True:
        action = act(obs)
        obs, reward, terminated, truncated, _ = env.step(action)
        record["steps"].append({
            "action": action_json(action), "obs": floats(obs),
            "reward": float(reward), "terminated": bool(terminated),
            "truncated": bool(truncated), "tape": recorder.drawn()})
        if terminated or truncated or (max_steps and len(record["steps"]) >= max_steps):
            return record


def fresh_episode(env_id, seed, policy, max_steps=None):
    env = gym.make(env_id)
    try:
        return episode(env, env_id, seed, policy, max_steps)
    finally:
        env.close()


def seed_range(text):
    first, _, last = text.partition("-")
    return range(int(first), int(last or first) + 1)


def heuristic_statistics(env_id, episodes):
    returns, lengths = [], []
    for seed in range(episodes):
        steps = fresh_episode(env_id, seed, "heuristic")["steps"]
        returns.append(sum(step["reward"] for step in steps))
        lengths.append(len(steps))
    return {"env": env_id, "policy": "heuristic", "seeds": [0, episodes - 1],
            "returns": returns, "lengths": lengths,
            "mean_return": float(np.mean(returns)),
            "std_return": float(np.std(returns)),
            "mean_length": float(np.mean(lengths))}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out")
    parser.add_argument("--seeds", default="0-9")
    parser.add_argument("--box2d-seeds", default="0-4")
    parser.add_argument("--box2d-max-steps", type=int, default=400)
    parser.add_argument("--heuristic-episodes", type=int, default=100)
    parser.add_argument("--envs", default=",".join(CLASSIC + BOX2D))
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    for env_id in args.envs.split(","):
        box2d = env_id in BOX2D
        if box2d:
            cases = [(seed, policy) for seed in seed_range(args.box2d_seeds)
                     for policy in ("random", "heuristic")]
        else:
            policies = ("random", "balance") if env_id == "CartPole-v1" else ("random",)
            cases = [(seed, policy) for seed in seed_range(args.seeds) for policy in policies]
        path = os.path.join(args.out, f"{env_id}.jsonl")
        with open(path, "w") as out:
            for seed, policy in cases:
                limit = args.box2d_max_steps if box2d else None
                out.write(json.dumps(fresh_episode(env_id, seed, policy, limit)) + "\n")
        print(f"wrote {path}", file=sys.stderr)
        if box2d:
            stats = heuristic_statistics(env_id, args.heuristic_episodes)
            path = os.path.join(args.out, f"{env_id}.heuristic.json")
            with open(path, "w") as out:
                json.dump(stats, out)
            print(f"wrote {path}: mean return {stats['mean_return']:.1f}", file=sys.stderr)


if __name__ == "__main__":
    main()
