"""Two families of scattered obstacles: ``clutter`` (boxes and polygons, each placed at a
drawn gap from a neighbour) and ``forest`` (circles)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import shapely

from wolfnav.world.generate.build import DIGITS, Layout, box, rotated
from wolfnav.world.geometry import Circle, Shape

__all__ = ["clutter", "forest"]


def _local_shape(rng: np.random.Generator, lo: float, hi: float) -> tuple[str, np.ndarray]:
    """One obstacle outline around the origin: an upright or turned box, a convex polygon
    or an L, with sizes in [lo, hi] metres."""
    kind = str(rng.choice(["rectangle", "box", "polygon", "ell"]))
    w, h = rng.uniform(lo, hi, size=2)
    if kind in ("rectangle", "box"):
        pts = np.array([[-w, -h], [w, -h], [w, h], [-w, h]]) / 2.0
    elif kind == "polygon":
        k = int(rng.integers(5, 9))
        angles = np.sort(rng.uniform(0.0, 2.0 * math.pi, size=k))
        radii = rng.uniform(0.6, 1.0, size=k)
        raw = np.stack([w / 2 * radii * np.cos(angles), h / 2 * radii * np.sin(angles)], axis=1)
        hull = shapely.convex_hull(shapely.MultiPoint(raw))
        pts = np.asarray(hull.exterior.coords)[:-1]
        if pts.shape[0] < 3 or hull.area < 0.05 * w * h:
            pts = np.array([[-w, -h], [w, -h], [0.0, h]]) / 2.0
    else:
        t = rng.uniform(0.3, 0.5) * min(w, h)
        pts = np.array([[0, 0], [w, 0], [w, t], [t, t], [t, h], [0, h]]) - [w / 2, h / 2]
    return kind, pts


def _turned(kind: str, pts: np.ndarray, angle: float) -> np.ndarray:
    """The outline as :func:`_shape` places it, about the origin."""
    if kind == "rectangle":
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        return np.array([lo, [hi[0], lo[1]], hi, [lo[0], hi[1]]])
    c, s = math.cos(angle), math.sin(angle)
    return pts @ np.array([[c, -s], [s, c]]).T


def _shape(kind: str, pts: np.ndarray, angle: float, centre: np.ndarray) -> Shape:
    if kind == "rectangle":
        lo, hi = pts.min(axis=0) + centre, pts.max(axis=0) + centre
        return box(tuple(lo), tuple(hi))
    return rotated(pts, angle, centre)


def clutter(rng: np.random.Generator, radius: float, size: float, opts: dict[str, Any]) -> Layout:
    """Boxes and polygons; each one after the first of a cluster is put at a gap drawn from
    [gap_min, gap_max] robot diameters from an earlier one and no nearer than gap_min to any
    other, so every gap between neighbours lies in that range."""
    diameter = 2.0 * radius
    gmin, gmax = opts["gap_min"] * diameter, opts["gap_max"] * diameter
    bounds = (0.0, 0.0, size, size)
    inner = shapely.box(gmin, gmin, size - gmin, size - gmin)
    shapes: list[Shape] = []
    geoms: list[shapely.Geometry] = []
    seeds: list[int] = []
    for _ in range(int(opts["count"])):
        for _attempt in range(60):
            kind, pts = _local_shape(rng, opts["size_min"], opts["size_max"])
            angle = float(rng.uniform(0.0, math.pi))
            new_cluster = not shapes or (
                len(seeds) < opts["clusters"] and rng.random() < 1.0 / max(1, opts["count"] // 8)
            )
            if new_cluster:
                centre = rng.uniform(0.1 * size, 0.9 * size, size=2)
                anchor, gap = None, None
            else:
                anchor = int(rng.integers(len(shapes)))
                gap = float(rng.uniform(gmin, gmax))
                theta = float(rng.uniform(0.0, 2.0 * math.pi))
                u = np.array([math.cos(theta), math.sin(theta)])
                base = np.asarray(geoms[anchor].centroid.coords[0])
                lo_t, hi_t = 0.0, 2.0 * opts["size_max"] + gap + 1.0
                outline = _turned(kind, pts, angle)
                for _step in range(40):
                    mid = 0.5 * (lo_t + hi_t)
                    probe = shapely.Polygon(outline + base + mid * u)
                    if shapely.distance(probe, geoms[anchor]) < gap:
                        lo_t = mid
                    else:
                        hi_t = mid
                centre = base + hi_t * u
            shape = _shape(kind, pts, angle, np.round(centre, DIGITS))
            geom = shape.to_shapely()
            if not inner.contains(geom):
                continue
            dist = shapely.distance(geom, np.array(geoms, dtype=object)) if geoms else np.inf
            if np.min(dist) < gmin:
                continue
            if anchor is not None and not dist[anchor] <= gmax:
                continue
            if new_cluster:
                seeds.append(len(shapes))
            shapes.append(shape)
            geoms.append(geom)
            break
    # A cluster's first obstacle that nothing was put beside is dropped: every obstacle
    # kept has a neighbour within gap_max.
    keep = []
    for i, geom in enumerate(geoms):
        others = [g for j, g in enumerate(geoms) if j != i]
        if others and float(np.min(shapely.distance(geom, np.array(others)))) <= gmax:
            keep.append(shapes[i])
    return Layout(bounds, keep, note=f"{len(keep)} boxes and polygons")


def forest(rng: np.random.Generator, radius: float, size: float, opts: dict[str, Any]) -> Layout:
    """Circles of radius [r_min, r_max] drawn uniformly over the world, at least gap_min
    robot diameters apart, until ``density`` trees per square metre."""
    diameter = 2.0 * radius
    gmin = opts["gap_min"] * diameter
    target = round(opts["density"] * size * size)
    centres = np.empty((0, 2))
    radii = np.empty(0)
    for _ in range(target * 30):
        if radii.size >= target:
            break
        r = float(rng.uniform(opts["r_min"], opts["r_max"]))
        c = rng.uniform(r, size - r, size=2)
        if radii.size and np.min(np.hypot(*(centres - c).T) - radii - r) < gmin:
            continue
        centres = np.vstack([centres, c])
        radii = np.append(radii, r)
    shapes: list[Shape] = [
        Circle(np.round(c, DIGITS), round(float(r), DIGITS))
        for c, r in zip(centres, radii, strict=False)
    ]
    return Layout((0.0, 0.0, size, size), shapes, note=f"{len(shapes)} trees")
