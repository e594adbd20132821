"""Benchmark functions F1–F13 of the original GWO paper (Mirjalili et al. 2014, Table 1).

All are vectorised over a population ``X`` of shape ``(n, d)`` and return ``(n,)``.
``get_function("rastrigin", 30)`` or ``get_function("F9", 30)`` returns a
``BenchmarkFunction`` with its box, known optimum value and location.

Origin-centred functions flatter optimizers whose moves shrink towards the origin or
the centre of the box (GWO's does not, WDO's gravity term does): ``shifted=True`` moves
the optimum by a fixed, seeded random offset, so that it lies uniformly in the central
80 % of the box, and evaluates ``f(x − offset)``.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from wolfnav.errors import ParameterError

__all__ = ["FUNCTIONS", "BenchmarkFunction", "function_names", "get_function"]

_F8_XOPT = 420.968743696169
_F8_PER_DIM = -418.982887272433


def sphere(X: np.ndarray) -> np.ndarray:
    """F1: ``Σ x_i²``."""
    return np.einsum("ij,ij->i", X, X)


def schwefel_2_22(X: np.ndarray) -> np.ndarray:
    """F2: ``Σ |x_i| + Π |x_i|``."""
    A = np.abs(X)
    return A.sum(axis=1) + A.prod(axis=1)


def schwefel_1_2(X: np.ndarray) -> np.ndarray:
    """F3: ``Σ_i (Σ_{j≤i} x_j)²``."""
    S = np.cumsum(X, axis=1)
    return np.einsum("ij,ij->i", S, S)


def schwefel_2_21(X: np.ndarray) -> np.ndarray:
    """F4: ``max_i |x_i|``."""
    return np.abs(X).max(axis=1)


def rosenbrock(X: np.ndarray) -> np.ndarray:
    """F5: ``Σ 100·(x_{i+1} − x_i²)² + (x_i − 1)²``."""
    a = X[:, 1:] - X[:, :-1] ** 2
    b = X[:, :-1] - 1.0
    return (100.0 * a * a + b * b).sum(axis=1)


def step(X: np.ndarray) -> np.ndarray:
    """F6: ``Σ ⌊x_i + 0.5⌋²``."""
    F = np.floor(X + 0.5)
    return np.einsum("ij,ij->i", F, F)


def quartic(X: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """F7: ``Σ i·x_i⁴ + U[0, 1)``, the noise drawn from ``rng`` (one draw per row)."""
    i = np.arange(1, X.shape[1] + 1)
    return (i * X**4).sum(axis=1) + rng.random(X.shape[0])


def schwefel_2_26(X: np.ndarray) -> np.ndarray:
    """F8: ``Σ −x_i·sin(√|x_i|)``; minimum −418.9829·d at ``x_i = 420.9687``."""
    return -(X * np.sin(np.sqrt(np.abs(X)))).sum(axis=1)


def rastrigin(X: np.ndarray) -> np.ndarray:
    """F9: ``Σ x_i² − 10·cos(2π x_i) + 10``."""
    return (X * X - 10.0 * np.cos(2.0 * np.pi * X)).sum(axis=1) + 10.0 * X.shape[1]


def ackley(X: np.ndarray) -> np.ndarray:
    """F10: ``−20·exp(−0.2·√(mean x²)) − exp(mean cos 2πx) + 20 + e``."""
    d = X.shape[1]
    r = np.sqrt(np.einsum("ij,ij->i", X, X) / d)
    c = np.cos(2.0 * np.pi * X).sum(axis=1) / d
    return -20.0 * np.exp(-0.2 * r) - np.exp(c) + 20.0 + math.e


def griewank(X: np.ndarray) -> np.ndarray:
    """F11: ``Σ x_i²/4000 − Π cos(x_i/√i) + 1``."""
    i = np.sqrt(np.arange(1, X.shape[1] + 1))
    return np.einsum("ij,ij->i", X, X) / 4000.0 - np.cos(X / i).prod(axis=1) + 1.0


def _u(X: np.ndarray, a: float, k: float, m: int) -> np.ndarray:
    """The penalty ``Σ u(x_i, a, k, m)`` of F12/F13: ``k·(|x| − a)^m`` outside ``[−a, a]``."""
    return (k * np.maximum(np.abs(X) - a, 0.0) ** m).sum(axis=1)


def penalized_1(X: np.ndarray) -> np.ndarray:
    """F12: generalised penalised function 1 (``y = 1 + (x + 1)/4``); minimum at ``x = −1``."""
    d = X.shape[1]
    Y = 1.0 + (X + 1.0) / 4.0
    s = np.sin(np.pi * Y)
    inner = ((Y[:, :-1] - 1.0) ** 2 * (1.0 + 10.0 * s[:, 1:] ** 2)).sum(axis=1)
    core = 10.0 * s[:, 0] ** 2 + inner + (Y[:, -1] - 1.0) ** 2
    return np.pi / d * core + _u(X, 10.0, 100.0, 4)


def penalized_2(X: np.ndarray) -> np.ndarray:
    """F13: generalised penalised function 2; minimum at ``x = 1``."""
    s3 = np.sin(3.0 * np.pi * X)
    inner = ((X[:, :-1] - 1.0) ** 2 * (1.0 + s3[:, 1:] ** 2)).sum(axis=1)
    last = (X[:, -1] - 1.0) ** 2 * (1.0 + np.sin(2.0 * np.pi * X[:, -1]) ** 2)
    return 0.1 * (s3[:, 0] ** 2 + inner + last) + _u(X, 5.0, 100.0, 4)


@dataclass(frozen=True)
class _Spec:
    key: str
    name: str
    func: Callable[..., np.ndarray]
    lower: float
    upper: float
    x_opt: float  # optimum location, the same in every dimension
    optimum_per_dim: float  # optimum value is this times d (0 for all but F8)
    noisy: bool = False


FUNCTIONS: tuple[_Spec, ...] = (
    _Spec("F1", "sphere", sphere, -100.0, 100.0, 0.0, 0.0),
    _Spec("F2", "schwefel-2.22", schwefel_2_22, -10.0, 10.0, 0.0, 0.0),
    _Spec("F3", "schwefel-1.2", schwefel_1_2, -100.0, 100.0, 0.0, 0.0),
    _Spec("F4", "schwefel-2.21", schwefel_2_21, -100.0, 100.0, 0.0, 0.0),
    _Spec("F5", "rosenbrock", rosenbrock, -30.0, 30.0, 1.0, 0.0),
    _Spec("F6", "step", step, -100.0, 100.0, 0.0, 0.0),
    _Spec("F7", "quartic", quartic, -1.28, 1.28, 0.0, 0.0, noisy=True),
    _Spec("F8", "schwefel-2.26", schwefel_2_26, -500.0, 500.0, _F8_XOPT, _F8_PER_DIM),
    _Spec("F9", "rastrigin", rastrigin, -5.12, 5.12, 0.0, 0.0),
    _Spec("F10", "ackley", ackley, -32.0, 32.0, 0.0, 0.0),
    _Spec("F11", "griewank", griewank, -600.0, 600.0, 0.0, 0.0),
    _Spec("F12", "penalized-1", penalized_1, -50.0, 50.0, -1.0, 0.0),
    _Spec("F13", "penalized-2", penalized_2, -50.0, 50.0, 1.0, 0.0),
)
"""Table 1 of Mirjalili et al. (2014): key, name, function, box, optimum."""


def _norm(s: str) -> str:
    return "".join(ch for ch in s.lower() if ch.isalnum())


_LOOKUP: dict[str, _Spec] = {}
for _s in FUNCTIONS:
    _LOOKUP[_norm(_s.key)] = _s
    _LOOKUP[_norm(_s.name)] = _s
_LOOKUP["penalized"] = _LOOKUP["penalized1"]


def function_names() -> tuple[str, ...]:
    """The canonical names, F1 to F13 in order."""
    return tuple(s.name for s in FUNCTIONS)


@dataclass(frozen=True)
class BenchmarkFunction:
    """One benchmark problem: call it on ``(n, d)`` to get ``(n,)`` costs.

    ``optimum`` is the known minimum value (``None`` where it is not known: the shifted
    F8, whose minimum over the box lies where the unshifted function has left its own
    box) and ``x_opt`` its location ``(d,)`` (``None`` likewise). ``noise_rng`` feeds F7.
    """

    key: str
    name: str
    dim: int
    lower: np.ndarray
    upper: np.ndarray
    optimum: float | None
    x_opt: np.ndarray | None
    shift: np.ndarray | None = None
    noise_rng: np.random.Generator | None = field(default=None, repr=False)
    _func: Callable[..., np.ndarray] = field(default=sphere, repr=False)

    def __call__(self, X: np.ndarray) -> np.ndarray:
        """Costs of the rows of ``X`` (``(n, d)``; a single ``(d,)`` point gives ``(1,)``)."""
        X = np.asarray(X, dtype=float)
        if X.ndim == 1:
            X = X[None, :]
        if X.ndim != 2 or X.shape[1] != self.dim:
            raise ParameterError(
                f"{self.name} expects points of dimension {self.dim}, got shape {X.shape}"
            )
        if self.shift is not None:
            X = X - self.shift
        if self.noise_rng is not None:
            return self._func(X, self.noise_rng)
        return self._func(X)

    @property
    def label(self) -> str:
        """``"F9 rastrigin"`` or ``"F9 rastrigin (shifted)"``."""
        return f"{self.key} {self.name}" + (" (shifted)" if self.shift is not None else "")


def get_function(
    name: str,
    dim: int,
    shifted: bool = False,
    shift_seed: int = 0,
    noise_rng: np.random.Generator | None = None,
) -> BenchmarkFunction:
    """The benchmark ``name`` ("rastrigin", "F9", "f9" ...) in ``dim`` dimensions.

    ``shifted`` moves the optimum to a point drawn uniformly from the central 80 % of the
    box, deterministically from ``(shift_seed, function number, dim)``. F7 (quartic with
    noise) needs ``noise_rng``, a ``numpy.random.Generator``.
    """
    if not isinstance(name, str):
        raise ParameterError("function name must be a string such as 'rastrigin' or 'F9'")
    spec = _LOOKUP.get(_norm(name))
    if spec is None:
        choices = [s.name for s in FUNCTIONS] + [s.key for s in FUNCTIONS]
        close = difflib.get_close_matches(name.lower(), [c.lower() for c in choices], n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise ParameterError(
            f"unknown benchmark function {name!r}{hint} Valid: "
            + ", ".join(f"{s.key}/{s.name}" for s in FUNCTIONS)
        )
    if isinstance(dim, bool) or not isinstance(dim, int | np.integer) or dim < 2:
        raise ParameterError(f"dim must be an integer >= 2, got {dim!r}")
    dim = int(dim)
    if (
        isinstance(shift_seed, bool)
        or not isinstance(shift_seed, int | np.integer)
        or shift_seed < 0
    ):
        raise ParameterError(f"shift_seed must be a non-negative integer, got {shift_seed!r}")
    if spec.noisy:
        if not isinstance(noise_rng, np.random.Generator):
            raise ParameterError(
                f"{spec.key} {spec.name} adds noise: pass noise_rng=numpy.random.default_rng(seed)"
            )
    else:
        noise_rng = None
    lower = np.full(dim, spec.lower)
    upper = np.full(dim, spec.upper)
    x_opt: np.ndarray | None = np.full(dim, spec.x_opt)
    optimum: float | None = spec.optimum_per_dim * dim
    shift = None
    if shifted:
        number = int(spec.key[1:])
        srng = np.random.default_rng([int(shift_seed), number, dim])
        span = spec.upper - spec.lower
        target = srng.uniform(spec.lower + 0.1 * span, spec.upper - 0.1 * span, size=dim)
        shift = target - x_opt
        x_opt = target
        if spec.key == "F8":
            optimum = None
            x_opt = None
    return BenchmarkFunction(
        key=spec.key,
        name=spec.name,
        dim=dim,
        lower=lower,
        upper=upper,
        optimum=optimum,
        x_opt=x_opt,
        shift=shift,
        noise_rng=noise_rng,
        _func=spec.func,
    )
