"""Structural checks of parsed scenario data, with errors that name file, field path and need.

``Reader`` checks what YAML can get wrong (missing or unknown keys, wrong types, NaN, lists of
the wrong length) and turns the ``ParameterError`` of a constructor (``"radius: expected a
positive number, got -1"``) into a ``ScenarioError`` carrying the full path
(``"cup.yaml: obstacles[2].radius: expected a positive number, got -1"``).
"""

from __future__ import annotations

import difflib
import math
import numbers
from collections.abc import Callable, Iterable, Sequence
from typing import Any, NoReturn, TypeVar

from wolfnav.errors import ParameterError, ScenarioError
from wolfnav.world._util import fmt

T = TypeVar("T")


def join(path: str, key: str) -> str:
    """``robot`` + ``start`` -> ``robot.start``."""
    return f"{path}.{key}" if path else key


def index(path: str, i: int) -> str:
    """``obstacles`` + 2 -> ``obstacles[2]``."""
    return f"{path}[{i}]"


def nearest(word: str, choices: Iterable[str]) -> str | None:
    """The closest of ``choices`` to ``word``, or None when nothing is close."""
    found = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.6)
    return found[0] if found else None


def suggestion(word: str, choices: Iterable[str]) -> str:
    """``"; did you mean 'center'?"`` or an empty string."""
    best = nearest(word, choices)
    return f"; did you mean {best!r}?" if best else ""


def kind_of(value: Any) -> str:
    """A YAML-flavoured name of a value's type, for messages."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list | tuple):
        return "a list"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, numbers.Real):
        return "a number"
    return type(value).__name__


def _looks_finite(text: str) -> bool:
    try:
        return math.isfinite(float(text))
    except ValueError:
        return False


class Reader:
    """Reads one scenario mapping; every error message starts with ``label`` (the file)."""

    def __init__(self, label: str) -> None:
        self.label = label

    def fail(self, path: str, message: str) -> NoReturn:
        """Raise ``ScenarioError('<label>: <path>: <message>')``."""
        where = f"{path}: " if path else ""
        raise ScenarioError(f"{self.label}: {where}{message}")

    def build(self, path: str, factory: Callable[..., T], *args: Any, **kwargs: Any) -> T:
        """Call a constructor; its ``ParameterError('field: ...')`` gets ``path.`` in front."""
        try:
            return factory(*args, **kwargs)
        except ParameterError as err:
            raise ScenarioError(f"{self.label}: {join(path, str(err))}") from None

    def mapping(
        self,
        value: Any,
        path: str,
        allowed: Sequence[str],
        required: Sequence[str] = (),
    ) -> dict[str, Any]:
        """A dict whose keys are all in ``allowed`` and include ``required``."""
        if not isinstance(value, dict):
            self.fail(path, f"expected a mapping, got {kind_of(value)} {fmt(value, 60)}")
        for key in value:
            if not isinstance(key, str):
                self.fail(path, f"expected text keys, got the key {fmt(key)}")
            if key not in allowed:
                hint = suggestion(key, allowed)
                if not hint:
                    hint = "; expected one of " + ", ".join(sorted(allowed))
                self.fail(join(path, key), f"unknown key{hint}")
        for key in required:
            if key not in value:
                self.fail(join(path, key), f"missing required field; expected {_WANTS[key]}")
        return value

    def section(
        self, data: dict[str, Any], key: str, allowed: Sequence[str], required: Sequence[str] = ()
    ) -> dict[str, Any]:
        """A sub-mapping of ``data``; missing or null means empty (then required keys fail)."""
        value = data.get(key)
        if value is None:
            value = {}
        return self.mapping(value, key, allowed, required)

    def number(self, value: Any, path: str) -> float:
        """A finite real number (not a boolean, not text)."""
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            extra = ""
            if isinstance(value, str) and _looks_finite(value):
                extra = (
                    " (text, not a number: YAML 1.1 reads an exponent as a number only with a "
                    "dot and a sign, e.g. 1.0e+3)"
                )
            self.fail(path, f"expected a number, got {kind_of(value)} {fmt(value)}{extra}")
        try:
            number = float(value)
        except OverflowError:
            number = math.inf
        if not math.isfinite(number):
            self.fail(path, f"expected a finite number, got {fmt(number)}")
        return number

    def integer(self, value: Any, path: str) -> int:
        """A positive integer; an integral float such as 3000.0 is accepted."""
        number = self.number(value, path)
        if number != int(number) or number < 1:
            self.fail(path, f"expected a positive integer, got {fmt(value)}")
        return int(number)

    def boolean(self, value: Any, path: str) -> bool:
        """``true`` or ``false``."""
        if not isinstance(value, bool):
            self.fail(path, f"expected true or false, got {kind_of(value)} {fmt(value)}")
        return value

    def text(self, value: Any, path: str, nonempty: bool = False) -> str:
        """A string (non-empty if asked)."""
        if not isinstance(value, str):
            self.fail(path, f"expected text, got {kind_of(value)} {fmt(value)}")
        if nonempty and not value.strip():
            self.fail(path, "expected non-empty text, got ''")
        return value

    def numbers(self, value: Any, path: str, length: int, what: str) -> list[float]:
        """A list of exactly ``length`` finite numbers, e.g. a point ``[x, y]``."""
        if not isinstance(value, list | tuple) or len(value) != length:
            got = (
                f"{kind_of(value)} of {len(value)}"
                if isinstance(value, list | tuple)
                else (kind_of(value))
            )
            self.fail(path, f"expected {what} ({length} numbers), got {got} {fmt(value)}")
        return [self.number(v, index(path, i)) for i, v in enumerate(value)]

    def point(self, value: Any, path: str) -> list[float]:
        """A point ``[x, y]``."""
        return self.numbers(value, path, 2, "a point [x, y]")

    def points(self, value: Any, path: str) -> list[list[float]]:
        """A list of points ``[[x, y], ...]`` (the count is checked by the constructor)."""
        if not isinstance(value, list | tuple):
            self.fail(path, f"expected a list of points [x, y], got {kind_of(value)} {fmt(value)}")
        return [self.point(p, index(path, i)) for i, p in enumerate(value)]

    def choice(self, value: Any, path: str, choices: Sequence[str], what: str) -> str:
        """One of ``choices``; an unknown one lists them and suggests the nearest."""
        options = ", ".join(sorted(choices))
        if not isinstance(value, str):
            self.fail(path, f"expected one of {options}, got {kind_of(value)} {fmt(value)}")
        if value not in choices:
            self.fail(
                path,
                f"unknown {what} {value!r}; expected one of {options}{suggestion(value, choices)}",
            )
        return value


_WANTS: dict[str, str] = {
    "bounds": "[xmin, ymin, xmax, ymax]",
    "start": "a point [x, y]",
    "position": "a point [x, y]",
    "center": "a point [x, y]",
    "radius": "a positive number",
    "min": "a point [x, y]",
    "max": "a point [x, y]",
    "points": "a list of points [x, y]",
    "velocity": "a velocity [vx, vy]",
    "speed": "a positive number",
}
