"""The range sensor: a beam pattern about the robot's heading, read among shapes and grids.

The robot of the paper "recognizes the obstacle within its range" (§3.2, Figure 2); this
module is that sensor. :class:`Lidar` holds the beam pattern and the range noise; a read
wraps the beam angles about the heading, casts them against the world's circles and
segments (:func:`wolfnav.sensing.rays.cast_shapes`) and occupancy grid
(:func:`wolfnav.sensing.grid_rays.cast_grid`), adds the noise and returns a :class:`Scan`
with its hit points, all in one compiled call. Timing: ``benchmarks/lidar_speed.py``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from wolfnav._jit import jit
from wolfnav.errors import ParameterError
from wolfnav.robot.angle_kernel import wrap_one
from wolfnav.sensing.grid_rays import cast_grid, cast_rays_grid
from wolfnav.sensing.rays import all_finite, cast_rays, cast_shapes, max_range_of, obstacles
from wolfnav.world.maps.grid import OccupancyGrid

__all__ = ["Lidar", "Scan", "beam_spacing", "cast_rays", "cast_rays_grid"]

_FULL_CIRCLE_TOL = 1e-4
_FULL_CIRCLE_BOUND = 2 * math.pi - 1e-6  # beams times their spacing, for a full circle
_TWO_PI = 2.0 * math.pi
_NO_GRID = np.ones((0, 0), dtype=bool)
_NO_GRID.setflags(write=False)  # as a grid's padded occupancy: one compiled read
_NO_NOISE = np.empty(0)
_ZERO_XY = np.zeros(2)


def _frozen(a: NDArray[np.float64], cols: int) -> NDArray[np.float64]:
    """``a`` as a read-only C-contiguous (n, cols) view (a world's primitives are read-only
    or not: one layout, one compiled read)."""
    a = np.ascontiguousarray(a, dtype=np.float64).reshape(-1, cols)
    if a.flags.writeable:
        a = a.view()
        a.flags.writeable = False
    return a


@jit
def hit_points(
    origin: np.ndarray, ranges: np.ndarray, hits: np.ndarray, dirs: np.ndarray, out: np.ndarray
) -> int:
    """Write ``origin + range * (cos, sin)`` of every hit beam to ``out`` (in beam order);
    return how many. ``dirs`` is (2, b)."""
    n = 0
    for b in range(ranges.shape[0]):
        if hits[b]:
            out[n, 0] = origin[0] + ranges[b] * dirs[0, b]
            out[n, 1] = origin[1] + ranges[b] * dirs[1, b]
            n += 1
    return n


@jit
def _read(
    relative: np.ndarray,
    heading: float,
    origin: np.ndarray,
    limits: np.ndarray,
    circles: np.ndarray,
    segments: np.ndarray,
    padded: np.ndarray,
    grid_at: np.ndarray,
    noise: np.ndarray,
    angles: np.ndarray,
    dirs: np.ndarray,
    ranges: np.ndarray,
    hits: np.ndarray,
    points: np.ndarray,
) -> int:
    """One read: write the beam angles (wrapped into (−π, π]), their directions (2, b), the
    ranges, hits and hit points; return the number of hits.

    ``limits`` = (max range, the largest range below it); ``padded`` is the grid's occupancy
    with an occupied ring ((0, 0): no grid) and ``grid_at`` its lower-left corner and cell
    size; ``noise`` (b,) is added to the beams that hit ((0,): none).
    """
    max_range, top = limits[0], limits[1]
    b = relative.shape[0]
    for i in range(b):
        a = wrap_one(relative[i] + heading)
        angles[i] = a
        dirs[0, i] = math.cos(a)
        dirs[1, i] = math.sin(a)
    cast_shapes(origin, dirs, max_range, circles, segments, ranges)
    if padded.shape[0]:
        on_grid = np.empty(b)
        cast_grid(origin, dirs, max_range, padded, grid_at[:2], grid_at[2], on_grid)
        for i in range(b):
            ranges[i] = min(ranges[i], on_grid[i])
    for i in range(b):
        hits[i] = ranges[i] < max_range
        if hits[i] and noise.shape[0]:
            ranges[i] = min(max(ranges[i] + noise[i], 0.0), top)
    return hit_points(origin, ranges, hits, dirs, points)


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
        out = np.empty((self.ranges.shape[0], 2))
        dirs = np.ascontiguousarray(self.directions)
        out = out[: hit_points(self.origin, self.ranges, self.hits, dirs, out)]
        out.setflags(write=False)
        return out

    def points(self) -> NDArray[np.float64]:
        """World coordinates (h, 2) of the hit points, in beam order (computed once,
        read-only: every consumer of a scan shares them)."""
        return self._points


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
        self._range = max_range_of(range)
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
        self._limits = np.array((self._range, math.nextafter(self._range, 0.0)))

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
        if p.shape != (3,) or not all_finite(p):
            raise ParameterError(f"pose must be a finite (x, y, heading) triple, got {pose!r}")
        if grid is not None and not isinstance(grid, OccupancyGrid):
            raise ParameterError(f"grid must be an OccupancyGrid, got {type(grid).__name__}")
        circ, seg = obstacles(circles, 3, "circles"), obstacles(segments, 4, "segments")
        return self.read(p, circ, seg, rng, grid)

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
        noise = _NO_NOISE
        if self._noise_std > 0.0:
            if not isinstance(rng, np.random.Generator):
                raise ParameterError("a numpy Generator rng is required when noise_std > 0")
            noise = rng.normal(0.0, self._noise_std, size=self._beams)
        padded, grid_at = _NO_GRID, _ZERO_XY
        if grid is not None:
            padded = grid.padded
            grid_at = np.array((*grid.origin, grid.resolution))
        heading = float(pose[2])
        origin = pose[:2].copy()
        b = self._beams
        angles = np.empty(b)
        dirs = np.empty((2, b))
        ranges = np.empty(b)
        hits = np.empty(b, dtype=bool)
        points = np.empty((b, 2))
        n = _read(
            self._relative,
            heading,
            origin,
            self._limits,
            _frozen(circles, 3),
            _frozen(segments, 4),
            padded,
            grid_at,
            noise,
            angles,
            dirs,
            ranges,
            hits,
            points,
        )
        scan = Scan(origin=origin, angles=angles, ranges=ranges, hits=hits, max_range=self._range)
        dirs.setflags(write=False)
        scan.__dict__["directions"] = dirs
        if self._full_circle is not None and abs(heading) <= _TWO_PI:
            scan.__dict__["full_circle"] = self._full_circle
        points = points[:n]
        points.setflags(write=False)
        scan.__dict__["_points"] = points
        return scan
