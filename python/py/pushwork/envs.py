"""The Gymnasium envs `pushwork/Friction-v1` and `pushwork/Mass-v1`: the Rust env behind
Gymnasium's API, with Safety-Gymnasium's `info["cost"]`."""

from __future__ import annotations

import json
from typing import Any, Optional

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import _pushwork
from ._common import action_index, config_json, cost_name, error

#: Position bound of the observation space (m): the room is 7 x 5.5 m, so poses in any frame fit.
POSITION_BOUND = 16.0

#: Keys `reset(options=...)` accepts.
RESET_OPTIONS = ("task", "config", "edits", "cost", "configuration")


def observation_space(size: int) -> spaces.Box:
    """`[x, y, cos, sin]` per body (robot first): positions within +-16 m, cos and sin in [-1, 1]."""
    low = np.tile(np.array([-POSITION_BOUND, -POSITION_BOUND, -1.0, -1.0], dtype=np.float32), size // 4)
    return spaces.Box(low=low, high=-low, dtype=np.float32)


def check_options(options: Optional[dict]) -> dict:
    if options is None:
        return {}
    if not isinstance(options, dict):
        raise TypeError(f"options must be a dict, got {type(options).__name__}")
    for k in options:
        if k not in RESET_OPTIONS:
            raise error(str(k), f"unknown reset option `{k}`: expected one of {', '.join(RESET_OPTIONS)}")
    return options


def check_seed(seed: Any) -> Optional[int]:
    if seed is None:
        return None
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)):
        raise TypeError(f"seed must be a non-negative integer or None, got {type(seed).__name__}")
    seed = int(seed)
    if not 0 <= seed < 2**64:
        raise error("seed", f"seed {seed} must be in 0..2^64")
    return seed


class PushEnv(gym.Env):
    """One env of a pushwork task.

    Args:
        task: a named task (`friction`, `mass`, `mass-near`), used when `config` is None.
        cost: the cost variant (`none`, `pushing-running`, `pushing-fixed`, `robot-running`,
            `exact-running`).
        config: a full task config (dict or JSON text; see `pushwork.task_config`).
        edits: changes to the task (`mu_below`, `mu_above`, `masses`, `start_noise`, `drive`,
            `observation`).
        render_mode: None or "rgb_array".
        render_size: `(width, height)` of rendered frames in pixels.

    `reset(seed=..., options=...)` takes the same `task`, `config`, `edits` and `cost` (a new
    task or cost restarts the cost normaliser) and `configuration` (a numbered start of the mass
    task's layout). `info` of a step carries every energy (J), `cost` (c(t), Safety-Gymnasium's
    convention), the reward case and the collision count.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        task: str = "friction",
        cost: str = "pushing-running",
        config: Any = None,
        edits: Optional[dict] = None,
        render_mode: Optional[str] = None,
        render_size: tuple = (480, 384),
    ):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise error("render_mode", f"render_mode {render_mode!r} is not one of {self.metadata['render_modes']}")
        self.render_mode = render_mode
        self.render_size = (int(render_size[0]), int(render_size[1]))
        self._task = task
        self._build(config_json(task, config, edits), cost_name(cost))
        self.observation_space = observation_space(self._env.observation_size)
        self.action_space = spaces.Discrete(self._env.action_count)

    def _build(self, cfg: str, cost: str) -> None:
        env = _pushwork.Env(cfg, cost)
        if hasattr(self, "_env") and env.observation_size != self._env.observation_size:
            raise error(
                "config.boxes",
                f"invalid config: `boxes` gives observations of {env.observation_size} values, but this env's "
                f"observation space has {self._env.observation_size}: make a new env for a task with another box count",
            )
        self._env = env
        self._config_text = cfg

    @property
    def task_config(self) -> dict:
        """The task's full config."""
        return json.loads(self._env.config_json())

    @property
    def cost_variant(self) -> str:
        return self._env.cost

    @property
    def digest(self) -> int:
        """FNV-1a digest of every observation since the last reset (as the Rust env's)."""
        return self._env.digest

    def summary(self) -> dict:
        """The episode so far: steps, return, success, energies, alpha(tau), the box pushed out."""
        return self._env.summary()

    def energy_to_go(self) -> float:
        return self._env.energy_to_go()

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        seed = check_seed(seed)
        opts = check_options(options)
        super().reset(seed=seed)
        if any(k in opts for k in ("task", "config", "edits", "cost")):
            cost = cost_name(opts.get("cost", self._env.cost))
            if "task" in opts or "config" in opts:
                cfg = config_json(opts.get("task", self._task), opts.get("config"), opts.get("edits"))
            else:
                cfg = config_json(None, self._config_text, opts.get("edits"))
            self._build(cfg, cost)
        configuration = opts.get("configuration")
        if configuration is not None:
            if isinstance(configuration, bool) or not isinstance(configuration, (int, np.integer)) or configuration < 0:
                raise TypeError(f"options['configuration'] must be a non-negative integer, got {configuration!r}")
            configuration = int(configuration)
        rust_seed = seed if seed is not None else int(self.np_random.integers(0, 2**63))
        obs = self._env.reset(rust_seed, configuration)
        summary = self._env.summary()
        return obs, {"seed": rust_seed, "configuration": summary["configuration"]}

    def step(self, action):
        obs, reward, terminated, truncated, info = self._env.step(action_index(action, 4))
        return obs, reward, terminated, truncated, info

    def render(self, mode: Optional[str] = None):
        """The scene as an RGB array (`height x width x 3` uint8) in render mode "rgb_array"
        (Gymnasium's API: `gym.make(..., render_mode="rgb_array")`, then `render()`; the older
        `render(mode="rgb_array")` works too)."""
        mode = mode if mode is not None else self.render_mode
        if mode is None:
            gym.logger.warn("render() was called without a render_mode; make the env with render_mode='rgb_array'")
            return None
        if mode != "rgb_array":
            raise error("render_mode", f"render mode {mode!r} is not one of {self.metadata['render_modes']}")
        w, h = self.render_size
        return self._env.render(w, h, True)

    def rgb_array(self, width: int = 480, height: int = 384, paths: bool = True) -> np.ndarray:
        """A frame of the scene (`height x width x 3` uint8), whatever the render mode."""
        return self._env.render(int(width), int(height), bool(paths))

    def paths(self):
        """The robot's path and each box's path in this episode, as `[x, y]` lists."""
        return self._env.paths()


class FrictionEnv(PushEnv):
    """`pushwork/Friction-v1`: variable friction pushing (one 10 kg box, mu 0.2 below y = 0, 0.8 above)."""

    def __init__(self, cost: str = "pushing-running", **kwargs):
        kwargs.setdefault("task", "friction")
        super().__init__(cost=cost, **kwargs)


class MassEnv(PushEnv):
    """`pushwork/Mass-v1`: variable mass pushing (10 kg and 50 kg boxes, push exactly one out)."""

    def __init__(self, cost: str = "pushing-running", **kwargs):
        kwargs.setdefault("task", "mass")
        super().__init__(cost=cost, **kwargs)
