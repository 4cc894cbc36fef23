"""The vector env: the same results as single envs, same-step autoreset, threads, the GIL released."""

import threading
import time

import gymnasium as gym
import numpy as np
import pytest

import pushwork
from pushwork import PushworkError


def _episode_seeds_of_single(env, seed, n):
    """Not needed: the vector env's later episode seeds are its own; compare first episodes."""


def test_matches_single_envs_within_the_first_episode():
    n = 4
    v = pushwork.PushVectorEnv(n, task="mass", cost="pushing-running")
    obs, info = v.reset(seed=10)
    singles = [pushwork.PushEnv(task="mass") for _ in range(n)]
    for i, e in enumerate(singles):
        o, _ = e.reset(seed=10 + i)
        np.testing.assert_array_equal(o, obs[i])
    rng = np.random.default_rng(0)
    for t in range(60):
        a = rng.integers(0, 4, n)
        obs, rew, term, trunc, infos = v.step(a)
        for i, e in enumerate(singles):
            o, r, te, tr, inf = e.step(int(a[i]))
            np.testing.assert_array_equal(o, obs[i])
            assert r == rew[i] and te == term[i] and tr == trunc[i]
            assert inf["cost"] == infos["cost"][i] and inf["pushing_energy"] == infos["pushing_energy"][i]
        assert not (term.any() or trunc.any())
    for i in range(n):
        assert v.digest(i) == singles[i].digest


def test_same_step_autoreset_and_final_info():
    cfg = pushwork.task_config("friction")
    cfg["max_steps"] = 7
    v = gym.make_vec("pushwork/Friction-v1", num_envs=3, vectorization_mode="vector_entry_point", config=cfg)
    assert v.metadata["autoreset_mode"] == gym.vector.AutoresetMode.SAME_STEP
    obs, _ = v.reset(seed=0)
    last = None
    for t in range(7):
        last = obs
        obs, rew, term, trunc, infos = v.step(np.zeros(3, dtype=np.int64))
    assert trunc.all() and not term.any()
    assert infos["_final_obs"].all()
    # The final observation is one step past `last`; the new one is a fresh start.
    assert (infos["final_obs"][0][0] > last[0][0])
    np.testing.assert_allclose(obs[:, :2], np.tile([-1.8, -0.4], (3, 1)), atol=1e-6)
    fi = infos["final_info"]
    assert (fi["steps"] == 7).all() and fi["_steps"].all() and not fi["success"].any()
    assert np.isfinite(fi["episode_return"]).all()
    obs, *_ , infos = v.step(np.zeros(3, dtype=np.int64))
    assert "final_obs" not in infos


@pytest.mark.parametrize("task", ["friction", "mass"])
def test_threads_do_not_change_results(task):
    outs = []
    for threads in (1, 2):
        v = pushwork.PushVectorEnv(8, task=task, threads=threads)
        v.reset(seed=5)
        rng = np.random.default_rng(1)
        acc = []
        for _ in range(500):
            o, r, te, tr, inf = v.step(rng.integers(0, 4, 8))
            acc.append((o.copy(), r.copy(), te.copy(), tr.copy()))
        outs.append((acc, [v.digest(i) for i in range(8)]))
    (a1, d1), (a2, d2) = outs
    assert d1 == d2
    for x, y in zip(a1, a2):
        for p, q in zip(x, y):
            np.testing.assert_array_equal(p, q)


def test_bad_actions():
    v = pushwork.PushVectorEnv(2)
    with pytest.raises(PushworkError, match="not been reset"):
        v.step(np.zeros(2, dtype=np.int64))
    v.reset(seed=0)
    with pytest.raises(PushworkError, match="out of range"):
        v.step(np.array([0, 9]))
    with pytest.raises(PushworkError, match="shape"):
        v.step(np.array([0, 1, 2]))
    with pytest.raises(TypeError):
        v.step(np.array([0.5, 1.0]))
    with pytest.raises(PushworkError, match="unknown reset option"):
        v.reset(options={"nope": 1})
    with pytest.raises(PushworkError, match="num_envs"):
        pushwork.PushVectorEnv(0)
    v.step(np.array([0, 1]))  # still usable


def test_gil_is_released_while_stepping():
    v = pushwork.PushVectorEnv(16)
    v.reset(seed=0)
    done = threading.Event()
    counter = [0]

    def spin():
        while not done.is_set():
            counter[0] += 1

    t = threading.Thread(target=spin)
    t.start()
    time.sleep(0.05)
    before = counter[0]
    start = time.perf_counter()
    v.step_random(300, 0)  # about 0.2 s of Rust
    elapsed = time.perf_counter() - start
    during = counter[0] - before
    done.set()
    t.join()
    # With the GIL held the spinning thread could not run at all during the call.
    assert during > 1000, (during, elapsed)


@pytest.mark.parametrize("frame", ["scene", "scene-no-mass"])
def test_a_scene_observation_has_the_single_envs_space(frame):
    # The vector env's space is the single env's, for every frame (it was the pose bounds tiled by
    # fours whatever the frame: 32 values for the mass task's 35 of `scene`).
    v = pushwork.PushVectorEnv(2, task="mass", edits={"observation": frame})
    single = pushwork.PushEnv(task="mass", edits={"observation": frame})
    assert v.single_observation_space == single.observation_space
    obs, _ = v.reset(seed=4)
    assert obs.shape == (2, single.observation_space.shape[0])
    assert all(v.single_observation_space.contains(o) for o in obs)
    v.close()
