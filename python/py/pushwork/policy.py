"""`pushwork.Policy`: a policy file (the versioned JSON that `pushwork train`, the lab and Python
all read) to act with and evaluate; `pushwork.evaluate`: `pushwork eval`'s metrics for any
policy, a Python callable included."""

from __future__ import annotations

import json
import math
import os
from typing import Any, Callable, Optional

import numpy as np

from . import _pushwork
from ._common import budget_rule, config_json, cost_name, to_json, error

# The start noise of evaluation episodes (m and rad), the engine's `task::START_NOISE`.
START_NOISE: float = _pushwork.START_NOISE


class Policy:
    """A trained policy. `Policy(path)` reads a policy file; `Policy.from_json(text)` parses one.

    `act(obs)` gives the greedy action of one observation (a length-`observation_size` array),
    `act_batch(obs)` those of an `n x observation_size` array, `probabilities(obs)` the action
    probabilities and the value. `evaluate()` runs `pushwork eval`'s greedy episodes.
    """

    def __init__(self, path: "str | os.PathLike[str]"):
        if not isinstance(path, (str, os.PathLike)):
            raise TypeError(f"Policy takes a path, got {type(path).__name__}; use Policy.from_json for text")
        self._p = _pushwork.Policy.read(os.fspath(path))

    @classmethod
    def from_json(cls, text: str) -> "Policy":
        if not isinstance(text, str):
            raise TypeError(f"from_json takes text, got {type(text).__name__}")
        p = cls.__new__(cls)
        p._p = _pushwork.Policy(text)
        return p

    load = classmethod(lambda cls, path: cls(path))

    task = property(lambda self: self._p.task, doc="The task's name.")
    cost = property(lambda self: self._p.cost, doc="The cost variant it was trained with.")
    command = property(lambda self: self._p.command, doc="The command that trained it.")
    observation_size = property(lambda self: self._p.observation_size)
    observation_names = property(lambda self: self._p.observation_names)
    action_names = property(lambda self: self._p.action_names)
    training_steps = property(lambda self: self._p.training_steps)

    @property
    def task_config(self) -> Optional[dict]:
        t = self._p.task_config_json()
        return None if t is None else json.loads(t)

    def to_json(self) -> str:
        """The file's compact JSON (the bytes `pushwork train` writes)."""
        return self._p.to_json()

    @staticmethod
    def _obs(obs: Any, ndim: int) -> np.ndarray:
        a = np.asarray(obs)
        if a.dtype == object or not (np.issubdtype(a.dtype, np.floating) or np.issubdtype(a.dtype, np.integer)):
            raise TypeError(f"obs must be a numeric array, got dtype {a.dtype}")
        if a.ndim != ndim:
            raise error("obs", f"`obs` has {a.ndim} dimensions, expected {ndim}")
        return np.ascontiguousarray(a, dtype=np.float32)

    def act(self, obs: Any) -> int:
        return self._p.act(self._obs(obs, 1))

    __call__ = act

    def act_batch(self, obs: Any) -> np.ndarray:
        return self._p.act_batch(self._obs(obs, 2))

    def probabilities(self, obs: Any):
        return self._p.probabilities(self._obs(obs, 1))

    def make_env(self, **kwargs):
        """A Gymnasium env of the task and cost variant this policy was trained on."""
        from .envs import PushEnv

        cfg = self.task_config
        if cfg is None:
            raise error("task_config", "this policy has no task config (CartPole)")
        kwargs.setdefault("cost", self.cost or "none")
        return PushEnv(config=cfg, **kwargs)

    def evaluate(self, episodes: int = 30, seed: int = 0, start_noise: float = START_NOISE, edits: Optional[dict] = None,
                 trajectories: bool = False, budget: Any = None, scenes: Optional[str] = None,
                 scene_seed: int = 0, scripted: bool = False, sampled: bool = False,
                 detour_gain: Optional[float] = None) -> dict:
        """`pushwork eval`: greedy episodes on the policy's task (`sampled`: actions drawn from the
        policy's distribution instead, seeded by each episode's seed); the report as a dict. `budget` is
        every episode's energy budget, seen by a physics-aware policy (`--budget-rule`: None or
        "none", "90J", "1.3x" of the scene's least energy). `scenes` (`--scenes`): None or "task"
        for the policy's own, "random" for scenes drawn from the task's distribution (episode i
        with `scene_seed + i`), or a paper's scene by name ("friction", "mass-0" to "mass-7",
        "mass-near-0" to "mass-near-3"). `scripted`: time a scripted push of each box too (mass
        tasks), for the report's `quicker_rate`. With `trajectories` each run also lists its
        `actions` by index. `detour_gain` (`--detour-gain`, with `scenes="random"` in the friction
        task): only scenes where a detour along the slippery band pays, a straight push costing at
        least that many times the least energy."""
        opts = {"episodes": episodes, "seed": seed, "start_noise": start_noise, "trajectories": trajectories,
                "budget_rule": budget_rule(budget), "scripted": scripted, "sampled": sampled,
                "detour_gain": detour_gain}
        if scenes is None or scenes == "task":
            opts["scenes"] = {"kind": "task"}
        elif scenes == "random":
            opts["scenes"] = {"kind": "random", "seed": scene_seed}
        elif isinstance(scenes, str):
            opts["scenes"] = {"kind": "named", "name": scenes}
        else:
            raise TypeError(f"scenes must be None, 'task', 'random' or a scene's name, got {scenes!r}")
        if edits:
            opts["edits"] = edits
        return json.loads(self._p.evaluate_json(to_json(opts, "eval options")))

    def __repr__(self):
        return f"Policy(task={self.task!r}, cost={self.cost!r}, steps={self.training_steps})"


def _mean(xs):
    xs = list(xs)
    return sum(xs) / len(xs) if xs else math.nan


def _median(xs):
    v = sorted(x for x in xs if math.isfinite(x))
    if not v:
        return math.nan
    n = len(v)
    return v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])


def _percentile(xs, q):
    v = sorted(x for x in xs if math.isfinite(x))
    if not v:
        return math.nan
    rank = math.ceil(q * len(v))
    return v[min(max(rank, 1), len(v)) - 1]


def evaluate(
    act: Callable[[np.ndarray], int],
    task: str = "friction",
    cost: str = "pushing-running",
    config: Any = None,
    episodes: int = 30,
    seed: int = 0,
    start_noise: float = START_NOISE,
    edits: Optional[dict] = None,
    budget: Any = None,
) -> dict:
    """`pushwork eval`'s greedy episodes and metrics for any policy `act(obs) -> action` (a
    `pushwork.Policy`, a Stable-Baselines3 model's predict, ...): episode i starts from seed
    `seed + i` (configuration `i mod count` on a turned layout), start noise `START_NOISE` (the
    engine's, 0.05 m and rad), no shaping,
    every episode with the energy budget `budget` (None: none; "90J", "1.3x" of the scene's least
    energy), whatever budget rule the config trains with. Gives the same numbers as
    `Policy.evaluate` for a pushwork policy."""
    from .envs import PushEnv
    if isinstance(episodes, bool) or not isinstance(episodes, int) or not 1 <= episodes <= 100_000:
        raise error("episodes", "invalid config: `episodes` must be 1 to 100000")
    cfg = json.loads(config_json(task, config, edits))
    cfg["start_noise"] = start_noise
    cfg["shaping"] = 0.0
    cfg["budget"] = budget_rule(budget)
    env = PushEnv(config=cfg, cost=cost_name(cost))
    raw = env.unwrapped._env
    count, turned = raw.configuration_count, raw.is_turned
    runs = []
    for i in range(episodes):
        obs = raw.reset(seed + i, i % count if turned else None)
        while True:
            obs, _, term, trunc, _ = raw.step(int(act(obs)))
            if term or trunc:
                break
        runs.append(raw.summary())
    ok = [r for r in runs if r["success"]]
    region = cfg["goal"]["kind"] == "region"
    alpha = [r["alpha"] for r in ok] if region else []
    configs = []
    if not region:
        for c in range(count):
            mine = [r for r in runs if r["configuration"] == c]
            configs.append({
                "configuration": c,
                "episodes": len(mine),
                "successes": sum(r["success"] for r in mine),
                "heavy": sum(r["heavy_chosen"] is True for r in mine),
            })
    return {
        "task": cfg["name"],
        "episodes": len(runs),
        "success_rate": _mean(float(r["success"]) for r in runs),
        "mean_energy": _mean(r["pushing_energy"] for r in ok),
        "mean_exact_work": _mean(r["exact_work"] for r in ok),
        "mean_robot_energy": _mean(r["robot_energy"] for r in ok),
        "mean_return": _mean(r["episode_return"] for r in runs),
        "alpha": alpha,
        "median_alpha": _median(alpha),
        "mean_rough_path": _mean(r["rough_path"] for r in ok if math.isfinite(r["rough_path"])),
        "heavy_rate": math.nan if region else _mean(float(r["heavy_chosen"] is True) for r in ok),
        "configurations": configs,
        "mean_steps": _mean(r["steps"] for r in runs),
        "mean_energy_all": _mean(r["pushing_energy"] for r in runs),
        "energy_p90": _percentile([r["pushing_energy"] for r in runs], 0.9),
        "mean_least_energy": _mean(r["least_energy"] for r in runs if math.isfinite(r["least_energy"])),
        "within_budget": _mean(float(r["pushing_energy"] <= r["budget"]) for r in runs if r["budget"] is not None),
        "over_budget_rate": _mean(float(r["over_budget"]) for r in runs),
        "runs": runs,
    }
