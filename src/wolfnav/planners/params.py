"""Planner parameters: validation (finite numbers in range, with errors that say what to
pass) and their plain JSON form for records."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from wolfnav.errors import ParameterError


def positive(name: str, value: Any) -> float:
    """``value`` as a positive finite float, or ParameterError naming ``name``."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a positive number, got {value!r}") from None
    if not (math.isfinite(v) and v > 0):
        raise ParameterError(f"{name} must be a positive finite number, got {value!r}")
    return v


def non_negative(name: str, value: Any) -> float:
    """``value`` as a non-negative finite float, or ParameterError naming ``name``."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a non-negative number, got {value!r}") from None
    if not (math.isfinite(v) and v >= 0):
        raise ParameterError(f"{name} must be a non-negative finite number, got {value!r}")
    return v


def optional_positive(name: str, value: Any) -> float | None:
    """``None`` or a positive finite float (ParameterError otherwise)."""
    return None if value is None else positive(name, value)


def optional_non_negative(name: str, value: Any) -> float | None:
    """``None`` or a non-negative finite float (ParameterError otherwise)."""
    return None if value is None else non_negative(name, value)


def plain(value: Any) -> Any:
    """``value`` as plain JSON data: NumPy scalars as Python numbers, tuples as lists,
    mappings as dicts with string keys; anything else that JSON cannot hold as its repr."""
    if value is None or isinstance(value, bool | int | float | str):
        return value
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Mapping):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [plain(v) for v in value]
    return repr(value)
