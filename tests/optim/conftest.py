"""Cost functions shared by the kernel tests: smooth, full of ties, and with holes."""

from __future__ import annotations

import numpy as np
import pytest


def _sphere(x):
    return (x * x).sum(axis=1)


def _plateau(x):  # many ties: rounding to a coarse grid
    return np.round(np.abs(x).sum(axis=1))


def _holes(x):  # NaN and -inf in parts of the box
    c = (x * x).sum(axis=1)
    c[x[:, 0] > 2.0] = np.nan
    c[x[:, 0] < -4.5] = -np.inf
    return c


@pytest.fixture(params=[_sphere, _plateau, _holes], ids=["sphere", "plateau", "holes"])
def cost(request):
    """A cost function over the pack, (n, d) -> (n,)."""
    return request.param
