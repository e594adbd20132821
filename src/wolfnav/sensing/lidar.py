"""Range sensor: exact 2-D ray casting against circles and line segments.

The robot of the paper "recognizes the obstacle within its range" (§3.2, Figure 2); this
module is that sensor. :func:`cast_rays` is the vectorised geometric kernel (called every
control step), :class:`Lidar` adds a beam pattern, the robot's pose and range noise, and
returns a :class:`Scan`.

Geometry. A beam is the ray ``o + t·d``, ``d = (cos a, sin a)``, ``t ≥ 0``; its range is
the smallest ``t`` at which it meets a circle boundary or a segment, or ``max_range`` when
that is farther or there is none. Both kernels work with the *inverse* range ``1/t``, so
"no hit" is any value ≤ 0 and the nearest hit is a maximum over obstacles (an
``np.maximum.reduce`` over the obstacle axis of an (obstacles, beams) array):

- segment ``p → q`` (relative to ``o``, ``s = q − p``, ``w = cross(p, s) ≠ 0``):
  ``1/t = cross(d, s) / w``. The hit lies on the segment iff ``|n| ≤ 1/t`` with
  ``n = cross(d, p + q) / w`` (i.e. segment parameter ``u ∈ [0, 1]``, which also forces
  ``t > 0``). All three are linear in ``d``, so one matrix product gives them for every
  beam × segment, and ``min(1/t, K(1/t − n), K(1/t + n))`` is ``1/t`` for a hit and ≤ 0
  for a miss (``K`` a large constant, below).
- circle (centre ``c`` relative to ``o``, radius ``r``, ``κ = |c|² − r² > 0``):
  ``1/t = (g + √((r − h)(r + h))) / κ`` with ``g = d·c`` and ``h = cross(d, c)``: the
  cancellation-free form of the near root. Beams pointing away give a negative value.

Tolerances (far above rounding error, far below anything physical):

- a segment is lengthened by ``1e-10`` of its length at each end, so a beam through an
  endpoint or through a vertex shared by two edges is not lost to rounding. ``K`` is
  ``50 / 1e-10``: only a beam through the outermost 1 % of that extension (between
  0.99e-10 and 1e-10 of the length beyond an endpoint) gets a range between hit and miss;
- a beam passing within ``1e-10·r`` of a circle counts as tangent and hits it;
- an origin on or inside a circle (``κ ≤ 0``), or within ``tol = 1e-10·max_range`` of a
  segment, is a robot in collision, and every beam then returns 0;
- a segment whose line passes within ``tol`` of the origin can only be met by a beam
  running along it, which hits the segment's nearer endpoint (the first point of the
  overlap) when it passes within ``2·tol`` of it; other beams parallel to a segment miss it.
- on maps with 64 segments or more, segments whose bounding disc lies beyond
  ``max_range`` are dropped first (exact: they cannot be hit).

Occupancy grids (:func:`cast_rays_grid`). A beam's range is the distance to the first point
of the *closed* occupied squares it meets (the outside of the grid counts as occupied), the
same as intersecting the ray with ``grid.blocked_geometry()``. All crossings of each beam with
the vertical and the horizontal grid lines within range are computed at once as ``(beams, K)``
arrays (no loop over beams, none over steps); at every crossing the two cells on either side of
the crossed line are looked up, or all four when the crossing is a lattice point (within
``1e-9`` cell), and the first crossing that touches an occupied cell gives the range. That is
the walk over the visited cells (the midpoints of consecutive crossings) plus the touch rule
of closed squares, without a sort. Consequences: a beam running exactly along a cell edge
hits where it first touches an occupied cell, and a beam through the shared corner of two
diagonally touching occupied cells hits at that corner (MovingAI forbids cutting such a
corner and so does the oracle). An origin on or inside an occupied cell gives 0 on every beam.

Inputs are validated for shape and finiteness. With the ``fast`` extra the segment and circle
kernels run compiled where that gives the same ranges bit for bit
(:mod:`wolfnav.sensing.ray_kernel`). Timing: ``benchmarks/lidar_speed.py``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from wolfnav._jit import LAZY, resolve
from wolfnav.errors import ParameterError
from wolfnav.robot.kinematics import wrap_shifted
from wolfnav.sensing import ray_kernel, read_kernel
from wolfnav.sensing.ray_kernel import MAX_BEAMS, MAX_CIRCLES
from wolfnav.sensing.scan_kernel import HIT_POINTS, RANGES
from wolfnav.world.maps.grid import OccupancyGrid

__all__ = ["Lidar", "Scan", "cast_rays", "cast_rays_grid"]

# The compiled obstacle kernels, taken from ray_kernel at the first cast, and the whole
# read, from read_kernel at the first read (or set to None).
SEGMENTS_INVERSE = LAZY
CIRCLES_INVERSE = LAZY
READ_SHAPES = LAZY

_U_TOL = 1e-10
_SHARP = 50.0 / _U_TOL
_TANGENT_TOL = 1e-10
_CONTACT_TOL = 1e-10
_CULL_MIN = 64
_FULL_CIRCLE_TOL = 1e-4
_FULL_CIRCLE_BOUND = 2 * math.pi - 1e-6  # beams times their spacing, for a full circle
_TWO_PI = 2.0 * math.pi
_LATTICE_TOL = 1e-9


def _segment_map() -> NDArray[np.float64]:
    """(4, 6) map from a relative segment row [px, py, qx, qy] to three linear forms in d.

    Each pair of columns is the coefficient vector of a form ``(cx, cy)·d``; divided by
    ``w = cross(p, q − p)`` they are ``1/t``, and ``K(1/t ∓ n)`` with
    ``n = cross(d, p + q) / ((1 + 2·_U_TOL)·w)``: the beam meets the (slightly lengthened)
    segment ahead iff both of the last two are ≥ 0.
    """
    c = 1.0 / (1.0 + 2.0 * _U_TOL)
    den = np.array([[0.0, 1.0], [-1.0, 0.0], [0.0, -1.0], [1.0, 0.0]])
    n = np.array([[0.0, -c], [c, 0.0], [0.0, -c], [c, 0.0]])
    return np.hstack((den, _SHARP * (den - n), _SHARP * (den + n)))


def _circle_map() -> NDArray[np.float64]:
    """(3, 15) map from a relative circle row [cx, cy, r] to five forms in (dx, dy, 1).

    They are ``g = d·c``, ``r − h``, ``r + h`` (``h = cross(d, c)``, the signed distance
    from the centre to the beam's line) and the same two with ``r`` enlarged by the
    tangent tolerance, so ``(r − h)(r + h) = r² − h²`` needs no cancelling subtraction.
    """
    rt = math.sqrt(1.0 + 2.0 * _TANGENT_TOL)
    rows = np.zeros((3, 5, 3))
    rows[0, 0, 0] = rows[1, 0, 1] = 1.0
    for slot, sign, scale in ((1, 1.0, 1.0), (2, -1.0, 1.0), (3, 1.0, rt), (4, -1.0, rt)):
        rows[0, slot, 1] = sign
        rows[1, slot, 0] = -sign
        rows[2, slot, 2] = scale
    return rows.reshape(3, 15)


# Transposed so that the kernels work on (coefficient, obstacle) arrays: broadcasting
# then runs along the obstacle axis, which NumPy does far faster than along tiny rows.
_SEG_MAP_T = np.ascontiguousarray(_segment_map().T)
_CIRC_MAP_T = np.ascontiguousarray(_circle_map().T)
_CIRC_KAPPA = np.array([1.0, 1.0, -1.0])
_ORIGIN_3 = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]])
_NO_CIRCLES = (np.empty((3, 0)), np.empty(0))


def _all_finite(x: NDArray) -> bool:
    """True when no entry is NaN or ±inf (a dot product first: one cheap call)."""
    flat = x.ravel() if x.ndim > 1 else x
    if math.isfinite(flat @ flat):
        return True
    return bool(np.isfinite(flat).all())


def _obstacles(a: ArrayLike, cols: int, name: str) -> NDArray[np.float64]:
    arr = np.asarray(a, dtype=np.float64)
    if arr.size == 0:
        return arr.reshape(0, cols)
    if arr.ndim != 2 or arr.shape[1] != cols:
        raise ParameterError(f"{name} must have shape (n, {cols}), got {arr.shape}")
    if not _all_finite(arr):
        raise ParameterError(f"{name} must be finite")
    return arr


def _circles_array(circles: ArrayLike) -> NDArray[np.float64]:
    circ = _obstacles(circles, 3, "circles")
    if circ.shape[0] and np.minimum.reduce(circ[:, 2]) < 0.0:
        raise ParameterError("circle radii must be non-negative")
    return circ


def _max_range(value: float) -> float:
    try:
        r = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"max_range must be a number, got {value!r}") from None
    if not (math.isfinite(r) and r > 0.0):
        raise ParameterError(f"max_range must be positive and finite, got {value!r}")
    return r


def _segments_inverse(
    o: NDArray, dirs: NDArray, max_range: float, tol: float, seg: NDArray
) -> NDArray | float | None:
    """Largest inverse range 1/t per beam over the segments; None when in contact."""
    segments_inverse = resolve(SEGMENTS_INVERSE, ray_kernel, "SEGMENTS_INVERSE")
    if segments_inverse is not None:
        k = seg.shape[0]
        inv = np.empty(dirs.shape[1])
        x = np.empty((6, k))
        if segments_inverse(seg, o, _SEG_MAP_T, dirs, max_range, tol, k >= _CULL_MIN, x, inv):
            return inv
    # Rows px, py, qx, qy relative to the origin, one column per segment.
    rel = np.subtract(seg.T.reshape(2, 2, -1), o[:, None]).reshape(4, -1)
    x = _SEG_MAP_T @ rel
    w = np.add.reduce(rel[:2] * x[:2])
    length = np.hypot(x[0], x[1])
    keep = np.abs(w) > tol * length
    n = w.shape[0]
    n_keep = np.count_nonzero(keep)
    best: NDArray | float = 0.0
    if n_keep < n:
        touched = _near_line(rel[:, ~keep].T, dirs, tol)
        if touched is None:
            return None
        best = touched
    if n >= _CULL_MIN:
        # Worth it on big maps only: drop segments whose bounding disc is out of range.
        mid2 = rel[:2] + rel[2:]
        keep &= np.hypot(mid2[0], mid2[1]) <= length + 2.0 * max_range
        n_keep = np.count_nonzero(keep)
    if n_keep < n:
        if n_keep == 0:
            return best
        x, w = x[:, keep], w[keep]
    x /= w
    forms = x.reshape(3, 2, -1).transpose(0, 2, 1) @ dirs
    inv_t = np.maximum.reduce(np.minimum.reduce(forms, axis=0), axis=0)
    if isinstance(best, np.ndarray):
        np.maximum(inv_t, best, out=inv_t)
    return inv_t


def _near_line(rel: NDArray, dirs: NDArray, tol: float) -> NDArray | float | None:
    """Segments whose line passes within ``tol`` of the origin: contact or collinear beams.

    Such a segment can only be met by a beam running along it, which first touches the
    nearer endpoint; the test is therefore "does the beam pass within tol of an endpoint".
    """
    p = rel[:, :2]
    s = rel[:, 2:] - p
    ss = np.einsum("ij,ij->i", s, s)
    u = np.clip(-np.einsum("ij,ij->i", p, s) / np.where(ss > 0.0, ss, 1.0), 0.0, 1.0)
    closest = p + u[:, None] * s
    if (np.einsum("ij,ij->i", closest, closest) <= tol * tol).any():
        return None
    ends = np.concatenate((p, rel[:, 2:]))
    along = ends @ dirs
    perp = (ends[:, ::-1] * np.array([1.0, -1.0])) @ dirs
    hit = (np.abs(perp) <= 2.0 * tol) & (along > 0.0)
    if not hit.any():
        return 0.0
    along[~hit] = np.inf
    return 1.0 / np.minimum.reduce(along, axis=0)


def _circles_inverse(o: NDArray, dirs3: NDArray, circ: NDArray) -> NDArray | None:
    """Largest inverse range 1/t per beam over the circles; None when in contact.

    ``dirs3`` is (3, b): the beam directions with a row of ones for the constant terms.
    """
    relative = _circles_relative(o, circ)
    if relative is None:
        return None
    rel, kappa = relative
    circles_inverse = resolve(CIRCLES_INVERSE, ray_kernel, "CIRCLES_INVERSE")
    if circles_inverse is not None:
        inv = np.empty(dirs3.shape[1])
        if circles_inverse(rel, kappa, _CIRC_MAP_T, dirs3, inv):
            return inv
    coef = _CIRC_MAP_T @ rel
    coef /= kappa
    forms = coef.reshape(5, 3, -1).transpose(0, 2, 1) @ dirs3
    g, lo, hi, lo_t, hi_t = forms[0], forms[1], forms[2], forms[3], forms[4]
    # (g + √(r² − h²)) / κ for beams within the tangent tolerance, ≤ 0 for the others.
    np.multiply(lo, hi, out=lo)
    np.maximum(lo, 0.0, out=lo)
    np.sqrt(lo, out=lo)
    lo += g
    np.multiply(lo_t, hi_t, out=lo_t)
    lo *= lo_t >= 0.0
    return np.maximum.reduce(lo, axis=0)


def _cast(
    o: NDArray,
    dirs3: NDArray,
    max_range: float,
    circles: NDArray,
    segments: NDArray,
    hits: NDArray | None = None,
) -> NDArray[np.float64]:
    """Ranges for the unit directions in rows 0-1 of ``dirs3`` (3, b); inputs validated.
    With ``hits`` (b,), also writes ``ranges < max_range`` there."""
    floor = _inverse_floor(max_range)
    inv_t = _largest_inverse(o, dirs3, max_range, circles, segments)
    if inv_t is None:  # in contact
        ranges = np.zeros(dirs3.shape[1])
    elif not isinstance(inv_t, np.ndarray):  # nothing in play
        ranges = np.full(dirs3.shape[1], max_range)
    elif RANGES is not None and hits is not None:
        RANGES(inv_t, floor, max_range, hits)
        return inv_t
    else:
        np.maximum(inv_t, floor, out=inv_t)
        ranges = np.divide(1.0, inv_t, out=inv_t)
        np.minimum(ranges, max_range, out=ranges)
    if hits is not None:
        np.less(ranges, max_range, out=hits)
    return ranges


def _inverse_floor(max_range: float) -> float:
    """The smallest inverse range that still means "nothing", chosen so 1/floor ≥ max_range."""
    floor = 1.0 / max_range
    if 1.0 / floor < max_range:
        floor = math.nextafter(floor, 0.0)
    return floor


def _circles_relative(o: NDArray, circ: NDArray) -> tuple[NDArray, NDArray] | None:
    """The circles' centres relative to the origin with their radii (3, m) and their
    ``kappa = |c|² − r²`` (m,), as the circle kernel takes them; None when in contact."""
    rel = circ.T - (_ORIGIN_3 @ o)[:, None]
    kappa = _CIRC_KAPPA @ np.square(rel)
    if np.minimum.reduce(kappa) <= 0.0:
        return None
    return rel, kappa


def _largest_inverse(
    o: NDArray, dirs3: NDArray, max_range: float, circles: NDArray, segments: NDArray
) -> NDArray | float | None:
    """The largest inverse range per beam over the obstacles (b,), a float when no obstacle
    is in play, None when the origin is in contact with one."""
    inv_t: NDArray | float | None = None
    if segments.shape[0]:
        inv_t = _segments_inverse(o, dirs3[:2], max_range, _CONTACT_TOL * max_range, segments)
        if inv_t is None:
            return None
    if circles.shape[0]:
        got = _circles_inverse(o, dirs3, circles)
        if got is None:
            return None
        inv_t = got if inv_t is None else np.maximum(inv_t, got, out=got)
    return 0.0 if inv_t is None else inv_t


def _directions(angles: NDArray) -> NDArray[np.float64]:
    """(3, b): cos, sin of the angles and a row of ones."""
    dirs = np.empty((3, angles.shape[0]))
    np.cos(angles, out=dirs[0])
    np.sin(angles, out=dirs[1])
    dirs[2] = 1.0
    return dirs


def _ray_inputs(
    origin: ArrayLike, angles: ArrayLike, max_range: float
) -> tuple[np.ndarray, np.ndarray, float]:
    """The origin, beam angles and range of a public ray cast, checked."""
    o = np.asarray(origin, dtype=np.float64)
    if o.shape != (2,) or not _all_finite(o):
        raise ParameterError(f"origin must be a finite (x, y) pair, got {origin!r}")
    a = np.asarray(angles, dtype=np.float64)
    if a.ndim != 1 or not _all_finite(a):
        raise ParameterError("angles must be a finite 1-D array")
    r = _max_range(max_range)
    return o, a, r


def cast_rays(
    origin: ArrayLike,
    angles: ArrayLike,
    max_range: float,
    circles: ArrayLike,
    segments: ArrayLike,
) -> NDArray[np.float64]:
    """Range (b,) along each world-frame beam angle to the first circle or segment hit.

    ``circles`` is (m, 3) ``[cx, cy, r]``, ``segments`` is (k, 4) ``[x1, y1, x2, y2]``;
    either may be empty. A beam that meets nothing within ``max_range`` returns exactly
    ``max_range``. An origin inside or on a circle, or on a segment, is a robot in
    collision: every beam returns 0. Tolerances are those of the module docstring.
    """
    o, a, r = _ray_inputs(origin, angles, max_range)
    return _cast(o, _directions(a), r, _circles_array(circles), _obstacles(segments, 4, "segments"))


def _grid_hits(
    u: NDArray,
    v: NDArray,
    du: NDArray,
    dv: NDArray,
    reach: NDArray,
    flat: NDArray,
    su: NDArray,
    sv: NDArray,
) -> NDArray[np.float64]:
    """Parameter (n,) of each beam's first line crossing that touches an occupied cell, or inf.

    Beam i goes from ``(u[i], v[i])`` along the unit ``(du[i], dv[i])`` (cell units) and
    crosses the lines ``u = const``; ``reach`` bounds it (never beyond the grid's box).
    ``flat`` is the occupancy padded by an occupied ring and raveled; ``su``/``sv`` (n,) are
    the flat-index steps of one unit of u / v (the x and y lines are stacked in one call).
    Arrays are ``(K, n)``, crossing k of beam i in column i, so NumPy's inner loops run over
    the beams.
    """
    k = np.arange(int(reach.max()) + 2, dtype=np.float64)[:, None]
    ahead = du > 0.0
    first = np.where(ahead, np.floor(u) + 1.0, np.ceil(u) - 1.0)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        inv = np.where(du != 0.0, 1.0 / du, 0.0)
        # Beams parallel to the lines never cross one: put their first crossing out of reach.
        t0 = np.where(du != 0.0, (first - u) * inv, np.inf)
        t = t0 + k * np.abs(inv)
        valid = t <= reach
        across = (v + 1.0) + t * dv
        row = np.floor(across)
        frac = across - row
        # Flat index (padded grid) of the cell below/left of the crossing: row + 1, line.
        column = first * su + k * np.where(ahead, su, -su)
        index = np.where(valid, row * sv + column, 0.0).astype(np.intp)
    touch = flat[index] | flat[index + su]
    touch &= valid
    near = valid & ((frac < _LATTICE_TOL) | (frac > 1.0 - _LATTICE_TOL))
    if near.any():
        # A lattice point: the two cells of the neighbouring row touch the beam too.
        at, beam = np.nonzero(near)
        other = index[at, beam] + np.where(frac[at, beam] < 0.5, -sv[beam], sv[beam])
        touch[at, beam] |= flat[other] | flat[other + su[beam]]
    hit = np.argmax(touch, axis=0)
    cols = np.arange(t.shape[1])
    return np.where(touch[hit, cols], t[hit, cols], np.inf)


_STRIDES: dict[tuple[int, int], tuple[NDArray, NDArray, NDArray]] = {}


def _strides(grid: OccupancyGrid, b: int) -> tuple[NDArray, NDArray, NDArray]:
    """Per-beam constants of the stacked x/y crossing problem: su, sv and sizes, all (2b,)."""
    h, w = grid.shape
    key = (h, w, b)
    got = _STRIDES.get(key)  # type: ignore[arg-type]
    if got is None:
        su = np.repeat(np.array([1, w + 2], dtype=np.intp), b)
        size = np.repeat(np.array([w, h], dtype=np.float64), b)
        got = (su, su[::-1].copy(), size)
        if len(_STRIDES) > 64:
            _STRIDES.clear()
        _STRIDES[key] = got  # type: ignore[index]
    return got


def _cast_grid(
    o_world: NDArray, dirs: NDArray, max_range: float, grid: OccupancyGrid
) -> NDArray[np.float64]:
    """Ranges (b,) on ``grid`` for unit directions ``dirs`` (2, b); inputs validated."""
    res = grid.resolution
    o = (o_world - grid.origin) / res
    padded = grid.padded
    h, w = grid.shape
    b = dirs.shape[1]
    lo = np.floor(o - _LATTICE_TOL) + 1.0
    hi = np.floor(o + _LATTICE_TOL) + 1.0
    if not (lo[0] >= 1.0 and lo[1] >= 1.0 and hi[0] <= w and hi[1] <= h):
        return np.zeros(b)
    r0, r1, c0, c1 = int(lo[1]), int(hi[1]), int(lo[0]), int(hi[0])
    if padded[r0, c0] or padded[r0, c1] or padded[r1, c0] or padded[r1, c1]:
        return np.zeros(b)
    su, sv, size = _strides(grid, b)
    d = dirs.ravel()
    u = np.repeat(o, b)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        exits = np.where(d > 0.0, size - u, -u) / d
    exits[~(exits >= 0.0)] = np.inf
    # The box exit, a hair beyond so that the crossing of the boundary line itself counts.
    reach = np.minimum(exits[:b], exits[b:]) * (1.0 + 1e-12) + 1e-12
    np.minimum(reach, max_range / res, out=reach)
    across = dirs[::-1].ravel()
    t = _grid_hits(u, u[::-1], d, across, np.tile(reach, 2), padded.ravel(), su, sv)
    ranges = np.minimum(t[:b], t[b:]) * res
    return np.minimum(ranges, max_range, out=ranges)


def cast_rays_grid(
    origin: ArrayLike, angles: ArrayLike, max_range: float, grid: OccupancyGrid
) -> NDArray[np.float64]:
    """Range (b,) along each world-frame beam angle to the first occupied cell of ``grid``.

    Cells are closed squares and the grid's outside is occupied; a beam that meets nothing
    within ``max_range`` returns exactly ``max_range``; an origin on or inside an occupied cell
    (or off the grid) gives 0 everywhere. Exact up to the ``1e-9`` cell tolerance of the module
    docstring (corner and edge rule there).
    """
    if not isinstance(grid, OccupancyGrid):
        raise ParameterError(f"grid must be an OccupancyGrid, got {type(grid).__name__}")
    o, a, r = _ray_inputs(origin, angles, max_range)
    return _cast_grid(o, _directions(a)[:2], r, grid)


@dataclass(frozen=True, eq=False)
class Scan:
    """One sensor reading, all in the world frame; arrays are read-only.

    ``hits[i]`` is ``ranges[i] < max_range``: beam i struck an obstacle.
    """

    origin: NDArray[np.float64]
    angles: NDArray[np.float64]
    ranges: NDArray[np.float64]
    hits: NDArray[np.bool_]
    max_range: float

    def __post_init__(self) -> None:
        for arr in (self.origin, self.angles, self.ranges, self.hits):
            arr.setflags(write=False)

    @cached_property
    def full_circle(self) -> bool:
        """Whether the beams are evenly spread over the whole circle (the last beside the first)."""
        return beam_spacing(self.angles) * self.angles.shape[0] >= _FULL_CIRCLE_BOUND

    @cached_property
    def directions(self) -> NDArray[np.float64]:
        """(2, b): cosine and sine of every beam's angle (computed once, read-only)."""
        dirs = np.empty((2, self.angles.shape[0]))
        np.cos(self.angles, out=dirs[0])
        np.sin(self.angles, out=dirs[1])
        dirs.setflags(write=False)
        return dirs

    @cached_property
    def _points(self) -> NDArray[np.float64]:
        if HIT_POINTS is not None:
            return _hit_points(self.origin, self.ranges, self.hits, self.directions)
        cos, sin = self.directions
        rng = self.ranges[self.hits]
        out = np.empty((rng.shape[0], 2))
        out[:, 0] = self.origin[0] + rng * cos[self.hits]
        out[:, 1] = self.origin[1] + rng * sin[self.hits]
        out.setflags(write=False)
        return out

    def points(self) -> NDArray[np.float64]:
        """World coordinates (h, 2) of the hit points, in beam order (computed once,
        read-only: every consumer of a scan shares them)."""
        return self._points


def _hit_points(
    origin: NDArray[np.float64],
    ranges: NDArray[np.float64],
    hits: NDArray[np.bool_],
    directions: NDArray[np.float64],
) -> NDArray[np.float64]:
    """:meth:`Scan.points` as the compiled loop computes them (read-only)."""
    out = np.empty((ranges.shape[0], 2))
    n = HIT_POINTS(origin, ranges, hits, directions, out)
    out = out[:n]
    out.setflags(write=False)
    return out


def beam_spacing(angles: NDArray[np.float64]) -> float:
    """The angle between the first two beams, wrapped into [0, π] (0 for fewer than two):
    what :attr:`Scan.full_circle` and the memory's fold take of a scan's angles."""
    if angles.shape[0] < 2:
        return 0.0
    return abs(math.remainder(float(angles[1] - angles[0]), _TWO_PI))


def _known_full_circle(relative: NDArray[np.float64]) -> bool | None:
    """:attr:`Scan.full_circle` of every scan with these relative beam angles and a heading
    in [-2π, 2π], or None when a scan's own angles must tell. Such a scan's beam spacing is
    the relative one to within a few units in the last place of 4π, so the answer is the
    same for every such heading unless the beams times the spacing fall within
    ``n * 1e-12`` of the bound."""
    n = relative.shape[0]
    span = beam_spacing(relative) * n
    if abs(span - _FULL_CIRCLE_BOUND) <= n * 1e-12:
        return None
    return span >= _FULL_CIRCLE_BOUND


class Lidar:
    """A planar range finder: ``beams`` rays over ``fov`` centred on the heading.

    For ``fov < 2π`` the beams span ``[−fov/2, fov/2]`` with both edges included (a
    single beam looks straight ahead). For a full circle they are ``2π/beams`` apart
    without repeating the endpoint, one of them straight ahead; a ``fov`` within
    ``1e-4`` rad of 2π (e.g. ``6.2832`` written in a scenario file) counts as a full
    circle. ``noise_std`` is the standard deviation of Gaussian range noise.
    """

    def __init__(self, range: float, fov: float, beams: int, noise_std: float = 0.0) -> None:
        self._range = _max_range(range)
        try:
            fov_f = float(fov)
        except (TypeError, ValueError):
            raise ParameterError(f"fov must be a number, got {fov!r}") from None
        if not (0.0 < fov_f <= _TWO_PI + _FULL_CIRCLE_TOL):
            raise ParameterError(f"fov must be in (0, 2π], got {fov!r}")
        if isinstance(beams, bool) or not isinstance(beams, int | np.integer) or beams < 1:
            raise ParameterError(f"beams must be a positive integer, got {beams!r}")
        try:
            noise = float(noise_std)
        except (TypeError, ValueError):
            raise ParameterError(f"noise_std must be a number, got {noise_std!r}") from None
        if not (math.isfinite(noise) and noise >= 0.0):
            raise ParameterError(f"noise_std must be finite and >= 0, got {noise_std!r}")
        self._beams = int(beams)
        self._noise_std = noise
        if fov_f >= _TWO_PI - _FULL_CIRCLE_TOL:
            self._fov = _TWO_PI
            b = self._beams
            rel = (np.arange(b) - (b - 1) // 2) * (_TWO_PI / b)
        elif self._beams == 1:
            self._fov = fov_f
            rel = np.zeros(1)
        else:
            self._fov = fov_f
            rel = np.linspace(-0.5 * fov_f, 0.5 * fov_f, self._beams)
        rel.setflags(write=False)
        self._relative = rel
        self._full_circle = _known_full_circle(rel)
        self._limits = (self._range, _inverse_floor(self._range), _CONTACT_TOL * self._range)

    @property
    def range(self) -> float:
        """Maximum range; beams that hit nothing report exactly this."""
        return self._range

    @property
    def fov(self) -> float:
        """Field of view in radians (exactly 2π for a full circle)."""
        return self._fov

    @property
    def beams(self) -> int:
        """Number of beams per scan."""
        return self._beams

    @property
    def noise_std(self) -> float:
        """Standard deviation of the Gaussian range noise (0: noise-free)."""
        return self._noise_std

    @property
    def relative_angles(self) -> NDArray[np.float64]:
        """Beam angles (b,) relative to the heading, ascending, read-only."""
        return self._relative

    def __repr__(self) -> str:
        return (
            f"Lidar(range={self.range!r}, fov={self.fov!r}, beams={self.beams!r}, "
            f"noise_std={self.noise_std!r})"
        )

    def scan(
        self,
        pose: ArrayLike,
        circles: ArrayLike,
        segments: ArrayLike,
        rng: np.random.Generator | None = None,
        grid: OccupancyGrid | None = None,
    ) -> Scan:
        """Read the sensor at ``pose`` = (x, y, heading) among the given obstacles.

        ``grid`` (optional) is an occupancy grid read by :func:`cast_rays_grid`; each beam
        reports the nearer of the shapes' and the grid's ranges. Noise, when
        ``noise_std > 0``, needs ``rng``: one normal draw per beam (so the stream advances
        by ``beams`` every scan whatever is hit) is added to the beams that hit, and the
        result is clipped to ``[0, max_range)`` so a hit stays a hit. Beams that miss
        report exactly ``max_range``.
        """
        p = np.asarray(pose, dtype=np.float64)
        if p.shape != (3,) or not _all_finite(p):
            raise ParameterError(f"pose must be a finite (x, y, heading) triple, got {pose!r}")
        if grid is not None and not isinstance(grid, OccupancyGrid):
            raise ParameterError(f"grid must be an OccupancyGrid, got {type(grid).__name__}")
        return self.read(p, _circles_array(circles), _obstacles(segments, 4, "segments"), rng, grid)

    def read(
        self,
        pose: NDArray[np.float64],
        circles: NDArray[np.float64],
        segments: NDArray[np.float64],
        rng: np.random.Generator | None = None,
        grid: OccupancyGrid | None = None,
    ) -> Scan:
        """:meth:`scan` of inputs already checked: a finite float64 ``pose`` (3,), float64
        ``circles`` (n, 3) and ``segments`` (m, 4) as :meth:`scan` accepts them (a world's
        primitives, checked when its scenario was loaded), ``grid`` an occupancy grid or None.
        """
        noisy = self._noise_std > 0.0
        if noisy and not isinstance(rng, np.random.Generator):
            raise ParameterError("a numpy Generator rng is required when noise_std > 0")
        heading = float(pose[2])
        if not noisy and grid is None:
            scan = self._read_shapes(pose, heading, circles, segments)
            if scan is not None:
                return scan
        angles = wrap_shifted(self._relative, heading)
        origin = pose[:2].copy()
        dirs = _directions(angles)
        hits = np.empty(self._beams, dtype=bool)
        ranges = _cast(origin, dirs, self._range, circles, segments, hits)
        if grid is not None:
            np.minimum(ranges, _cast_grid(origin, dirs[:2], self._range, grid), out=ranges)
            np.less(ranges, self._range, out=hits)
        if noisy:
            noise = rng.normal(0.0, self._noise_std, size=self._beams)
            noise += ranges
            np.clip(noise, 0.0, math.nextafter(self._range, 0.0), out=noise)
            ranges = np.where(hits, noise, ranges)
        points = None
        if HIT_POINTS is not None:  # every consumer of a scan asks for them
            points = _hit_points(origin, ranges, hits, dirs)
        return self._scan(origin, heading, angles, dirs, ranges, hits, points)

    def _scan(
        self,
        origin: NDArray[np.float64],
        heading: float,
        angles: NDArray[np.float64],
        dirs: NDArray[np.float64],
        ranges: NDArray[np.float64],
        hits: NDArray[np.bool_],
        points: NDArray[np.float64] | None,
    ) -> Scan:
        """The scan of a read, with what it computed that the scan would compute again: the
        beam directions, the hit points (if given) and, where the heading cannot change
        it, whether the beams close the circle."""
        scan = Scan(origin=origin, angles=angles, ranges=ranges, hits=hits, max_range=self._range)
        directions = dirs[:2]
        directions.setflags(write=False)
        scan.__dict__["directions"] = directions
        if self._full_circle is not None and abs(heading) <= _TWO_PI:
            scan.__dict__["full_circle"] = self._full_circle
        if points is not None:
            points.setflags(write=False)
            scan.__dict__["_points"] = points
        return scan

    def _read_shapes(
        self, pose: NDArray[np.float64], heading: float, circles: NDArray, segments: NDArray
    ) -> Scan | None:
        """:meth:`read` without noise or a grid as one compiled call
        (:mod:`~wolfnav.sensing.read_kernel`), or None where the compiled parts leave the
        answer to NumPy (and in contact with a circle)."""
        read = resolve(READ_SHAPES, read_kernel, "READ_SHAPES")
        m = circles.shape[0]
        if read is None or m == 1 or m > MAX_CIRCLES or self._beams > MAX_BEAMS:
            return None
        origin = pose[:2].copy()
        crel, kappa = _NO_CIRCLES
        if m:
            relative = _circles_relative(origin, circles)
            if relative is None:
                return None
            crel, kappa = relative
        cull = segments.shape[0] >= _CULL_MIN
        done, angles, dirs, ranges, hits, points = read(
            self._relative,
            heading,
            origin,
            self._limits,
            segments,
            _SEG_MAP_T,
            cull,
            (crel, kappa, _CIRC_MAP_T),
        )
        if not done:
            return None
        return self._scan(origin, heading, angles, dirs, ranges, hits, points)
