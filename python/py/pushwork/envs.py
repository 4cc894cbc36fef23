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
#: The largest magnitude of a scene observation's components: a box's mass may be up to 1000 kg
# (the engine's MASS_LIMITS); positions are within POSITION_BOUND, mu within 10, the budget's
# ratios within [0, 4].
SCENE_BOUND = 1000.0

#: Keys `reset(options=...)` accepts.
RESET_OPTIONS = ("task", "config", "edits", "cost", "configuration")


def observation_space(size: int, frame: str = "world") -> spaces.Box:
    """The observation space of `size` values (see `PushEnv`, "Observation Space"): poses within
    their bounds, or, for a scene observation (`frame` "scene", "scene-descent" or "scene-no-mass"),
    every value within +-`SCENE_BOUND` (masses, mu, distances, energies and the budget's ratios)."""
    if frame.startswith("scene"):
        return spaces.Box(low=-SCENE_BOUND, high=SCENE_BOUND, shape=(size,), dtype=np.float32)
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
    """One env of a pushwork task: a two-wheeled Fetch base (a disc of radius 0.25 m) pushes boxes
    in a walled 6.95 x 5.53 m room (OpenRooms scene0420_01), as in Song et al., *Learning to
    Rearrange with Physics-Inspired Risk Awareness* (arXiv 2206.12784) and its code, openvrooms.
    Registered as `pushwork/Friction-v1` (task `friction`) and `pushwork/Mass-v1` (task `mass`).

    ## Description

    * `friction`: one 10 kg box (0.4529 m square) on a floor of two bands, mu 0.2 for y < 0 and
      mu 0.8 above; the goal region (box centre x > 1.2 m, y > 0.4 m) lies on the rough band, so
      a robot that counts energy keeps the box on the slippery band and crosses late.
    * `mass`: two boxes of 10 kg and 50 kg (0.453 x 0.967 m) at (0.7, +-0.7) m on a uniform
      mu 0.5; the task is to push exactly one of them out of the 1.5 m circle around the robot's
      start. `mass-near` puts the 50 kg box 0.9 m ahead and the 10 kg one 0.9 m to the left.

    ## Action Space

    `Discrete(4)`, one action every 0.1 s (10 physics substeps):

    | action | wheel speeds |
    |---|---|
    | 0 | forward, both wheels at v |
    | 1 | turn left in place, (-v/2, +v/2) |
    | 2 | turn right in place, (+v/2, -v/2) |
    | 3 | stop |

    v is half of Fetch's wheel limit (17.4 rad/s, 0.0613 m wheels: about 0.53 m/s forward); the
    wheels' torque and power limits (8.85 N m, 120 W per wheel) hold under load. Any other value
    raises `PushworkError`; a float or a string raises `TypeError`.

    ## Observation Space

    `Box(float32)` of 4 values per body, the robot first, then each box:
    `[x, y, cos(angle), sin(angle)]`, positions within +-16 m (`POSITION_BOUND`), cos and sin in
    [-1, 1]: 8 values for `friction`, 12 for `mass`. The default frame is the world's (the
    paper's: poses only, no velocities, masses or friction). `edits={"observation": "robot"}`
    gives the robot's own frame instead: the start point and each box centre in the robot's frame,
    and the angles relative to the robot's heading, so that the turned configurations of a layout
    look alike.

    `edits={"observation": "scene"}` gives what a physics-aware policy sees, in the robot's frame
    (`Box(float32)` within +-`SCENE_BOUND`, 28 values for `friction`, 35 for `mass`; a `pushwork.Policy`'s
    `observation_names` lists them): the robot's speed and turn rate, the goal (the region's centre
    and size, or the circle's centre and radius), the band line's normal and the robot's side of
    it, the slippery and the rough mu, the episode's energy budget (whether there is one, its factor
    of the scene's least energy, and the budget left over the least energy still needed, both
    clipped to [0, 4]), then per
    box its pose, mass, side of the band line, mu under it, distance to the line and how well it
    fits. The physics-aware policies train on scenes drawn per episode with a budget drawn per
    episode; play one as trained with `policy.make_env()` (its own config), or at one budget by
    setting that config's `budget` (`PushEnv(config=cfg, cost="none")`) to `{"kind": "factor", "factor": 1.3}` (1.3 times
    the scene's least energy), `{"kind": "joules", "joules": 90}` or `{"kind": "none"}`.

    ## Rewards

    * `friction` (the paper's first equation): +10 on success; -10 on a collision step (the robot
      or a box touches a wall, an obstacle or another box, as in openvrooms); `-0.5 c(t)` on a
      step that pushes the box (it moves at least 5 mm); -1 on any other step.
    * `mass` (the second equation): `100 (1 - c(tau))` on success; -10 on a collision step; 0
      otherwise.

    `c(t)` is the step's physical energy normalised to [0, 1] by the bounds seen so far, `c(tau)`
    the episode's over the successful episodes so far; `cost` picks the energy: `pushing-running`
    (the paper's pushing energy, running bounds), `pushing-fixed`, `robot-running` (the wheels'
    work), `exact-running` (the exact friction work), or `none` (c = 1 per step, 0 per episode).

    ## Starting State

    `friction`: the robot at (-1.8, -0.4) m heading +x, the box at (-1.2, -0.4). `mass`: the robot
    at the origin; the scene is turned to one of 4 robot headings, with the boxes swapped or not
    (8 configurations), drawn from the seed unless `reset(options={"configuration": k})` names one.
    `edits={"start_noise": s}` jitters the starts by up to s (m and rad; default 0).

    ## Episode End

    * Termination: success (`friction`: the box centre in the goal region; `mass`: exactly one
      box centre outside the circle), more than 100 collision steps, or, with an energy budget,
      the step whose pushing energy takes the episode above it (reward -100, `info["case"]`
      "over-budget", `info["over_budget"]` True).
    * Truncation: 400 steps (40 s), the task's `max_steps`.

    ## Info

    Every step's `info` carries `cost` (c(t), Safety-Gymnasium's key), every energy in joules
    (`pushing_energy`, `exact_work`, `robot_energy`), `episode_cost` (c(tau) on a successful
    mass step), the reward `case` and the collision count. `summary()` is the episode so far.

    ## Arguments

    * `task`: a named task (`friction`, `mass`, `mass-near`), used when `config` is None.
    * `cost`: the cost variant (`none`, `pushing-running`, `pushing-fixed`, `robot-running`,
      `exact-running`).
    * `config`: a full task config (dict or JSON text; `pushwork.task_config("mass")` gives the
      default to edit).
    * `edits`: changes to the task (`mu_below`, `mu_above`, `masses`, `start_noise`, `drive`,
      `observation`).
    * `render_mode`: None or "rgb_array"; `render_size`: `(width, height)` of frames in pixels.

    `reset(seed=..., options=...)` takes the same `task`, `config`, `edits` and `cost` (a new task
    or cost restarts the cost normaliser) and `configuration`.

    ## Version History

    * v1: box-floor friction inside the contact solve (the crate's `TASK_VERSION` 1, pushwork
      0.2.0).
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
        self.observation_space = observation_space(self._env.observation_size, self.task_config["observation"])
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
        """The episode so far: steps, return, success, energies, alpha(tau), the path on the rougher
        band, the least energy at the start, the budget and whether it was overspent, the box
        pushed out."""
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
