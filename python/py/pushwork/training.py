"""`pushwork.train`: the Rust PPO trainer (`train::Recipe`, what `pushwork train` runs) from
Python, with a progress callback, writing the same policy file and metrics CSV as the CLI."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from typing import Any, Callable, List, Optional

from . import _pushwork
from ._common import cost_name, error, to_json
from .policy import Policy

#: The fields of a recipe (`pushwork train`'s options), with their defaults.
RECIPE_DEFAULTS = json.loads(_pushwork.default_recipe_json())


@dataclass
class Trained:
    """What `train` gives: the policy, the file written (or None) and every update's statistics."""

    policy: Policy
    path: Optional[str]
    history: List[dict] = field(default_factory=list)


def recipe(**fields: Any) -> dict:
    """A recipe dict from keyword fields, checked against the known fields."""
    for k in fields:
        if k not in RECIPE_DEFAULTS:
            raise error(k, f"unknown recipe field `{k}`: expected one of {', '.join(RECIPE_DEFAULTS)}")
    return {k: v for k, v in fields.items() if v is not None}


def command(out: str, **fields: Any) -> str:
    """The `pushwork train ...` command line of a recipe."""
    return _pushwork.recipe_command(to_json(recipe(**fields), "recipe"), os.fspath(out))


def train(
    task: str = "friction",
    cost: str = "pushing-running",
    seed: int = 1,
    steps: int = 1_000_000,
    out: "str | os.PathLike[str] | None" = None,
    progress: Optional[Callable[[dict], Any]] = None,
    threads: int = 0,
    **fields: Any,
) -> Trained:
    """Trains PPO in Rust with the GIL released, exactly as `pushwork train --task TASK --cost
    COST --seed SEED --steps STEPS --out OUT ...` does (same bytes in OUT and OUT.csv).

    Other recipe fields: `preset` ("default" or "paper"), `configuration`, `start_noise`,
    `shaping`, `observation`, `drive`, `ppo` (a dict of `learning_rate`, `num_envs`, `num_steps`,
    `minibatch_size`, `update_epochs`, `ent_coef`, `gamma`, `gae_lambda`, `clip_coef`, `hidden`,
    `anneal_lr`) and `budget`. `progress(stats)` is called after every update with its
    statistics (`update`, `global_step`, `success_rate`, `success_energy`, losses, ...); an
    exception from it (or Ctrl-C) stops training and is raised. `threads`: 0 for every core; the
    result does not depend on it.
    """
    r = recipe(task=task, cost=cost_name(cost), seed=seed, steps=steps, **fields)
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 0:
        raise TypeError(f"threads must be a non-negative integer, got {threads!r}")
    if progress is not None and not callable(progress):
        raise TypeError("progress must be callable")
    history: List[dict] = []

    def cb(text: str) -> None:
        stats = json.loads(text)
        history.append(stats)
        if progress is not None:
            progress(stats)

    path = None if out is None else os.fspath(out)
    text = _pushwork.train(to_json(r, "recipe"), path, cb, threads)
    return Trained(policy=Policy.from_json(text), path=path, history=history)
