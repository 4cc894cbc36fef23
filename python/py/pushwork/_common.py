"""Shared helpers: configs as dicts or JSON, input checks that raise clear exceptions."""

from __future__ import annotations

import json
import math
import numbers
from typing import Any, Mapping, Optional

import numpy as np

from . import _pushwork
from ._pushwork import PushworkError

COST_VARIANTS = tuple(_pushwork.cost_variants())
TASKS = ("friction", "mass", "mass-near")


def error(field: Optional[str], message: str) -> PushworkError:
    """A PushworkError naming `field`, worded like the crate's."""
    e = PushworkError(message)
    e.field = field
    return e


def invalid(field: str, reason: str) -> PushworkError:
    return error(field, f"invalid config: `{field}` {reason}")


def check_finite(obj: Any, path: str) -> None:
    """Raises naming the first non-finite float in a nested dict/list (JSON cannot carry NaN)."""
    if isinstance(obj, bool) or obj is None or isinstance(obj, str):
        return
    if isinstance(obj, numbers.Real):
        if not math.isfinite(float(obj)):
            raise invalid(path or "value", f"is {obj}; must be a finite number")
        return
    if isinstance(obj, Mapping):
        for k, v in obj.items():
            if not isinstance(k, str):
                raise error(path or "config", f"invalid config: `{path or 'config'}` has a key {k!r} that is not a string")
            check_finite(v, f"{path}.{k}" if path else k)
        return
    if isinstance(obj, (list, tuple, np.ndarray)):
        for i, v in enumerate(obj):
            check_finite(v, f"{path}[{i}]")
        return
    raise error(path or "config", f"invalid config: `{path or 'config'}` has a value of type {type(obj).__name__}, which JSON cannot carry")


def _plain(obj: Any) -> Any:
    """numpy scalars and arrays to plain Python, for json.dumps."""
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, Mapping):
        return {k: _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    return obj


def to_json(obj: Any, what: str) -> str:
    check_finite(obj, "")
    return json.dumps(_plain(obj), allow_nan=False)


def cost_name(cost: Any) -> str:
    if not isinstance(cost, str):
        raise TypeError(f"cost must be a string, one of {', '.join(COST_VARIANTS)}; got {type(cost).__name__}")
    if cost not in COST_VARIANTS:
        raise error("cost variant", f"unknown cost variant `{cost}`: expected one of {', '.join(COST_VARIANTS)}")
    return cost


def budget_rule(budget: Any) -> dict:
    """An episode energy budget rule as its config dict: `None` or "none" (no budget), "90J",
    "1.3x" (of the scene's least energy), "drawn:0.25:1.05-2.5", or such a dict itself."""
    if budget is None:
        budget = "none"
    if isinstance(budget, str):
        return json.loads(_pushwork.budget_rule_json(budget))
    if isinstance(budget, Mapping):
        return dict(budget)
    raise TypeError(f"budget must be a string such as \"1.3x\" or \"90J\", or a dict; got {type(budget).__name__}")


def task_config(task: str = "friction") -> dict:
    """The full config of a named task (`friction`, `mass`, `mass-near`) as a dict."""
    if not isinstance(task, str):
        raise TypeError(f"task must be a string, got {type(task).__name__}")
    return json.loads(_pushwork.task_config_json(task))


def config_json(task: Optional[str], config: Any, edits: Any) -> str:
    """The validated JSON of a task: a named task or a full config (dict or JSON text), with
    optional edits (`mu_below`, `mu_above`, `masses`, `start_noise`, `drive`, `observation`)."""
    if config is None:
        text = _pushwork.task_config_json(task or "friction") if isinstance(task or "friction", str) else None
        if text is None:
            raise TypeError(f"task must be a string, got {type(task).__name__}")
    elif isinstance(config, str):
        text = config
    elif isinstance(config, Mapping):
        text = to_json(config, "task config")
    else:
        raise TypeError(f"config must be a dict or JSON text, got {type(config).__name__}")
    # Validate (the crate names the field at fault).
    text = _pushwork.apply_edits(text, "{}")
    if edits:
        if not isinstance(edits, Mapping):
            raise TypeError(f"edits must be a dict, got {type(edits).__name__}")
        check_finite(edits, "edits")
        text = _pushwork.apply_edits(text, to_json(edits, "edits"))
    return text


def action_index(action: Any, n: int = 4) -> int:
    """A discrete action as a Python int, or a clear exception."""
    if isinstance(action, np.ndarray):
        if action.shape != ():
            raise error("action", f"action must be one integer in 0..{n}, got an array of shape {action.shape}")
        action = action.item()
    if isinstance(action, (bool, np.bool_)):
        raise TypeError(f"action must be an integer in 0..{n}, got bool {action}")
    if isinstance(action, (numbers.Integral, np.integer)):
        a = int(action)
        if not 0 <= a < n:
            raise error("action", f"action {a} is out of range: the robot has actions 0..{n}")
        return a
    raise TypeError(f"action must be an integer in 0..{n}, got {type(action).__name__} {action!r}")
