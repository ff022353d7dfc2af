#!/usr/bin/env python3
"""Record the Box2D cases that ../shared/reference does not cover, in its
format (one episode per line), for std-harness/tests/box2d_reference.rs.

Usage (from the repository root, with gymnasium[box2d]==1.4.0 installed):
    python3 std-harness/tests/data/record_box2d_extra.py \
        ../shared/tools std-harness/tests/data/box2d_extra.jsonl

Each line adds to the reference format:
    kwargs     the keyword arguments given to gym.make besides the id
    instance   episodes with the same instance id ran one after another on
               one environment object (so BipedalWalker reuses its world and
               LunarLander rebuilds it), in the order of their "episode"
    episode    the position of the episode on its instance
    terrain    what reset built, which the observations may not show:
               LunarLander: the terrain polyline [[x, y], ...] (11 points);
               BipedalWalker: {"x": terrain_x, "y": terrain_y,
               "clouds": [[[x, y] * 5], ...]}
"""
import json
import sys

sys.path.insert(0, sys.argv[1])
import gym_reference as ref  # noqa: E402
import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

CASES = [
    # (id, kwargs, seeds, policies, max_steps)
    ("LunarLander-v3", {"enable_wind": True}, [0, 1, 2], ["random", "heuristic"], 250),
    ("LunarLander-v3", {"gravity": -5.0}, [3], ["heuristic"], 250),
    ("LunarLanderContinuous-v3",
     {"enable_wind": True, "wind_power": 20.0, "turbulence_power": 2.0},
     [0, 1], ["random", "heuristic"], 250),
    ("BipedalWalkerHardcore-v3", {}, [0, 1, 2], ["random"], 150),
    ("BipedalWalkerHardcore-v3", {}, [3, 4], ["heuristic"], None),
]
# Several episodes on one environment object.
CONSECUTIVE = [
    ("BipedalWalker-v3", {}, [10, 11, 12], "heuristic", 150),
    ("BipedalWalkerHardcore-v3", {}, [13, 14], "heuristic", 150),
    ("LunarLander-v3", {}, [15, 16, 17], "heuristic", 150),
]


def episode(env, env_id, kwargs, seed, policy, max_steps):
    u = env.unwrapped
    env.action_space.seed(seed)
    tape = ref.install_tape(env, seed)
    obs, _ = env.reset()
    rec = {"env": env_id, "kwargs": kwargs, "seed": seed, "policy": policy,
           "obs0": ref.to_list(obs), "reset_tape": tape.take(), "steps": []}
    if env_id.startswith("LunarLander"):
        rec["terrain"] = [list(p[0]) for p in u.sky_polys] + [list(u.sky_polys[-1][1])]
    else:
        rec["terrain"] = {"x": list(u.terrain_x), "y": [float(y) for y in u.terrain_y],
                          "clouds": [[list(p) for p in poly] for poly, _, _ in u.cloud_poly]}
    act_rng = np.random.default_rng(seed + 1000)
    heuristic = None
    if policy == "heuristic":
        if env_id.startswith("LunarLander"):
            from gymnasium.envs.box2d.lunar_lander import heuristic as h
            heuristic = lambda s: h(u, s)  # noqa: E731
        else:
            heuristic = ref.BipedalHeuristic()
    n = 0
    while True:
        if heuristic is not None:
            a = heuristic(obs)
        elif isinstance(env.action_space, gym.spaces.Discrete):
            a = int(act_rng.integers(env.action_space.n))
        else:
            lo, hi = env.action_space.low, env.action_space.high
            a = act_rng.uniform(lo, hi).astype(np.float32)
        obs, r, term, trunc, _ = env.step(a)
        rec["steps"].append({"action": ref.action_to_json(a), "obs": ref.to_list(obs),
                             "reward": float(r), "terminated": bool(term),
                             "truncated": bool(trunc), "tape": tape.take()})
        n += 1
        if term or trunc or (max_steps and n >= max_steps):
            break
    return rec


def main():
    out = open(sys.argv[2], "w")
    instance = 0
    for env_id, kwargs, seeds, policies, max_steps in CASES:
        for seed in seeds:
            for policy in policies:
                env = gym.make(env_id, **kwargs)
                rec = episode(env, env_id, kwargs, seed, policy, max_steps)
                rec["instance"], rec["episode"] = instance, 0
                instance += 1
                out.write(json.dumps(rec) + "\n")
                env.close()
    for env_id, kwargs, seeds, policy, max_steps in CONSECUTIVE:
        env = gym.make(env_id, **kwargs)
        for k, seed in enumerate(seeds):
            rec = episode(env, env_id, kwargs, seed, policy, max_steps)
            rec["instance"], rec["episode"] = instance, k
            out.write(json.dumps(rec) + "\n")
        instance += 1
        env.close()


if __name__ == "__main__":
    main()
