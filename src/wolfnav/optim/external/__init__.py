"""Optimizers of other libraries by name: ``mealpy:CLASS``, ``niapy:CLASS``, ``nevergrad:NAME``.

>>> from wolfnav import optim
>>> optim.make("mealpy:OriginalWOA")  # doctest: +SKIP
MealpyOptimizer('OriginalWOA')

Each adapter runs the library's optimizer with the budget of ours (``n_agents * (n_iter +
1)`` evaluations per ``minimize``), seeded from the ``rng`` passed in, and returns our
:class:`~wolfnav.optim.base.OptimizeResult`. The libraries are imported only when such a
name is made; without them the name says which extra installs them (``pip install
'wolfnav[metaheuristics]'``). See docs/metaheuristics.md.
"""

from __future__ import annotations

from wolfnav.errors import ParameterError
from wolfnav.optim.external.adapter import ExternalOptimizer
from wolfnav.optim.external.budget import EXTRA, LibraryFailure, MissingLibrary
from wolfnav.optim.external.mealpy import MealpyOptimizer
from wolfnav.optim.external.nevergrad import NevergradOptimizer
from wolfnav.optim.external.niapy import NiapyOptimizer

__all__ = [
    "ADAPTERS",
    "EXTRA",
    "PATTERN",
    "ExternalOptimizer",
    "LibraryFailure",
    "MealpyOptimizer",
    "MissingLibrary",
    "NevergradOptimizer",
    "NiapyOptimizer",
    "is_external",
    "make",
]

ADAPTERS: dict[str, type[ExternalOptimizer]] = {
    cls.library: cls for cls in (MealpyOptimizer, NiapyOptimizer, NevergradOptimizer)
}
PATTERN = "mealpy:CLASS, niapy:CLASS or nevergrad:NAME (e.g. mealpy:OriginalWOA)"


def is_external(name: object) -> bool:
    """Whether ``name`` has the form ``library:...`` of an adapter's library."""
    return isinstance(name, str) and name.partition(":")[0].strip().lower() in ADAPTERS


def make(name: str, **params: object) -> ExternalOptimizer:
    """The optimizer ``library:algorithm`` with the library class's hyper-parameters."""
    library, _, algorithm = name.partition(":")
    cls = ADAPTERS.get(library.strip().lower())
    if cls is None or not algorithm.strip():
        raise ParameterError(f"expected {PATTERN}, got {name!r}")
    if "algorithm" in params:
        raise ParameterError(f"{name}: the class is named in the name; leave out algorithm=")
    return cls(algorithm.strip(), **params)
