"""pushwork for Python: the rapier2d box-pushing engine of *Learning to Rearrange with
Physics-Inspired Risk Awareness* as Gymnasium envs (`pushwork/Friction-v1`, `pushwork/Mass-v1`),
a vector env stepped in Rust, policy files, the Rust PPO trainer, and the paper's grid on Ray
(`python -m pushwork.grid`)."""

from __future__ import annotations

import gymnasium as _gym

from . import _pushwork
from ._common import COST_VARIANTS, TASKS, task_config
from ._pushwork import POLICY_FORMAT_VERSION, TASK_VERSION, PushworkError, rollout_digest
from .envs import FrictionEnv, MassEnv, PushEnv
from .policy import Policy, evaluate
from .training import Trained, train
from .vector import PushVectorEnv

__all__ = [
    "COST_VARIANTS",
    "TASKS",
    "TASK_VERSION",
    "POLICY_FORMAT_VERSION",
    "PushworkError",
    "PushEnv",
    "FrictionEnv",
    "MassEnv",
    "PushVectorEnv",
    "Policy",
    "Trained",
    "evaluate",
    "rollout_digest",
    "task_config",
    "train",
]

#: Gymnasium ids; the version is bumped whenever results could change (it follows the crate's
#: task physics version, TASK_VERSION).
ENV_IDS = {"friction": "pushwork/Friction-v1", "mass": "pushwork/Mass-v1"}


def _register() -> None:
    for task, env_id in ENV_IDS.items():
        if env_id in _gym.registry:
            continue
        _gym.register(
            id=env_id,
            entry_point="pushwork.envs:PushEnv",
            vector_entry_point="pushwork.vector:PushVectorEnv",
            kwargs={"task": task},
            nondeterministic=False,
        )


_register()
