"""Population optimizers with one vectorised interface: GWO, the MGWO variants, PSO, APSO, WDO.

>>> import numpy as np
>>> from wolfnav import optim
>>> res = optim.make("mgwo").minimize(
...     lambda X: ((X - 1.3) ** 2).sum(axis=1), [-5.0], [5.0],
...     n_agents=10, n_iter=10, rng=np.random.default_rng(0))
>>> bool(abs(res.x[0] - 1.3) < 1e-2), res.n_evals
(True, 110)

Names: ``gwo`` (classic), ``mgwo-a`` (eq 15 control parameter only), ``mgwo-w`` (eq 16
variable weights only), ``mgwo`` (both: the paper's method), ``pso``, ``apso``, ``wdo``; and
another library's optimizer as ``mealpy:CLASS``, ``niapy:CLASS`` or ``nevergrad:NAME``
(:mod:`wolfnav.optim.external`, with the ``metaheuristics`` extra).
"""

from __future__ import annotations

import difflib
import inspect

from wolfnav.errors import ParameterError
from wolfnav.optim.apso import APSO
from wolfnav.optim.base import Optimizer, OptimizeResult, check_bounds
from wolfnav.optim.external import PATTERN, is_external
from wolfnav.optim.external import make as make_external
from wolfnav.optim.gwo import (
    GWO,
    MGWO,
    MGWOA,
    MGWOW,
    control_parameter_cosine,
    control_parameter_linear,
    leader_weights,
)
from wolfnav.optim.pso import PSO
from wolfnav.optim.wdo import WDO

__all__ = [
    "APSO",
    "GWO",
    "MGWO",
    "MGWOA",
    "MGWOW",
    "PATTERN",
    "PSO",
    "WDO",
    "OptimizeResult",
    "Optimizer",
    "available",
    "check_bounds",
    "control_parameter_cosine",
    "control_parameter_linear",
    "is_external",
    "leader_weights",
    "make",
]

_REGISTRY: dict[str, type[Optimizer]] = {
    cls.name: cls for cls in (GWO, MGWOA, MGWOW, MGWO, PSO, APSO, WDO)
}


def available() -> tuple[str, ...]:
    """Names accepted by ``make``, in a stable order (the wolves first)."""
    return tuple(_REGISTRY)


def make(name: str, **params: object) -> Optimizer:
    """The optimizer called ``name`` (see ``available()``, or ``library:CLASS``: see
    :data:`PATTERN`) with hyper-parameters ``params``.

    Unknown names and unknown or out-of-range parameters raise ``ParameterError`` with
    the valid choices.
    """
    if not isinstance(name, str):
        raise ParameterError(f"optimizer name must be a string, one of {', '.join(_REGISTRY)}")
    if is_external(name):
        return make_external(name, **params)
    key = name.strip().lower()
    cls = _REGISTRY.get(key)
    if cls is None:
        close = difflib.get_close_matches(key, _REGISTRY, n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise ParameterError(
            f"unknown optimizer {name!r}{hint} Valid names: {', '.join(_REGISTRY)}, or {PATTERN}"
        )
    allowed = [p for p in inspect.signature(cls.__init__).parameters if p != "self"]
    unknown = sorted(set(params) - set(allowed))
    if unknown:
        valid = ", ".join(allowed) if allowed else "none"
        raise ParameterError(
            f"{key} has no parameter(s) {', '.join(unknown)}; valid parameters: {valid}"
        )
    return cls(**params)
