"""The base of the adapters: a library's optimizer class by name, behind our ``minimize``.

An adapter is made with the library's class name (``OriginalWOA``) and that class's
hyper-parameters; the pack size and the iterations come from ``minimize`` as for our
optimizers. The class is looked up when ``make`` is called, so a missing library or an
unknown name fails there, with the extra to install or the close matches.
"""

from __future__ import annotations

import contextlib
import difflib
import inspect
import logging
import warnings
from abc import abstractmethod
from collections.abc import Iterator, Mapping
from typing import Any, ClassVar

from wolfnav.errors import ParameterError
from wolfnav.optim.base import Optimizer
from wolfnav.optim.external.budget import need


@contextlib.contextmanager
def quiet() -> Iterator[None]:
    """No warnings and no log records below ERROR while a library runs."""
    previous = logging.root.manager.disable
    logging.disable(logging.WARNING)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            yield
    finally:
        logging.disable(previous)


def pick(library: str, wanted: str, classes: Mapping[str, Any]) -> str:
    """The key of ``classes`` called ``wanted`` (case-insensitive when that is unambiguous),
    or a ``ParameterError`` listing the close matches."""
    if wanted in classes:
        return wanted
    folded = [k for k in classes if k.lower() == wanted.lower()]
    if len(folded) == 1:
        return folded[0]
    by_lower = {k.lower(): k for k in classes}
    close = difflib.get_close_matches(wanted.lower(), by_lower, n=5, cutoff=0.5)
    hint = (
        f"; close matches: {', '.join(f'{library}:{by_lower[c]}' for c in close)}" if close else ""
    )
    raise ParameterError(
        f"{library} has no optimizer {wanted!r}{hint} ({len(classes)} known to {library})"
    )


class ExternalOptimizer(Optimizer):
    """An optimizer of another library, ``library:algorithm``, with its ``params``."""

    library: ClassVar[str] = ""
    # Keyword arguments the adapter sets itself (the pack size, the budget, the seed).
    reserved: ClassVar[tuple[str, ...]] = ()

    def __init__(self, algorithm: str, **params: Any) -> None:
        need(self.library, f"{self.library}:{algorithm}")
        self.algorithm = pick(self.library, algorithm, self.classes())
        self.hyper = dict(params)
        self.name = f"{self.library}:{self.algorithm}"  # type: ignore[misc]
        taken = sorted(set(self.hyper) & set(self.reserved))
        if taken:
            raise ParameterError(
                f"{self.name}: {', '.join(taken)} are set by wolfnav (n_agents, n_iter and the "
                "budget); leave them out"
            )
        accepted = self.accepted()
        unknown = sorted(set(self.hyper) - accepted) if accepted is not None else []
        if unknown:
            raise ParameterError(
                f"{self.name} has no parameter(s) {', '.join(unknown)}; valid parameters: "
                f"{', '.join(sorted(accepted or ())) or 'none'}"
            )

    @classmethod
    @abstractmethod
    def classes(cls) -> Mapping[str, Any]:
        """The library's optimizers by name (imports the library)."""

    def target(self) -> Any:
        """The library's class (or factory) of this optimizer."""
        return self.classes()[self.algorithm]

    def accepted(self) -> set[str] | None:
        """The hyper-parameters the library's class takes (None: any)."""
        try:
            sig = inspect.signature(self.target())
        except (TypeError, ValueError):
            return None
        kinds = (inspect.Parameter.KEYWORD_ONLY, inspect.Parameter.POSITIONAL_OR_KEYWORD)
        return {n for n, p in sig.parameters.items() if p.kind in kinds} - set(self.reserved)

    def params(self) -> dict[str, object]:
        """The library's class name and the hyper-parameters given to ``make``."""
        return {"algorithm": self.algorithm, **self.hyper}

    def __repr__(self) -> str:
        extra = "".join(f", {k}={v!r}" for k, v in self.hyper.items())
        return f"{type(self).__name__}({self.algorithm!r}{extra})"
