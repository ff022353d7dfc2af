#!/usr/bin/env python3
"""Record the Box2D cases that the main reference set does not cover, in its
format (one episode per line), for std-harness/tests/box2d_reference.rs.

Usage (from the repository root, with gymnasium[box2d]==1.4.0 installed):
    python3 std-harness/tests/data/record_box2d_extra.py \
        std-harness/tools std-harness/tests/data/box2d_extra.jsonl

Each line adds to the format of std-harness/tools/record_reference.py:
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
import record_reference as ref  # noqa: E402
import gymnasium as gym  # noqa: E402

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


def terrain(record, env):
    inner = env.unwrapped
    if record["env"].startswith("LunarLander"):
        record["terrain"] = ([list(p[0]) for p in inner.sky_polys]
                             + [list(inner.sky_polys[-1][1])])
    else:
        record["terrain"] = {
            "x": list(inner.terrain_x), "y": [float(y) for y in inner.terrain_y],
            "clouds": [[list(p) for p in poly] for poly, _, _ in inner.cloud_poly]}


def episode(env, env_id, kwargs, seed, policy, max_steps):
    return ref.episode(env, env_id, seed, policy, max_steps,
                       head={"kwargs": kwargs}, tail=terrain)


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
