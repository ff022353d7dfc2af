"""The Python end of rlcore-harness's Gymnasium bridge (`gym:ID` environments).

Started by `rlcore_harness::envs::GymBridge` as `python3 -c <this file>`; it
speaks the binary protocol described in `std-harness/src/envs/gym_bridge/
protocol.rs` on its standard input and output and exits when its input
closes. Not meant to be run by hand.

Every frame is `tag: u8, length: u32 (little-endian), payload`. Numbers are
little-endian; strings are `length: u32, UTF-8 bytes`.

Needs: pip install "gymnasium==1.4.0" "ale-py==0.12.1" (ale-py for Atari only)
"""
import os
import struct
import sys
import time
import traceback

PROTOCOL_VERSION = 1

# Requests (Rust -> Python).
MAKE = ord("m")
RESET = ord("r")
STEP = ord("s")
BENCH = ord("b")
CLOSE = ord("q")

# Replies (Python -> Rust).
READY = ord("R")
OBS = ord("O")
STEPPED = ord("S")
BENCHED = ord("B")
ERROR = ord("E")

# Error kinds, as `protocol::ErrorKind` numbers them.
MISSING_PACKAGE = 1
UNKNOWN_ENV = 2
MAKE_FAILED = 3
UNSUPPORTED_SPACE = 4
ENV_EXCEPTION = 5
PROTOCOL = 6

# Value tags of make's keyword arguments.
INT, FLOAT, BOOL, STR, NONE = 0, 1, 2, 3, 4

HEADER = struct.Struct("<BI")


def install_hint(packages):
    return "install with: {} -m pip install {}".format(
        sys.executable, " ".join('"{}"'.format(p) for p in packages)
    )


class Channel:
    """The protocol's pipes. Keeps the original stdout for frames and points
    file descriptor 1 at stderr, so that a library printing to stdout (ALE
    prints a banner) cannot corrupt the stream."""

    def __init__(self):
        self.inp = os.fdopen(os.dup(0), "rb", buffering=0)
        self.out = os.fdopen(os.dup(1), "wb", buffering=0)
        os.dup2(2, 1)
        sys.stdout = sys.stderr
        devnull = os.open(os.devnull, os.O_RDONLY)
        os.dup2(devnull, 0)
        os.close(devnull)

    def read_exact(self, n):
        chunks = []
        while n > 0:
            chunk = self.inp.read(n)
            if not chunk:
                return None
            chunks.append(chunk)
            n -= len(chunk)
        return b"".join(chunks)

    def receive(self):
        header = self.read_exact(HEADER.size)
        if header is None:
            return None, None
        tag, length = HEADER.unpack(header)
        payload = self.read_exact(length) if length else b""
        if payload is None:
            return None, None
        return tag, payload

    def send(self, tag, payload=b""):
        self.out.write(HEADER.pack(tag, len(payload)) + payload)

    def error(self, kind, message):
        self.send(ERROR, struct.pack("<B", kind) + message.encode("utf-8", "replace"))


class Reader:
    def __init__(self, data):
        self.data, self.at = data, 0

    def take(self, fmt):
        values = struct.unpack_from(fmt, self.data, self.at)
        self.at += struct.calcsize(fmt)
        return values[0] if len(values) == 1 else values

    def string(self):
        n = self.take("<I")
        s = self.data[self.at : self.at + n].decode("utf-8")
        self.at += n
        return s


def pack_string(s):
    b = s.encode("utf-8")
    return struct.pack("<I", len(b)) + b


def describe_space(np, gym, space):
    """`kind: u8` then, for Discrete, `n: i64, start: i64`; for Box, `ndim:
    u32, shape: ndim x u32, low and high: size x f64, dtype: string`."""
    if isinstance(space, gym.spaces.Discrete):
        return struct.pack("<Bqq", 0, int(space.n), int(space.start))
    if isinstance(space, gym.spaces.Box):
        low = np.asarray(space.low, dtype=np.float64).reshape(-1)
        high = np.asarray(space.high, dtype=np.float64).reshape(-1)
        shape = tuple(int(d) for d in space.shape)
        return (
            struct.pack("<BI", 1, len(shape))
            + struct.pack("<{}I".format(len(shape)), *shape)
            + low.astype("<f8").tobytes()
            + high.astype("<f8").tobytes()
            + pack_string(str(space.dtype))
        )
    raise TypeError(
        "unsupported space {!r}: the bridge handles Discrete and Box only".format(space)
    )


def make_env(channel, payload):
    """Imports Gymnasium, builds the environment; returns it, or None after
    sending the error."""
    try:
        import numpy as np
        import gymnasium as gym
    except ImportError as e:
        channel.error(
            MISSING_PACKAGE,
            "Python {} cannot import {}: {}; {}".format(
                sys.executable,
                getattr(e, "name", None) or "gymnasium",
                e,
                install_hint(["gymnasium==1.4.0", "ale-py==0.12.1"]),
            ),
        )
        return None
    # ale-py registers the Atari environments (Breakout-v0, ALE/...) when
    # imported; Gymnasium 1.x no longer does it by itself.
    try:
        import ale_py

        gym.register_envs(ale_py)
        ale_error = None
    except ImportError as e:
        ale_error = e

    reader = Reader(payload)
    env_id = reader.string()
    kwargs = {}
    for _ in range(reader.take("<I")):
        key = reader.string()
        tag = reader.take("<B")
        if tag == INT:
            kwargs[key] = reader.take("<q")
        elif tag == FLOAT:
            kwargs[key] = reader.take("<d")
        elif tag == BOOL:
            kwargs[key] = bool(reader.take("<B"))
        elif tag == STR:
            kwargs[key] = reader.string()
        elif tag == NONE:
            kwargs[key] = None
        else:
            channel.error(PROTOCOL, "unknown value tag {}".format(tag))
            return None

    try:
        env = gym.make(env_id, **kwargs)
    except (gym.error.NameNotFound, gym.error.NamespaceNotFound, gym.error.VersionNotFound) as e:
        message = "Gymnasium {} has no environment {!r}: {}".format(gym.__version__, env_id, e)
        if ale_error is not None:
            message += (
                " (ale-py, which registers the Atari environments such as Breakout-v0, "
                "is not importable: {}; {})".format(ale_error, install_hint(["ale-py==0.12.1"]))
            )
        channel.error(UNKNOWN_ENV, message)
        return None
    except gym.error.DependencyNotInstalled as e:
        channel.error(MISSING_PACKAGE, "{}: {}".format(env_id, e))
        return None
    except Exception:
        channel.error(
            MAKE_FAILED,
            "gymnasium.make({!r}, **{!r}) raised:\n{}".format(env_id, kwargs, traceback.format_exc()),
        )
        return None

    try:
        ready = (
            struct.pack("<I", PROTOCOL_VERSION)
            + pack_string(env.spec.id if env.spec is not None else env_id)
            + describe_space(np, gym, env.observation_space)
            + describe_space(np, gym, env.action_space)
        )
    except TypeError as e:
        env.close()
        channel.error(UNSUPPORTED_SPACE, "{}: {}".format(env_id, e))
        return None
    channel.send(READY, ready)
    return env


def flat_f64(np, obs):
    return np.asarray(obs, dtype="<f8").reshape(-1).tobytes()


def action_from(np, gym, space, payload):
    if isinstance(space, gym.spaces.Discrete):
        # Rust counts actions from 0; Discrete(n, start) from `start`.
        return int(struct.unpack("<q", payload)[0]) + int(space.start)
    values = np.frombuffer(payload, dtype="<f4").reshape(space.shape)
    return values.astype(space.dtype)


def bench(np, gym, env, steps):
    """The loop `rlcore-harness bench-bridge` runs through the bridge, run
    here on Gymnasium itself: random actions from the action space, reset on
    terminated or truncated. Returns seconds."""
    env.action_space.seed(0)
    env.reset(seed=0)
    start = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
    return time.perf_counter() - start


def serve(channel, env):
    import numpy as np
    import gymnasium as gym

    space = env.action_space
    while True:
        tag, payload = channel.receive()
        if tag is None or tag == CLOSE:
            return
        try:
            if tag == RESET:
                seeded, seed = struct.unpack("<BQ", payload)
                obs, _ = env.reset(seed=int(seed) if seeded else None)
                channel.send(OBS, flat_f64(np, obs))
            elif tag == STEP:
                obs, reward, terminated, truncated, _ = env.step(action_from(np, gym, space, payload))
                channel.send(
                    STEPPED,
                    struct.pack("<dBB", float(reward), bool(terminated), bool(truncated))
                    + flat_f64(np, obs),
                )
            elif tag == BENCH:
                (steps,) = struct.unpack("<Q", payload)
                channel.send(BENCHED, struct.pack("<d", bench(np, gym, env, steps)))
            else:
                channel.error(PROTOCOL, "unknown request tag {}".format(tag))
                return
        except Exception:
            channel.error(ENV_EXCEPTION, traceback.format_exc())
            return


def main():
    channel = Channel()
    tag, payload = channel.receive()
    if tag != MAKE:
        if tag is not None:
            channel.error(PROTOCOL, "expected a make request, got tag {}".format(tag))
        return
    env = make_env(channel, payload)
    if env is None:
        return
    try:
        serve(channel, env)
    except BrokenPipeError:
        pass
    finally:
        env.close()


if __name__ == "__main__":
    main()
