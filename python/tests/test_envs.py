"""The Gymnasium envs: registration, spaces, check_env, reset options, info, render, errors."""

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import pushwork
from pushwork import PushworkError

IDS = ["pushwork/Friction-v1", "pushwork/Mass-v1"]


@pytest.mark.parametrize("env_id", IDS)
def test_check_env_passes(env_id):
    with _no_warning():
        check_env(gym.make(env_id, render_mode="rgb_array").unwrapped)
    check_env(gym.make(env_id).unwrapped, skip_render_check=True)


class _no_warning:
    """check_env reports problems as warnings: none may be raised."""

    def __enter__(self):
        import warnings

        self._w = warnings.catch_warnings(record=True)
        self.log = self._w.__enter__()
        warnings.simplefilter("always")

    def __exit__(self, *exc):
        self._w.__exit__(*exc)
        msgs = [str(w.message) for w in self.log if "pushwork" in str(w.filename) or "gymnasium" in str(w.filename)]
        assert not msgs, msgs


def test_spaces_and_first_observation():
    f = gym.make("pushwork/Friction-v1")
    m = gym.make("pushwork/Mass-v1")
    assert f.observation_space.shape == (8,) and f.observation_space.dtype == np.float32
    assert m.observation_space.shape == (12,)
    assert f.action_space == gym.spaces.Discrete(4) == m.action_space
    obs, info = f.reset(seed=1)
    np.testing.assert_allclose(obs, [-1.8, -0.4, 1, 0, -1.2, -0.4, 1, 0], atol=1e-6)
    assert info["configuration"] == 0
    # Mass: configuration 1 swaps the boxes (the light box, slot 1, below).
    obs, info = m.reset(seed=1, options={"configuration": 1})
    assert abs(obs[5] + 0.7) < 1e-6 and abs(obs[9] - 0.7) < 1e-6 and info["configuration"] == 1


def test_step_five_tuple_and_info():
    env = gym.make("pushwork/Friction-v1")
    env.reset(seed=3)
    obs, reward, terminated, truncated, info = env.step(0)
    assert obs.dtype == np.float32 and isinstance(reward, float)
    assert terminated is False and truncated is False
    for k in ("cost", "pushing_energy", "exact_work", "robot_energy", "step_cost", "episode_cost", "pushing",
              "collision", "collisions", "success", "case", "shaping", "step"):
        assert k in info, k
    assert info["cost"] == info["step_cost"] and 0.0 <= info["cost"] <= 1.0
    assert info["robot_energy"] > 0 and info["case"] == "idle" and info["step"] == 1


def test_episode_truncates_at_400_steps():
    env = gym.make("pushwork/Friction-v1")
    env.reset(seed=0)
    for t in range(400):
        _, _, term, trunc, _ = env.step(3)  # stop: nothing happens
        if term or trunc:
            break
    assert trunc and not term and t == 399


def test_reset_options_cost_edits_config():
    env = gym.make("pushwork/Friction-v1")
    env.reset(seed=0, options={"cost": "none"})
    assert env.unwrapped.cost_variant == "none"
    _, _, _, _, info = env.step(0)
    assert info["cost"] == 1.0  # no-cost baseline: c(t) = 1
    env.reset(seed=0, options={"edits": {"mu_below": 0.1, "masses": [20.0]}})
    cfg = env.unwrapped.task_config
    assert cfg["floor"]["mu_below"] == 0.1 and cfg["boxes"][0]["mass"] == 20.0
    full = pushwork.task_config("friction")
    full["max_steps"] = 5
    env.reset(seed=0, options={"config": full})
    for _ in range(5):
        _, _, term, trunc, _ = env.step(3)
    assert trunc
    with pytest.raises(PushworkError, match="boxes"):
        env.reset(options={"task": "mass"})  # another observation size needs a new env


def test_named_task_kwargs():
    env = gym.make("pushwork/Friction-v1", cost="exact-running", edits={"mu_above": 1.0})
    assert env.unwrapped.cost_variant == "exact-running"
    assert env.unwrapped.task_config["floor"]["mu_above"] == 1.0


def test_bad_input_raises_clear_exceptions():
    env = gym.make("pushwork/Friction-v1").unwrapped
    env.reset(seed=0)
    with pytest.raises(PushworkError, match=r"action 4 is out of range"):
        env.step(4)
    with pytest.raises(PushworkError, match=r"out of range"):
        env.step(-1)
    with pytest.raises(TypeError, match="integer"):
        env.step(1.5)
    with pytest.raises(TypeError, match="integer"):
        env.step(float("nan"))
    with pytest.raises(TypeError, match="integer"):
        env.step("0")
    with pytest.raises(PushworkError, match="out of range"):
        env.step(2**70)
    assert env.step(np.int64(1))[0].shape == (8,)
    with pytest.raises(PushworkError) as e:
        env.reset(options={"colour": "red"})
    assert "unknown reset option `colour`" in str(e.value) and e.value.field == "colour"
    with pytest.raises(PushworkError) as e:
        env.reset(options={"edits": {"mu_below": float("nan")}})
    assert "mu_below" in str(e.value) and "finite" in str(e.value)
    with pytest.raises(PushworkError) as e:
        env.reset(options={"edits": {"mu_below": -1.0}})
    assert "mu_below" in str(e.value) and isinstance(e.value, ValueError)
    cfg = pushwork.task_config("friction")
    cfg["boxes"][0]["mass"] = -3.0
    with pytest.raises(PushworkError) as e:
        pushwork.PushEnv(config=cfg)
    assert e.value.field == "boxes[0].mass" and "boxes[0].mass" in str(e.value)
    cfg = pushwork.task_config("friction")
    cfg["gravity"] = 9.8
    with pytest.raises(PushworkError, match="gravity"):
        pushwork.PushEnv(config=cfg)
    with pytest.raises(PushworkError, match="unknown cost variant"):
        pushwork.PushEnv(cost="cheap")
    with pytest.raises(PushworkError, match="unknown task"):
        pushwork.PushEnv(task="sokoban")
    with pytest.raises(TypeError):
        pushwork.PushEnv(cost=3)
    with pytest.raises(TypeError):
        env.reset(seed="7")
    with pytest.raises(PushworkError):
        env.reset(seed=-1)
    with pytest.raises(PushworkError, match="not valid JSON|parse"):
        pushwork.PushEnv(config="{not json")
    # The env is still usable after every error.
    env.reset(seed=0)
    assert env.step(0)[0].shape == (8,)


def test_step_after_end_is_an_error():
    env = pushwork.PushEnv(edits={})
    cfg = env.task_config
    cfg["max_steps"] = 1
    env = pushwork.PushEnv(config=cfg)
    env.reset(seed=0)
    env.step(0)
    with pytest.raises(PushworkError, match="episode is over"):
        env.step(0)
    fresh = pushwork.PushEnv()
    with pytest.raises(PushworkError, match="not been reset"):
        fresh.step(0)


def test_render_rgb_array_in_the_lab_colours():
    env = gym.make("pushwork/Friction-v1", render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (384, 480, 3) and frame.dtype == np.uint8
    colours = {tuple(c) for c in frame.reshape(-1, 3)}
    # Bands: mu 0.2 and 0.8 as the lab draws them (slippery, rough); the robot; the box; the goal.
    for c in [(0xD9, 0xEE, 0xF7), (0xE2, 0xB4, 0x7C), (0x34, 0x40, 0x5E), (0xA8, 0x7B, 0x45), (0x17, 0x65, 0x2A)]:
        assert c in colours, c
    for _ in range(20):
        env.step(0)
    moved = env.render()
    assert (moved != frame).any()
    m = gym.make("pushwork/Mass-v1", render_mode="rgb_array")
    m.reset(seed=0)
    colours = {tuple(c) for c in m.render().reshape(-1, 3)}
    assert (0x5A, 0x3F, 0x1E) in colours  # the heavy box, darker


def test_mass_success_reports_episode_cost():
    # Drive straight at the box in front (configuration 0: heading 0, boxes at (0.7, +-0.7)): turn
    # towards one box, then forward until one box leaves the circle.
    env = gym.make("pushwork/Mass-v1").unwrapped
    env.reset(seed=0, options={"configuration": 0})
    info = {}
    for a in [1] * 5 + [0] * 200:
        _, reward, term, trunc, info = env.step(a)
        if term or trunc:
            break
    s = env.summary()
    assert s["steps"] == info["step"]
    if info["success"]:
        assert info["episode_cost"] is not None and math.isfinite(reward)


def test_render_mode_argument_and_bad_mode():
    env = pushwork.PushEnv()
    env.reset(seed=0)
    assert env.render(mode="rgb_array").shape == (384, 480, 3)
    with pytest.raises(PushworkError, match="render mode"):
        env.render(mode="human")
    with pytest.raises(PushworkError, match="render_mode"):
        pushwork.PushEnv(render_mode="human")
    small = pushwork.PushEnv(render_mode="rgb_array", render_size=(64, 48))
    small.reset(seed=0)
    assert small.render().shape == (48, 64, 3)


@pytest.mark.parametrize("name", ["friction-aware", "mass-aware"])
def test_a_physics_aware_policy_plays_its_own_env_and_keeps_to_a_budget_given_in_the_config(name):
    import pathlib

    path = pathlib.Path(__file__).resolve().parents[2] / "web" / "policies" / f"{name}.json"
    policy = pushwork.Policy(path)
    env = policy.make_env()
    # The scene observation: its size (not a multiple of a pose's 4 values for mass), unbounded.
    assert env.observation_space.shape == (policy.observation_size,)
    with _no_warning():
        check_env(env, skip_render_check=True)
    obs, _ = env.reset(seed=5)
    assert obs.shape == (policy.observation_size,) and env.observation_space.contains(obs)
    # At a budget given in the config, an episode ends over it, saying so: the paper's scene (the
    # heavy box ahead in mass-near), driving straight into the box.
    cfg = pushwork.task_config("friction" if policy.task == "friction" else "mass-near")
    cfg["observation"] = policy.task_config["observation"]  # "scene", or "scene-descent"
    cfg["budget"] = {"kind": "joules", "joules": 0.5}
    tight = pushwork.PushEnv(config=cfg, cost="none")
    assert tight.observation_space.shape == (policy.observation_size,)
    tight.reset(seed=5)
    for _ in range(400):
        obs, reward, terminated, truncated, info = tight.step(0)
        if terminated or truncated:
            break
    assert terminated and info["over_budget"] and info["case"] == "over-budget", info
    assert reward <= -100 + 1e-6
    assert tight.summary()["pushing_energy"] > 0.5


def test_the_no_mass_observation_is_a_scene_observation_without_the_masses():
    # `scene-no-mass`: four frames of the scene less the masses (and the ratios that tell them),
    # bounded as every scene observation is, and the same at the start whatever the boxes weigh.
    firsts = []
    for masses in ((10.0, 50.0), (50.0, 10.0)):
        cfg = pushwork.task_config("mass")
        cfg["observation"] = "scene-no-mass"
        cfg["start_noise"] = 0.0
        for box, m in zip(cfg["boxes"], masses):
            box["mass"] = m
        env = pushwork.PushEnv(config=cfg, cost="none")
        assert env.observation_space.shape == (4 * (18 + 2 * 7),)
        assert env.observation_space.high[0] == pushwork.envs.SCENE_BOUND
        with _no_warning():
            check_env(env, skip_render_check=True)
        obs, _ = env.reset(seed=3, options={"configuration": 0})
        assert env.observation_space.contains(obs)
        firsts.append(obs)
        energies = []
        for k in range(30):
            # Turn towards the box at y = +0.7, then push it.
            obs, _, terminated, truncated, info = env.step(1 if k < 4 else 0)
            energies.append(info["pushing_energy"])
            if terminated or truncated:
                break
        # The last frame's step energy is the step's, and the robot pushed a box.
        assert obs[17] == np.float32(energies[-1])
        assert max(energies) > 0
    np.testing.assert_array_equal(firsts[0], firsts[1])
