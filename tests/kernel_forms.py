"""The forms a compiled kernel is tested in: as plain Python and, with Numba, compiled."""

from __future__ import annotations

from typing import Any

import pytest


def forms(loops: Any, compiled: Any, python_id: str = "python-loops") -> list[Any]:
    """``pytest.param`` of ``loops`` (the kernel as plain Python) and of ``compiled`` (it
    compiled, or None without Numba, then left out), for ``parametrize``."""
    params = [pytest.param(loops, id=python_id)]
    if compiled is not None:
        params.append(pytest.param(compiled, id="compiled"))
    return params
