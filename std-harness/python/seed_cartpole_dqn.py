"""The seed project's CartPole DQN (EEE 485 report, appendices E, F, H, I, M, S),
re-implemented in numpy as its code runs, for comparison with rlcore's preset.

Faithful to the seed: 4-12-24-2 ReLU/linear net, Xavier uniform weights and
zero biases, Adam (beta 0.9/0.999, eps 1e-8 outside the sqrt) WITHOUT bias
correction unless --bias-correction, MSE with residual (pred - y)/B, the
blended target 0.1*q + 0.9*y, batch 32 by random.sample (no replacement),
updates once len(D) >= 32, none on a terminal step (break before the
update), target deep-copied when the global step count % 4 == 0 after an
update, replay deque(maxlen=80000), epsilon and lr decayed before each
episode while epsilon > 0.01, episodes cut at 200 steps by range(200) on
the unwrapped env (the cap is not stored as terminal).

--warm runs the seed's script protocol: one trainer, train_dqn called 5
times (network, Adam moments and replay carried over; epsilon and lr reset).

A reference for the seed-cartpole-dqn preset, not part of the tests:

    target/gym-venv/bin/python -W ignore std-harness/python/seed_cartpole_dqn.py --seeds 0 1 2
    target/gym-venv/bin/python -W ignore std-harness/python/seed_cartpole_dqn.py --bias-correction --seeds 0 1 2

Each seed seeds numpy's global generator, Python's `random`, the first
reset and the action space; one prints its mean return over episodes
250-349 (the preset's metric), steps, updates and CPU seconds (about 17 s
for 400 episodes, 2.7k steps/s).
"""
import argparse
import random
import sys
import time
from collections import deque

import gymnasium as gym
import numpy as np


class Dense:
    def __init__(self, n_in, n_out, relu):
        lim = np.sqrt(6 / (n_in + n_out))
        self.w = np.random.uniform(-lim, lim, size=(n_in, n_out))
        self.b = np.zeros((1, n_out))
        self.relu = relu
        self.mw = self.mb = self.sw = self.sb = 0
        self.it = 1

    def fwd(self, x, keep=False):
        z = x @ self.w + self.b
        if self.relu:
            g = 1 * (z > 0)
            a = z * (z > 0)
        else:
            g = 1
            a = z
        if keep:
            self.x, self.g = x, g
        return a

    def bwd(self, r):
        r = r * self.g
        self.dw = self.x.T @ r
        self.db = r.sum(axis=0, keepdims=True)
        return r @ self.w.T

    def adam(self, lr, bias_correction):
        b1, b2, eps = 0.9, 0.999, 1e-8
        self.mw = (1 - b1) * self.dw + b1 * self.mw
        self.mb = (1 - b1) * self.db + b1 * self.mb
        self.sw = (1 - b2) * np.square(self.dw) + b2 * self.sw
        self.sb = (1 - b2) * np.square(self.db) + b2 * self.sb
        mw, mb, sw, sb = self.mw, self.mb, self.sw, self.sb
        if bias_correction:
            c1, c2 = 1 - b1 ** self.it, 1 - b2 ** self.it
            mw, mb, sw, sb = mw / c1, mb / c1, sw / c2, sb / c2
        self.w -= lr * mw / (np.sqrt(sw) + eps)
        self.b -= lr * mb / (np.sqrt(sb) + eps)
        self.it += 1


class Net:
    def __init__(self):
        self.layers = [Dense(4, 12, True), Dense(12, 24, True), Dense(24, 2, False)]

    def predict(self, x):
        x = np.atleast_2d(x)
        for l in self.layers:
            x = l.fwd(x)
        return x

    def copy_from(self, other):
        for a, b in zip(self.layers, other.layers):
            a.w, a.b = b.w.copy(), b.b.copy()

    def fit(self, x, y, lr, bias_correction):
        for l in self.layers:
            x = l.fwd(x, keep=True)
        err = ((y - x) ** 2).mean()
        r = (x - y) / len(y)
        for l in reversed(self.layers):
            r = l.bwd(r)
        for l in self.layers:
            l.adam(lr, bias_correction)
        return err


class Agent:
    def __init__(self, args):
        self.net = Net()
        self.target = Net()
        self.target.copy_from(self.net)
        self.D = deque(maxlen=80000)
        self.args = args

    def update(self, batch, lr, gamma):
        states = np.array([t[0] for t in batch])
        nexts = np.array([t[3] for t in batch])
        q = self.net.predict(states)
        nq = self.target.predict(nexts)
        rate = 0.9 if self.args.blend else 1.0
        for i, (s, a, r, s2, term) in enumerate(batch):
            y = r if term else r + gamma * np.max(nq[i])
            q[i, a] = (1 - rate) * q[i, a] + rate * y
        return self.net.fit(states, q, lr, self.args.bias_correction)


def train_dqn(agent, env, episodes=400, time_steps=200, C=4, min_replay=32, batch=32,
              lr=0.002, gamma=0.95, eps=1.0, lr_low=0.0005):
    rewards = []
    count = 0
    updates = 0
    for ep in range(episodes):
        s, _ = env.reset()
        if eps > 0.01 and lr > lr_low:
            eps -= 0.99 / 300
            lr -= 0.00015 / 300
        total = 0
        for t in range(time_steps):
            count += 1
            if np.random.rand() > eps:
                a = int(np.argmax(agent.net.predict(s)))
            else:
                a = int(env.action_space.sample())
            s2, r, term, trunc, _ = env.step(a)
            agent.D.append([s, a, r, s2, term])
            s = s2
            total += r
            if term:
                break
            if len(agent.D) < min_replay:
                continue
            agent.update(random.sample(agent.D, batch), lr, gamma)
            updates += 1
            if count % C == 0:
                agent.target.copy_from(agent.net)
        rewards.append(total)
    return rewards, count, updates


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--seeds", type=int, nargs="+", default=[0])
    p.add_argument("--bias-correction", action="store_true")
    p.add_argument("--no-blend", dest="blend", action="store_false")
    p.add_argument("--warm", action="store_true", help="the seed script's 5 calls on one trainer")
    args = p.parse_args()
    for seed in args.seeds:
        np.random.seed(seed)
        random.seed(seed)
        env = gym.make("CartPole-v0").unwrapped
        env.reset(seed=seed)
        env.action_space.seed(seed)
        agent = Agent(args)
        start = time.process_time()
        if args.warm:
            curves = []
            for it in range(5):
                r, steps, updates = train_dqn(agent, env)
                curves.append(r)
                print(f"seed {seed} iter {it}: {np.mean(r[250:350]):.1f}", flush=True)
            mean_curve = np.mean(curves, axis=0)
            print(f"seed {seed} warm protocol: mean curve 250-349 {mean_curve[250:350].mean():.1f}; "
                  f"iter 0 alone {np.mean(curves[0][250:350]):.1f}", flush=True)
        else:
            r, steps, updates = train_dqn(agent, env)
            cpu = time.process_time() - start
            print(f"seed {seed}: {np.mean(r[250:350]):.1f} (episodes 250-349), {steps} steps, "
                  f"{updates} updates, {cpu:.1f} s cpu", flush=True)


if __name__ == "__main__":
    sys.exit(main())
