"""Small shared helpers of the world layer: array coercion, value formatting, array equality.

Constructors in this layer raise ``ParameterError`` whose message starts with the field name
(``"radius: expected a positive number, got -1"``), so the scenario loader can prefix the field
path (``obstacles[2].``) and the file name without re-validating values itself.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np
import yaml

from wolfnav.errors import ParameterError


def fmt(value: Any, limit: int = 80) -> str:
    """Format a value the way a YAML author wrote it (``-1``, ``[0, 1]``, ``'abc'``, ``null``)."""
    text = _fmt(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _fmt(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool | np.bool_):
        return "true" if value else "false"
    if isinstance(value, int | np.integer):
        return str(int(value))
    if isinstance(value, float | np.floating):
        return f"{float(value):.6g}"
    if isinstance(value, str):
        return repr(value)
    if isinstance(value, dict):
        return "a mapping {" + ", ".join(f"{k}: {_fmt(v)}" for k, v in value.items()) + "}"
    if isinstance(value, np.ndarray):
        return _fmt(value.tolist())
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_fmt(v) for v in value) + "]"
    return repr(value)


def readonly(array: np.ndarray) -> np.ndarray:
    """Mark an array read-only so frozen objects stay frozen."""
    array.flags.writeable = False
    return array


def as_point(value: Any, name: str) -> np.ndarray:
    """A finite (2,) float array, or ParameterError naming ``name``."""
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"{name}: expected a point [x, y], got {fmt(value)}") from None
    if arr.shape != (2,):
        raise ParameterError(f"{name}: expected a point [x, y], got {fmt(value)}")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name}: expected finite coordinates, got {fmt(arr)}")
    return readonly(arr)


def as_points(value: Any, name: str, min_count: int) -> np.ndarray:
    """A finite (k, 2) float array with k >= ``min_count``, or ParameterError naming ``name``."""
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(
            f"{name}: expected a list of points [x, y], got {fmt(value)}"
        ) from None
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise ParameterError(f"{name}: expected a list of points [x, y], got {fmt(value)}")
    if arr.shape[0] < min_count:
        raise ParameterError(
            f"{name}: expected at least {min_count} points, got {arr.shape[0]}: {fmt(arr)}"
        )
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name}: expected finite coordinates, got {fmt(arr)}")
    return readonly(arr)


# Bounds beyond this many metres from the origin leave too few significant digits for the
# geometry's tolerances (and no planner memory fits them).
MAX_COORDINATE = 1e7


def as_bounds(value: Any, name: str) -> tuple[float, float, float, float]:
    """A finite ``(xmin, ymin, xmax, ymax)`` with xmin < xmax and ymin < ymax."""
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        arr = None
    if arr is None or arr.shape != (4,):
        raise ParameterError(f"{name}: expected [xmin, ymin, xmax, ymax], got {fmt(value)}")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name}: expected finite numbers, got {fmt(arr)}")
    if np.abs(arr).max() > MAX_COORDINATE:
        raise ParameterError(
            f"{name}: expected coordinates within ±{MAX_COORDINATE:g} m, got {fmt(arr)}"
        )
    xmin, ymin, xmax, ymax = (float(v) for v in arr)
    if not (xmin < xmax and ymin < ymax):
        raise ParameterError(
            f"{name}: expected xmin < xmax and ymin < ymax, got {fmt([xmin, ymin, xmax, ymax])}"
        )
    return (xmin, ymin, xmax, ymax)


def as_real(value: Any, name: str, *, positive: bool = False, nonnegative: bool = False) -> float:
    """A finite float (optionally > 0 or >= 0), or ParameterError naming ``name``."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, int | float | np.number):
        raise ParameterError(f"{name}: expected a number, got {fmt(value)}")
    number = float(value)
    if not math.isfinite(number):
        raise ParameterError(f"{name}: expected a finite number, got {fmt(number)}")
    if positive and number <= 0:
        raise ParameterError(f"{name}: expected a positive number, got {fmt(value)}")
    if nonnegative and number < 0:
        raise ParameterError(f"{name}: expected a non-negative number, got {fmt(value)}")
    return number


def as_count(value: Any, name: str, maximum: int | None = None) -> int:
    """A positive integer, at most ``maximum`` (an integral float such as 3000.0 is
    accepted)."""
    expected = "a positive integer" if maximum is None else f"an integer in 1..{maximum}"
    if isinstance(value, bool | np.bool_) or not isinstance(value, int | float | np.number):
        raise ParameterError(f"{name}: expected {expected}, got {fmt(value)}")
    number = float(value)
    if not math.isfinite(number) or number != int(number) or number < 1:
        raise ParameterError(f"{name}: expected {expected}, got {fmt(value)}")
    if maximum is not None and number > maximum:
        raise ParameterError(f"{name}: expected {expected}, got {fmt(value)}")
    return int(number)


def _field_equal(a: Any, b: Any) -> bool:
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.array_equal(np.asarray(a), np.asarray(b))
    if isinstance(a, tuple | list) and isinstance(b, tuple | list):
        return len(a) == len(b) and all(_field_equal(x, y) for x, y in zip(a, b, strict=True))
    return bool(a == b)


def _field_key(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return (value.shape, value.tobytes())
    if isinstance(value, list | tuple):
        return tuple(_field_key(v) for v in value)
    return value


class ArrayEq:
    """Value equality and hashing for frozen dataclasses that hold NumPy arrays.

    Use with ``@dataclass(frozen=True, eq=False)``: the generated ``__eq__`` would compare
    arrays element-wise and fail on ``bool()``.
    """

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return all(
            _field_equal(getattr(self, f.name), getattr(other, f.name))
            for f in dataclasses.fields(self)  # type: ignore[arg-type]
            if f.compare
        )

    def __hash__(self) -> int:
        keys = (
            _field_key(getattr(self, f.name))
            for f in dataclasses.fields(self)  # type: ignore[arg-type]
            if f.compare
        )
        return hash((type(self).__name__, *keys))


class StrictLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that refuses a mapping with a repeated key: plain YAML keeps the
    last one silently, so a second ``robot:`` block would replace the first unnoticed."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        """The mapping of ``node``; ConstructorError naming a key given twice."""
        first: dict[Any, int] = {}
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue
            key = self.construct_object(key_node, deep=True)
            try:
                seen = key in first
            except TypeError:  # an unhashable key: the base class reports it
                continue
            if seen:
                raise yaml.constructor.ConstructorError(
                    "while constructing a mapping",
                    node.start_mark,
                    f"found the key {key!r} twice (first on line {first[key] + 1})",
                    key_node.start_mark,
                )
            first[key] = key_node.start_mark.line
        return super().construct_mapping(node, deep)
