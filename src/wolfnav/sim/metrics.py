"""Episode metrics: the JSON contract of DESIGN.md."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from wolfnav._jit import jit

STATUSES = ("reached", "collision", "unreachable", "timeout", "stuck")


@dataclass(frozen=True)
class Metrics:
    """What one episode measured.

    An episode ends at its first contact, so ``collisions`` is 1 when it ended with status
    ``collision`` and 0 otherwise (kept as a count: it is DESIGN.md's JSON contract, and
    what every results file and table reads); ``collided_with`` says what the robot's disc
    touched then, ``"static"`` (a static obstacle, a wall or an occupied map cell; also
    when a moving obstacle was touched in the same step) or ``"moving"``, and is None
    without a collision. ``min_clearance`` is the smallest distance between the robot's
    disc and any obstacle or wall over the run (negative only at the contact that ended
    it). ``optimal_length`` is the oracle's
    shortest path with the whole static map known, from the start to the target's
    position at the end of the episode, minus the goal tolerance (the robot only has to
    enter the tolerance disc); ``length_ratio`` is ``path_length / optimal_length``.
    ``scen_optimal_length`` (MovingAI runs only) is the ``.scen`` row's octile optimum times
    the map resolution, start to goal cell centre (no tolerance subtracted).
    ``dithering`` is :func:`retrace_share`: the share of the path that drove again over
    ground driven before (0 never came back, about 0.5 out and back, towards 1 oscillating);
    NaN for a path of zero length.
    """

    status: str
    path_length: float
    steps: int
    sim_time: float
    collisions: int
    collided_with: str | None
    min_clearance: float
    total_turn: float
    plan_ms_median: float
    plan_ms_p99: float
    optimal_length: float
    length_ratio: float
    final_distance: float
    dithering: float
    scen_optimal_length: float | None = None

    def to_dict(self) -> dict[str, float | int | str | None]:
        """A JSON-ready dict (non-finite floats become None; no ``scen_optimal_length``
        unless the scenario came from a ``.scen`` row)."""
        out: dict[str, float | int | str | None] = {}
        for key, value in asdict(self).items():
            if key == "scen_optimal_length" and value is None:
                continue
            if isinstance(value, float) and not math.isfinite(value):
                out[key] = None
            else:
                out[key] = value
        return out


def path_length(trajectory: np.ndarray) -> float:
    """Length of the driven polyline."""
    return float(np.linalg.norm(np.diff(trajectory[:, :2], axis=0), axis=1).sum())


def total_turn(trajectory: np.ndarray) -> float:
    """Sum of absolute heading changes (rad)."""
    dh = np.diff(trajectory[:, 2])
    return float(np.abs(np.remainder(dh + np.pi, 2 * np.pi) - np.pi).sum())


# retrace_share's constants, in robot radii (docs/bench.md gives the reasons), and its
# bound on the samples (a path of more than 250 000 radii is sampled more coarsely).
RETRACE_STEP = 0.25
RETRACE_GAP = 4.0
MAX_SAMPLES = 1_000_000


def resample(xy: np.ndarray, step: float) -> tuple[np.ndarray, np.ndarray]:
    """The polyline ``xy`` (n, 2) cut into pieces of arc length ``step``, or of its length
    / ``MAX_SAMPLES`` when that is longer (the last piece shorter): each piece's midpoint
    (m, 2) and its length (m,); none for a zero length."""
    d = np.diff(xy, axis=0)
    seg = np.hypot(d[:, 0], d[:, 1])
    moved = seg > 0
    xy = xy[np.concatenate(([True], moved))]
    arc = np.concatenate(([0.0], np.cumsum(seg[moved])))
    step = max(step, arc[-1] / MAX_SAMPLES)
    starts = np.arange(math.ceil(arc[-1] / step)) * step
    lengths = np.minimum(step, arc[-1] - starts)
    mid = starts + lengths / 2
    return np.column_stack((np.interp(mid, arc, xy[:, 0]), np.interp(mid, arc, xy[:, 1]))), lengths


@jit
def _retraced(
    points: np.ndarray,
    corner: np.ndarray,
    stride: int,
    keys: np.ndarray,
    order: np.ndarray,
    eps: float,
    gap: int,
) -> np.ndarray:
    """The loop of :func:`retraced`: ``corner`` (m, 2) is the first cell of the 2 x 2 block
    around each sample, a cell's key its column + row * ``stride``, ``keys`` the samples'
    keys sorted and ``order`` the samples in that order, by index within a key (so the scan
    of a cell stops at its first sample too recent)."""
    n = points.shape[0]
    out = np.zeros(n, dtype=np.bool_)
    for i in range(gap, n):
        for c in range(4):
            key = (corner[i, 0] + c % 2) + (corner[i, 1] + c // 2) * stride
            k = np.searchsorted(keys, key)
            while k < n and keys[k] == key and order[k] <= i - gap:
                j = order[k]
                if math.hypot(points[i, 0] - points[j, 0], points[i, 1] - points[j, 1]) <= eps:
                    out[i] = True
                    break
                k += 1
            if out[i]:
                break
    return out


def retraced(points: np.ndarray, eps: float, gap: int) -> np.ndarray:
    """Which of the samples ``points`` (m, 2) lie within ``eps`` of a sample at least
    ``gap`` places earlier.

    Each sample looks at the earlier samples in the 2 x 2 cells of side ``2 eps`` that hold
    its disc of radius ``eps``, oldest first, and stops at the first one near enough: about
    linear in m even when the path runs many times over the same ground (where listing all
    pairs of neighbours is quadratic).
    """
    q = (points - points.min(axis=0)) / (2 * eps)
    cells = np.floor(q).astype(np.int64) + 1
    corner = np.floor(q - 0.5).astype(np.int64) + 1
    stride = int(cells[:, 0].max()) + 2
    keys = cells[:, 0] + cells[:, 1] * stride
    order = np.argsort(keys, kind="stable")
    return _retraced(points, corner, stride, keys[order], order, float(eps), int(gap))


def retrace_share(trajectory: np.ndarray, radius: float) -> float:
    """The share of the driven length that ran over ground driven before (the dithering
    measure; NaN when the robot did not move).

    The (x, y) path is resampled every ``RETRACE_STEP`` radii of arc length (so the value
    does not depend on ``dt``; coarser beyond ``MAX_SAMPLES`` samples); a sample retraces
    when it lies within one radius of a sample at least ``RETRACE_GAP`` radii of driving
    earlier, which leaves out the samples just behind it, a curve and a loop around a point
    under the robot's disc.
    """
    points, lengths = resample(trajectory[:, :2], RETRACE_STEP * radius)
    if len(points) == 0:
        return math.nan
    gap = math.ceil(RETRACE_GAP * radius / lengths[0] - 1e-9)  # lengths[0]: the step taken
    return float(lengths[retraced(points, radius, gap)].sum() / lengths.sum())


def percentile_ms(plan_seconds: np.ndarray, q: float) -> float:
    """A percentile of planning times in milliseconds (NaN when there are none)."""
    if plan_seconds.size == 0:
        return math.nan
    return float(np.percentile(plan_seconds, q) * 1e3)
