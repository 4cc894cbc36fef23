"""`PushVectorEnv`: N pushwork envs stepped inside Rust into numpy buffers, with Gymnasium's
same-step autoreset and the GIL released while they step (`threads` > 1 steps them on a pool of
Rust threads)."""

from __future__ import annotations

import json
from typing import Any, Optional, Sequence, Union

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _pushwork
from ._common import config_json, cost_name, error
from .envs import check_options, check_seed, observation_space

_INFO_KEYS = ("cost", "pushing_energy", "exact_work", "robot_energy", "success", "collision", "pushing")


class PushVectorEnv(VectorEnv):
    """`num_envs` envs of one task and cost variant.

    `step(actions)` takes an int array of length `num_envs` and returns Gymnasium's
    `(obs, rewards, terminations, truncations, infos)`. Autoreset is same-step
    (`AutoresetMode.SAME_STEP`): an env whose episode ends is reset at once; its last observation
    is `infos["final_obs"][i]` (with the mask `infos["_final_obs"]`) and its episode summary
    `infos["final_info"]` (`episode_return`, `steps`, `success`, `pushing_energy`, `alpha`, ...,
    masked by `infos["final_info"]["_success"]` and so on, and `infos["_final_info"]`).
    Every step's infos carry, per env, `cost` (c(t)), `pushing_energy`, `exact_work`,
    `robot_energy`, `success`, `collision` and `pushing`.

    Seeding: `reset(seed=s)` starts env i with seed `s + i`; later episodes draw their seeds from
    a per-env generator, so results do not depend on `threads`.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10, "autoreset_mode": AutoresetMode.SAME_STEP}

    def __init__(
        self,
        num_envs: int = 16,
        task: str = "friction",
        cost: str = "pushing-running",
        config: Any = None,
        edits: Optional[dict] = None,
        threads: int = 1,
        render_mode: Optional[str] = None,
        copy: bool = True,
    ):
        for name, v in (("num_envs", num_envs), ("threads", threads)):
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
                raise TypeError(f"{name} must be an integer, got {type(v).__name__}")
        if render_mode is not None and render_mode != "rgb_array":
            raise error("render_mode", f"render_mode {render_mode!r} is not one of ['rgb_array']")
        self._task = task
        self._threads = int(threads)
        self._cfg = config_json(task, config, edits)
        self._cost = cost_name(cost)
        self._vec = _pushwork.VecEnv(self._cfg, self._cost, int(num_envs), self._threads)
        self.num_envs = int(num_envs)
        self.render_mode = render_mode
        self.single_observation_space = observation_space(self._vec.observation_size, self.task_config["observation"])
        self.single_action_space = spaces.Discrete(4)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._np_random = None
        self._started = False

    @property
    def task_config(self) -> dict:
        return json.loads(self._vec.config_json())

    def reset(self, *, seed: Union[int, Sequence[int], None] = None, options: Optional[dict] = None):
        opts = check_options(options)
        if "configuration" in opts:
            raise error("configuration", "the vector env draws configurations at random; use a config with one configuration")
        if any(k in opts for k in ("task", "config", "edits", "cost")):
            if "task" in opts or "config" in opts:
                cfg = config_json(opts.get("task", self._task), opts.get("config"), opts.get("edits"))
            else:
                cfg = config_json(None, self._cfg, opts.get("edits"))
            cost = cost_name(opts.get("cost", self._cost))
            vec = _pushwork.VecEnv(cfg, cost, self.num_envs, self._threads)
            if vec.observation_size != self._vec.observation_size:
                raise error("config.boxes", "invalid config: `boxes` changes the observation size: make a new vector env")
            self._vec, self._cfg, self._cost = vec, cfg, cost
        if seed is None or isinstance(seed, (int, np.integer)):
            s = check_seed(seed)
            if s is not None:
                self._np_random, _ = gym.utils.seeding.np_random(s)
            elif self._np_random is None:
                self._np_random, _ = gym.utils.seeding.np_random(None)
            if s is None:
                s = int(self._np_random.integers(0, 2**63))
            seeds = [(s + i) % 2**64 for i in range(self.num_envs)]
        else:
            seeds = [check_seed(x) for x in seed]
            if len(seeds) != self.num_envs or any(x is None for x in seeds):
                raise error("seed", f"a list of seeds needs {self.num_envs} integers, got {len(seeds)}")
        obs = self._vec.reset(seeds)
        self._started = True
        return obs, {"seed": np.array(seeds, dtype=np.uint64)}

    def step(self, actions):
        a = np.asarray(actions)
        if a.dtype == np.bool_ or not np.issubdtype(a.dtype, np.integer):
            raise TypeError(f"actions must be integers in 0..4, got an array of dtype {a.dtype}")
        if a.shape != (self.num_envs,):
            raise error("actions", f"`actions` has shape {a.shape}, expected ({self.num_envs},)")
        (obs, rewards, terminated, truncated, cost, pushing_energy, exact_work, robot_energy, success,
         collision, pushing, final_obs, summaries) = self._vec.step(np.ascontiguousarray(a, dtype=np.int64))
        infos = {
            "cost": cost,
            "pushing_energy": pushing_energy,
            "exact_work": exact_work,
            "robot_energy": robot_energy,
            "success": success,
            "collision": collision,
            "pushing": pushing,
        }
        for k in _INFO_KEYS:
            infos["_" + k] = np.ones(self.num_envs, dtype=np.bool_)
        if summaries:
            done = np.array([s is not None for s in summaries], dtype=np.bool_)
            infos["final_obs"] = final_obs
            infos["_final_obs"] = done
            fi = {}
            first = next(s for s in summaries if s is not None)
            for key, v in first.items():
                if isinstance(v, bool):
                    arr = np.zeros(self.num_envs, dtype=np.bool_)
                elif isinstance(v, int) or v is None:
                    arr = np.full(self.num_envs, -1, dtype=np.int64)
                else:
                    arr = np.full(self.num_envs, np.nan, dtype=np.float64)
                for i, s in enumerate(summaries):
                    if s is not None and s[key] is not None:
                        arr[i] = s[key]
                fi[key] = arr
                fi["_" + key] = done
            infos["final_info"] = fi
            infos["_final_info"] = done
        return obs, rewards, terminated, truncated, infos

    def step_random(self, steps: int, seed: int = 0) -> int:
        """Steps `steps` times with uniform random actions drawn in Rust (no Python per step):
        the raw speed of the vector env. Returns the number of episodes that ended."""
        return self._vec.step_random(int(steps), int(seed))

    def digest(self, i: int) -> int:
        return self._vec.digest(int(i))

    def render(self):
        raise error("render", "render a single env (pushwork/Friction-v1 with render_mode='rgb_array')")

    def close_extras(self, **kwargs):
        pass
