"""The golden digests: the same seeds and actions give the same observations from Python as
natively (crate/tests/env.rs pins `rollout_digest(task, pushing-running, 7, 3000)`)."""

import re

import numpy as np
import pytest

import pushwork

M = (1 << 64) - 1


class Xoshiro256pp:
    """rand_xoshiro's Xoshiro256PlusPlus::seed_from_u64 (SplitMix64 fill), in Python."""

    def __init__(self, seed):
        x = seed & M
        s = []
        for _ in range(4):
            x = (x + 0x9E3779B97F4A7C15) & M
            z = x
            z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & M
            z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & M
            s.append(z ^ (z >> 31))
        self.s = s

    @staticmethod
    def _rotl(x, k):
        return ((x << k) | (x >> (64 - k))) & M

    def next_u64(self):
        s = self.s
        result = (self._rotl((s[0] + s[3]) & M, 23) + s[0]) & M
        t = (s[1] << 17) & M
        s[2] ^= s[0]
        s[3] ^= s[1]
        s[1] ^= s[2]
        s[0] ^= s[3]
        s[2] ^= t
        s[3] = self._rotl(s[3], 45)
        return result


class Fnv1a:
    def __init__(self):
        self.h = 0xCBF29CE484222325

    def add_f32s(self, xs):
        h = self.h
        for b in np.asarray(xs, dtype="<f4").tobytes():
            h ^= b
            h = (h * 0x100000001B3) & M
        self.h = h


def python_rollout_digest(env_id, seed, steps):
    """`pushwork::env::rollout_digest` through the Gymnasium API."""
    import gymnasium as gym

    env = gym.make(env_id, cost="pushing-running")
    rng = Xoshiro256pp(seed ^ 0x9E3779B97F4A7C15)
    d = Fnv1a()
    episode = 0
    obs, _ = env.reset(seed=seed)
    d.add_f32s(obs)
    for _ in range(steps):
        a = rng.next_u64() % 4
        obs, reward, term, trunc, info = env.step(a)
        d.add_f32s(obs)
        d.add_f32s([np.float32(reward), np.float32(info["cost"])])
        if term or trunc:
            episode += 1
            obs, _ = env.reset(seed=seed + episode)
            d.add_f32s(obs)
    return d.h


def golden(root, name):
    text = (root / "crate" / "tests" / "env.rs").read_text()
    m = re.search(rf"const GOLDEN_{name}: u64 = (0x[0-9a-f_]+);", text)
    assert m, f"GOLDEN_{name} not found in crate/tests/env.rs"
    return int(m.group(1).replace("_", ""), 16)


@pytest.mark.parametrize("task,env_id,name", [("friction", "pushwork/Friction-v1", "FRICTION"),
                                              ("mass", "pushwork/Mass-v1", "MASS")])
def test_golden_digest_from_python(root, task, env_id, name):
    native = pushwork.rollout_digest(task, "pushing-running", 7, 3000)
    assert native == golden(root, name), "the extension's digest differs from crate/tests/env.rs"
    assert python_rollout_digest(env_id, 7, 3000) == native


def test_fresh_seed_changes_the_digest():
    assert pushwork.rollout_digest("friction", "pushing-running", 11, 500) != \
        pushwork.rollout_digest("friction", "pushing-running", 12, 500)
