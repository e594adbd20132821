"""Obstacle shapes (circle, axis-aligned rectangle, simple polygon) and their exact distances.

Every shape answers ``signed_distance(points)``: negative inside, positive outside, computed
exactly, and lowers itself to ``Primitives``: circles ``[cx, cy, r]`` and segments
``[x1, y1, x2, y2]``, the two things the ray caster and the collision checker understand.
:func:`signed_distance_loops` is the one signed distance to stacked discs, closed rings and
the bounds' walls (point-to-segment distances and an even-odd inside test), compiled; the
shapes, the world and the simulator's collision check all use it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
import shapely

from wolfnav._jit import jit
from wolfnav.errors import ParameterError
from wolfnav.world._util import ArrayEq, as_point, as_points, as_real, fmt, readonly

BBox = tuple[float, float, float, float]

_NO_CIRCLES = np.empty((0, 3))
_NO_SEGMENTS = np.empty((0, 4))
_NO_RINGS = np.empty(0, dtype=np.intp)
_ONE_RING = np.zeros(1, dtype=np.intp)
_NO_WALLS = np.empty(0)


def as_query(points: Any) -> tuple[np.ndarray, tuple[int, ...]]:
    """Flatten query points of shape (..., 2) to (n, 2); also return the leading shape."""
    pts = np.asarray(points, dtype=float)
    if pts.ndim == 0 or pts.shape[-1] != 2:
        raise ParameterError(f"points: expected an array of shape (n, 2), got shape {pts.shape}")
    return np.ascontiguousarray(pts.reshape(-1, 2)), pts.shape[:-1]


@jit
def segment_gap2(qx: float, qy: float, ax: float, ay: float, bx: float, by: float) -> float:
    """Squared distance from the point (qx, qy) to the segment from (ax, ay) to (bx, by)."""
    dx, dy = bx - ax, by - ay
    length2 = dx * dx + dy * dy
    t = 0.0
    if length2 > 0:
        t = min(max(((qx - ax) * dx + (qy - ay) * dy) / length2, 0.0), 1.0)
    ex, ey = qx - ax - t * dx, qy - ay - t * dy
    return ex * ex + ey * ey


@jit
def signed_distance_loops(
    pts: np.ndarray,
    circles: np.ndarray,
    segments: np.ndarray,
    ring_starts: np.ndarray,
    center: np.ndarray,
    half: np.ndarray,
    out: np.ndarray,
) -> None:
    """Write to ``out[n]`` the signed distance from ``pts[n]`` (n, 2) to the discs
    ``circles`` (m, 3) and the closed rings of ``segments`` (k, 4) (ring i owns
    ``segments[ring_starts[i]:`` the next start ``]``), and, when ``half`` holds two half
    sizes, the minimum with minus the box distance to the walls around ``center`` (no walls
    when ``center`` and ``half`` are empty: one signature for both uses). Exact
    outside every shape; inside one it is minus the distance to the nearest edge of its
    ring (the disc's own value for a disc); inf when there is nothing."""
    rings = ring_starts.shape[0]
    walls = half.shape[0] == 2
    for n in range(pts.shape[0]):
        px = pts[n, 0]
        py = pts[n, 1]
        best = math.inf
        for m in range(circles.shape[0]):
            rx = px - circles[m, 0]
            ry = py - circles[m, 1]
            best = min(best, math.sqrt(rx * rx + ry * ry) - circles[m, 2])
        near = math.inf
        inside = False
        for i in range(rings):
            stop = ring_starts[i + 1] if i + 1 < rings else segments.shape[0]
            parity = False
            for k in range(ring_starts[i], stop):
                x1, y1, x2, y2 = segments[k, 0], segments[k, 1], segments[k, 2], segments[k, 3]
                dx = x2 - x1
                dy = y2 - y1
                near = min(near, math.sqrt(segment_gap2(px, py, x1, y1, x2, y2)))
                # Even-odd rule: the half-open test counts a vertex on the +x ray once.
                if (y1 > py) != (y2 > py) and px < x1 + (py - y1) * dx / dy:
                    parity = not parity
            inside = inside or parity
        best = min(best, -near if inside else near)
        if walls:
            qx = abs(px - center[0]) - half[0]
            qy = abs(py - center[1]) - half[1]
            ox = max(qx, 0.0)
            oy = max(qy, 0.0)
            best = min(best, -(math.sqrt(ox * ox + oy * oy) + min(max(qx, qy), 0.0)))
        out[n] = best


def signed_distance(
    pts: np.ndarray,
    circles: np.ndarray = _NO_CIRCLES,
    segments: np.ndarray = _NO_SEGMENTS,
    ring_starts: np.ndarray = _NO_RINGS,
    walls: tuple[np.ndarray, np.ndarray] | None = None,
) -> np.ndarray:
    """:func:`signed_distance_loops` of flat points (n, 2) (see :func:`as_query`); ``walls``
    is the bounds' centre and half sizes, or None for the shapes alone."""
    out = np.empty(pts.shape[0])
    center, half = (_NO_WALLS, _NO_WALLS) if walls is None else walls
    # A read-only array is another type to Numba (another compile): queries are copied.
    pts = np.require(pts, np.float64, ["C", "W"])
    signed_distance_loops(pts, circles, segments, ring_starts, center, half, out)
    return out


@dataclass(frozen=True, eq=False)
class Primitives(ArrayEq):
    """Obstacles lowered to ``circles`` (m, 3) ``[cx, cy, r]`` and ``segments`` (k, 4).

    This is the form the lidar ray caster and the collision checker consume; polygons and
    rectangles contribute their edges, the world its four bounding walls.
    """

    circles: np.ndarray
    segments: np.ndarray

    def __post_init__(self) -> None:
        circles = np.asarray(self.circles, dtype=float).reshape(-1, 3)
        segments = np.asarray(self.segments, dtype=float).reshape(-1, 4)
        object.__setattr__(self, "circles", circles)
        object.__setattr__(self, "segments", segments)

    @classmethod
    def empty(cls) -> Primitives:
        """No circles and no segments."""
        return cls(np.empty((0, 3)), np.empty((0, 4)))

    @classmethod
    def concat(cls, parts: Sequence[Primitives]) -> Primitives:
        """Stack several primitive sets into one."""
        if not parts:
            return cls.empty()
        return cls(
            np.concatenate([p.circles for p in parts]), np.concatenate([p.segments for p in parts])
        )

    def distance(self, points: Any) -> np.ndarray:
        """Distance from points (..., 2) to the nearest primitive; inf when there is none.

        Circles count as discs (negative inside); segments are lines with no inside, so a
        point inside a polygon gets its distance to the nearest edge, not a negative value.
        """
        pts, lead = as_query(points)
        # Each segment as the closed ring a -> b -> a, which has no inside.
        rings = np.concatenate([self.segments, self.segments[:, [2, 3, 0, 1]]], axis=1)
        rings = rings.reshape(-1, 4)
        starts = np.arange(0, rings.shape[0], 2, dtype=np.intp)
        return signed_distance(pts, self.circles, rings, starts).reshape(lead)


def _closed_ring_segments(points: np.ndarray) -> np.ndarray:
    return np.hstack([points, np.roll(points, -1, axis=0)])


@dataclass(frozen=True, eq=False)
class Circle(ArrayEq):
    """A disc of ``radius`` around ``center``."""

    center: np.ndarray
    radius: float
    kind: ClassVar[str] = "circle"

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", as_point(self.center, "center"))
        object.__setattr__(self, "radius", as_real(self.radius, "radius", positive=True))

    @property
    def reference(self) -> np.ndarray:
        """The point a motion moves: the centre."""
        return self.center

    def translated(self, offset: Any) -> Circle:
        """The same circle moved by ``offset`` (2,)."""
        return Circle(self.center + np.asarray(offset, dtype=float), self.radius)

    def to_shapely(self, quad_segs: int = 64, *, outer: bool = False) -> shapely.Geometry:
        """A shapely polygon of ``4 * quad_segs`` vertices inscribed in the circle, or with
        ``outer`` circumscribed about it (its sides touch the circle, none cuts into it)."""
        radius = self.radius / math.cos(math.pi / (4 * quad_segs)) if outer else self.radius
        return shapely.Point(self.center).buffer(radius, quad_segs=quad_segs)

    def segments(self) -> np.ndarray:
        """No segments: a circle is its own primitive. Shape (0, 4)."""
        return np.empty((0, 4))

    def primitives(self) -> Primitives:
        """One circle primitive."""
        return Primitives(np.array([[*self.center, self.radius]]), np.empty((0, 4)))

    def bbox(self) -> BBox:
        """``(xmin, ymin, xmax, ymax)``."""
        cx, cy = (float(v) for v in self.center)
        r = self.radius
        return (cx - r, cy - r, cx + r, cy + r)

    def signed_distance(self, points: Any) -> np.ndarray:
        """``|p - c| - r`` for points (..., 2)."""
        pts, lead = as_query(points)
        return signed_distance(pts, self.primitives().circles).reshape(lead)

    def to_dict(self) -> dict[str, Any]:
        """The scenario-file form of this shape."""
        return {"type": "circle", "center": self.center.tolist(), "radius": self.radius}


@dataclass(frozen=True, eq=False)
class Rectangle(ArrayEq):
    """An axis-aligned rectangle from corner ``min`` to corner ``max``."""

    min: np.ndarray
    max: np.ndarray
    kind: ClassVar[str] = "rectangle"

    def __post_init__(self) -> None:
        lo = as_point(self.min, "min")
        hi = as_point(self.max, "max")
        if not np.all(hi > lo):
            raise ParameterError(
                f"max: expected greater than min {fmt(lo)} in both coordinates, got {fmt(hi)}"
            )
        object.__setattr__(self, "min", lo)
        object.__setattr__(self, "max", hi)

    @property
    def reference(self) -> np.ndarray:
        """The point a motion moves: the centre."""
        return readonly((self.min + self.max) / 2.0)

    def translated(self, offset: Any) -> Rectangle:
        """The same rectangle moved by ``offset`` (2,)."""
        off = np.asarray(offset, dtype=float)
        return Rectangle(self.min + off, self.max + off)

    def corners(self) -> np.ndarray:
        """The four corners, counter-clockwise from ``min``: (4, 2)."""
        (x0, y0), (x1, y1) = self.min, self.max
        return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])

    def to_shapely(self) -> shapely.Geometry:
        """The shapely box."""
        return shapely.box(*self.bbox())

    def segments(self) -> np.ndarray:
        """The four edges ``[x1, y1, x2, y2]``: (4, 4)."""
        return _closed_ring_segments(self.corners())

    def primitives(self) -> Primitives:
        """Four segment primitives."""
        return Primitives(np.empty((0, 3)), self.segments())

    def bbox(self) -> BBox:
        """``(xmin, ymin, xmax, ymax)``."""
        return (float(self.min[0]), float(self.min[1]), float(self.max[0]), float(self.max[1]))

    def signed_distance(self, points: Any) -> np.ndarray:
        """Exact: Euclidean outside, minus the nearest-edge distance inside."""
        pts, lead = as_query(points)
        return signed_distance(pts, segments=self.segments(), ring_starts=_ONE_RING).reshape(lead)

    def to_dict(self) -> dict[str, Any]:
        """The scenario-file form of this shape."""
        return {"type": "rectangle", "min": self.min.tolist(), "max": self.max.tolist()}


def polygon_points(value: Any, name: str = "points") -> np.ndarray:
    """Validate polygon vertices: (k, 2), k >= 3, finite, simple, positive area.

    A closing vertex equal to the first and repeated consecutive vertices are dropped, so
    every edge has positive length. Either orientation is accepted.
    """
    pts = as_points(value, name, 3)
    keep = np.any(pts != np.roll(pts, -1, axis=0), axis=1)
    pts = pts[keep] if keep.any() else pts[:1]
    if pts.shape[0] < 3:
        raise ParameterError(
            f"{name}: expected at least 3 distinct points, got {pts.shape[0]}: {fmt(value)}"
        )
    ring = shapely.Polygon(pts)
    if not ring.convex_hull.area > 0.0:
        raise ParameterError(
            f"{name}: expected a polygon with positive area, got zero area "
            f"(all points on one line): {fmt(pts)}"
        )
    if not ring.is_valid:
        reason = shapely.is_valid_reason(ring)
        where = reason[reason.find("[") + 1 : reason.rfind("]")].split() if "[" in reason else []
        raise ParameterError(
            f"{name}: expected a simple polygon whose edges do not cross, got a "
            f"self-intersecting one (near {fmt([float(v) for v in where])}): {fmt(pts)}"
        )
    return readonly(np.ascontiguousarray(pts))


@dataclass(frozen=True, eq=False)
class Polygon(ArrayEq):
    """A simple polygon with vertices ``points`` (k, 2), k >= 3, in either orientation."""

    points: np.ndarray
    kind: ClassVar[str] = "polygon"

    def __post_init__(self) -> None:
        object.__setattr__(self, "points", polygon_points(self.points))

    @property
    def reference(self) -> np.ndarray:
        """The point a motion moves: the bounding-box centre."""
        xmin, ymin, xmax, ymax = self.bbox()
        return readonly(np.array([(xmin + xmax) / 2.0, (ymin + ymax) / 2.0]))

    def translated(self, offset: Any) -> Polygon:
        """The same polygon moved by ``offset`` (2,); a translation keeps it valid."""
        moved = object.__new__(Polygon)
        points = readonly(self.points + np.asarray(offset, dtype=float).reshape(2))
        object.__setattr__(moved, "points", points)
        return moved

    def to_shapely(self) -> shapely.Geometry:
        """The shapely polygon."""
        return shapely.Polygon(self.points)

    def segments(self) -> np.ndarray:
        """The k closed-ring edges ``[x1, y1, x2, y2]``: (k, 4)."""
        return _closed_ring_segments(self.points)

    def primitives(self) -> Primitives:
        """k segment primitives."""
        return Primitives(np.empty((0, 3)), self.segments())

    def bbox(self) -> BBox:
        """``(xmin, ymin, xmax, ymax)``."""
        lo = self.points.min(axis=0)
        hi = self.points.max(axis=0)
        return (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))

    def signed_distance(self, points: Any) -> np.ndarray:
        """Exact: nearest-edge distance, negated where the even-odd test says inside."""
        pts, lead = as_query(points)
        return signed_distance(pts, segments=self.segments(), ring_starts=_ONE_RING).reshape(lead)

    def to_dict(self) -> dict[str, Any]:
        """The scenario-file form of this shape."""
        return {"type": "polygon", "points": self.points.tolist()}


Shape = Circle | Rectangle | Polygon
SHAPE_TYPES: dict[str, type[Circle] | type[Rectangle] | type[Polygon]] = {
    "circle": Circle,
    "rectangle": Rectangle,
    "polygon": Polygon,
}
