"""The grid oracle's configuration space and its line-of-sight tests, on the grid itself.

:class:`GridSight` holds the grid's corners (and, for a robot of positive radius, the
vertices of their grown quarter arcs), the candidate lookups by tangent class, and the
batched segment tests (:meth:`GridSight._free`) of :mod:`wolfnav.planners.grid_oracle`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray
from scipy.sparse import csr_array

from wolfnav.errors import ParameterError
from wolfnav.planners.grid_oracle.geometry import (
    CHORD_ANGLES,
    MAX_GROW,
    TOL,
    ranges,
    snap,
)
from wolfnav.world.maps.grid import OccupancyGrid


class GridSight:
    """The configuration space of a disc robot of ``radius`` (metres) on ``grid``, in cells,
    and exact segment tests against it (ParameterError for a radius of 0.49 cell or more)."""

    def __init__(self, grid: OccupancyGrid, radius: float = 0.0) -> None:
        if not isinstance(grid, OccupancyGrid):
            raise ParameterError(f"grid: expected an OccupancyGrid, got {type(grid).__name__}")
        radius = float(radius)
        if not (math.isfinite(radius) and radius >= 0.0):
            raise ParameterError(f"radius must be finite and >= 0, got {radius!r}")
        self.grid = grid
        self.radius = radius
        res = grid.resolution
        self._r = radius / res
        self._grow = self._r / math.cos(math.pi / 16.0) if self._r > 0.0 else 0.0
        if self._grow >= MAX_GROW:
            raise ParameterError(
                f"radius {radius:g} is {self._r:.3g} cells; the grid oracle needs less than 0.49 "
                f"cell (the shapely oracle anyangle_graph handles larger robots)"
            )
        h, w = grid.shape
        self._h, self._w = h, w
        self._stride = w + 2
        self._flat = grid.padded.ravel()
        inner = np.zeros((h + 2, w + 2), dtype=bool)
        inner[1:-1, 1:-1] = grid.occupied
        self._inner_flat = inner.ravel()
        pad = grid.padded
        sw, se, nw, ne = pad[:-1, :-1], pad[:-1, 1:], pad[1:, :-1], pad[1:, 1:]
        self._lattice_counts = sw.astype(np.int8) + se + nw + ne
        pinch = (sw & ne & ~se & ~nw) | (se & nw & ~sw & ~ne)
        self._pinch = pinch
        self._pinch_flat = pinch.ravel()
        corner = self._lattice_counts == 1
        cj, ci = np.nonzero(corner)
        self._corner_xy = np.stack((ci, cj), axis=1).astype(np.float64)
        self._corner_key = (cj * (w + 1) + ci).astype(np.float64)
        west = (sw | nw)[corner]
        south = (sw | se)[corner]
        ax = np.where(west, -1.0, 1.0)
        by = np.where(south, -1.0, 1.0)
        zero = np.zeros(cj.size)
        self._corner_arms = np.stack((ax, zero, zero, by), axis=1)
        self._corner_sign = ax * by
        if self._grow == 0.0:
            self._node_xy = self._corner_xy
            self._node_arms = self._corner_arms
            self._node_key = self._corner_key
            self._node_corner = np.arange(cj.size)
            self._corner_nodes = self._node_corner[:, None]
        else:
            self._build_arc_nodes(ax, by)
        self._cache: list[tuple[NDArray, NDArray] | None] = [None] * len(self._node_xy)
        self._lattice: csr_array | None = None
        self._build_classes()

    def _build_classes(self) -> None:
        """Candidate lookups split by the lines that can be tangent at the item.

        A convex lattice corner is tangent only to lines of angle (mod pi) in [0, pi/2] or in
        [pi/2, pi] (by its occupied quadrant); an arc vertex only to lines within pi/16 of
        ``c·pi/8``. Items are sorted by (class, row, column) so that a cone of directions
        only looks up the classes its lines can have.
        """
        h, w = self._h, self._w
        corner_class = (self._corner_sign > 0).astype(np.int64)
        lo = np.array([0.0, 0.5 * math.pi])
        self._corner_lookup = self._class_lookup(
            corner_class, self._corner_key, (h + 1) * (w + 1), lo, lo + 0.5 * math.pi
        )
        if self._grow == 0.0:
            self._node_lookup = self._corner_lookup
            return
        a = self._node_arms
        line = np.arctan2(a[:, 1] - a[:, 3], a[:, 0] - a[:, 2]) % math.pi
        node_class = np.round(line / (math.pi / 8.0)).astype(np.int64) % 8
        centre = np.arange(8) * (math.pi / 8.0)
        self._node_lookup = self._class_lookup(
            node_class, self._node_key, h * w, centre - math.pi / 16.0, centre + math.pi / 16.0
        )

    @staticmethod
    def _class_lookup(
        cls: NDArray, key: NDArray, size: int, lo: NDArray, hi: NDArray
    ) -> tuple[NDArray, NDArray, int, NDArray, NDArray]:
        """(sorted class keys, item of each sorted position, class stride, class line ranges)."""
        full = cls * float(size) + key
        order = np.argsort(full, kind="stable")
        return full[order], order, size, lo, hi

    def _build_arc_nodes(self, ax: NDArray, by: NDArray) -> None:
        """The 5 vertices of each convex corner's grown quarter arc, with their arms."""
        # The arc spans the quadrant opposite the occupied cell: its start angle.
        start = np.where(
            ax < 0, np.where(by < 0, 0.0, 1.5 * math.pi), np.where(by < 0, 0.5 * math.pi, math.pi)
        )
        phi = start[:, None] + np.arange(5) * (math.pi / 8.0)
        g = self._grow
        xy = self._corner_xy[:, None, :] + g * np.stack((np.cos(phi), np.sin(phi)), axis=-1)
        back = np.empty_like(xy)
        ahead = np.empty_like(xy)
        back[:, 1:] = xy[:, :-1] - xy[:, 1:]
        ahead[:, :-1] = xy[:, 1:] - xy[:, :-1]
        back[:, 0] = np.stack((np.sin(phi[:, 0]), -np.cos(phi[:, 0])), axis=-1)
        ahead[:, 4] = np.stack((-np.sin(phi[:, 4]), np.cos(phi[:, 4])), axis=-1)
        xy = xy.reshape(-1, 2)
        back /= np.hypot(back[..., 0], back[..., 1])[..., None]
        ahead /= np.hypot(ahead[..., 0], ahead[..., 1])[..., None]
        self._node_xy = xy
        self._node_arms = np.concatenate((back, ahead), axis=-1).reshape(-1, 4)
        self._node_corner = np.repeat(np.arange(self._corner_xy.shape[0]), 5)
        cells = np.floor(xy)
        key = cells[:, 1] * self._w + cells[:, 0]
        order = np.argsort(key, kind="stable")
        self._node_xy = xy[order]
        self._node_arms = self._node_arms[order]
        self._node_corner = self._node_corner[order]
        self._node_key = key[order]
        self._corner_nodes = np.empty((self._corner_xy.shape[0], 5), dtype=np.intp)
        rank = np.argsort(self._node_corner, kind="stable")
        self._corner_nodes[:] = rank.reshape(-1, 5)

    # ----------------------------------------------------------------- line of sight

    def _crossings(self, a: NDArray, b: NDArray) -> tuple[NDArray, NDArray, NDArray, NDArray]:
        """Cells entered and lattice points passed by segments not lying on a grid line.

        Returns padded flat cell indices ``(K, n)`` with a validity mask (row 0: the cell
        right after ``a``) and lattice indices ``(Kx, n)`` with a mask.
        """
        s = self._stride
        d = b - a
        cells: list[NDArray] = []
        masks: list[NDArray] = []
        lat_idx = np.zeros((0, a.shape[0]), dtype=np.intp)
        lat_mask = np.zeros((0, a.shape[0]), dtype=bool)
        start = np.empty((2, a.shape[0]))
        for axis in (0, 1):
            u, v, du, dv, bu = a[:, axis], a[:, 1 - axis], d[:, axis], d[:, 1 - axis], b[:, axis]
            start[axis] = np.where(u == np.floor(u), u - (du < 0.0), np.floor(u))
            step = np.sign(du)
            count = np.where(
                step > 0.0,
                np.ceil(bu) - np.floor(u) - 1.0,
                np.where(step < 0.0, np.ceil(u) - np.floor(bu) - 1.0, 0.0),
            )
            k = np.arange(int(max(count.max(initial=0.0), 0.0)), dtype=np.float64)[:, None]
            ok = k < count
            lines = np.where(step > 0.0, np.floor(u) + 1.0, np.ceil(u) - 1.0) + step * k
            with np.errstate(divide="ignore", invalid="ignore"):
                t = np.where(ok, (lines - u) / du, 0.0)
            across = v + t * dv
            near = np.round(across)
            lattice = ok & (np.abs(across - near) <= TOL)
            across_cell = np.where(lattice, near - (dv < 0.0), np.floor(across))
            line_cell = lines - (step < 0.0)
            if axis == 0:
                flat = (across_cell + 1.0) * s + (line_cell + 1.0)
                lat_idx = np.where(lattice, near * (self._w + 1) + lines, 0.0).astype(np.intp)
                lat_mask = lattice
            else:
                flat = (line_cell + 1.0) * s + (across_cell + 1.0)
            cells.append(np.where(ok, flat, 0.0).astype(np.intp))
            masks.append(ok)
        first = ((start[1] + 1.0) * s + (start[0] + 1.0)).astype(np.intp)[None, :]
        cell = np.concatenate([first, *cells])
        mask = np.concatenate([np.ones_like(first, dtype=bool), *masks])
        return cell, mask, lat_idx, lat_mask

    def _on_line(
        self, a: NDArray, b: NDArray, axis: int
    ) -> tuple[NDArray, NDArray, NDArray, NDArray, NDArray]:
        """Segments along a grid line ``axis`` = const: cells beside each unit piece and pinches.

        Returns flat indices of the cells on both sides ``(K, n)`` each, a mask, and the lattice
        indices of interior lattice points with their mask.
        """
        s = self._stride
        fixed = a[:, 1 - axis]
        lo = np.minimum(a[:, axis], b[:, axis])
        hi = np.maximum(a[:, axis], b[:, axis])
        count = np.ceil(hi) - np.floor(lo)
        k = np.arange(int(count.max(initial=0.0)), dtype=np.float64)[:, None]
        ok = k < count
        piece = np.floor(lo) + k
        inner = (k >= 1.0) & (k < count)
        if axis == 0:
            side_a = fixed * s + (piece + 1.0)
            side_b = (fixed + 1.0) * s + (piece + 1.0)
            lat = fixed * (self._w + 1) + piece
        else:
            side_a = (piece + 1.0) * s + fixed
            side_b = (piece + 1.0) * s + (fixed + 1.0)
            lat = piece * (self._w + 1) + fixed
        zero = np.zeros_like(side_a)
        return (
            np.where(ok, side_a, zero).astype(np.intp),
            np.where(ok, side_b, zero).astype(np.intp),
            ok,
            np.where(inner, lat, zero).astype(np.intp),
            inner,
        )

    def _split(self, a: NDArray, b: NDArray) -> tuple[NDArray, NDArray, NDArray]:
        """Masks of segments along a horizontal line, along a vertical line, and the others."""
        d = b - a
        length = np.abs(d).sum(axis=1) > 0.0
        horiz = length & (d[:, 1] == 0.0) & (a[:, 1] == np.floor(a[:, 1]))
        vert = length & (d[:, 0] == 0.0) & (a[:, 0] == np.floor(a[:, 0]))
        return horiz, vert, length & ~horiz & ~vert

    def _free0(self, a: NDArray, b: NDArray) -> NDArray[np.bool_]:
        """Whether the segments ``a -> b`` (cell units) avoid the occupied interiors and pinches."""
        a = snap(a)
        b = snap(b)
        out = np.ones(a.shape[0], dtype=bool)
        if a.shape[0] == 0:
            return out
        horiz, vert, general = self._split(a, b)
        for axis, pick in ((0, horiz), (1, vert)):
            if pick.any():
                side_a, side_b, ok, lat, inner = self._on_line(a[pick], b[pick], axis)
                blocked = (self._flat[side_a] & self._flat[side_b] & ok).any(axis=0)
                blocked |= (self._pinch_flat[lat] & inner).any(axis=0)
                out[pick] = ~blocked
        for pick in self._length_groups(a, b, general):
            cell, mask, lat, lat_mask = self._crossings(a[pick], b[pick])
            blocked = (self._flat[cell] & mask).any(axis=0)
            blocked |= (self._pinch_flat[lat] & lat_mask).any(axis=0)
            out[pick] = ~blocked
        return out

    @staticmethod
    def _length_groups(a: NDArray, b: NDArray, pick: NDArray) -> list[NDArray]:
        """Indices of the picked segments, split by length only where padding would dominate.

        The crossing arrays are ``(K, n)`` with K the longest segment's count: segments are
        sorted by length and cut in two while the padded size exceeds twice the useful one.
        """
        idx = np.flatnonzero(pick)
        if idx.size == 0:
            return []
        span = np.abs(b[idx] - a[idx]).sum(axis=1) + 2.0
        order = np.argsort(span, kind="stable")
        idx, span = idx[order], span[order]
        groups, todo = [], [(0, idx.size)]
        while todo:
            lo, hi = todo.pop()
            useful = span[lo:hi].sum()
            if hi - lo < 64 or (hi - lo) * span[hi - 1] <= 2.0 * useful + 20000.0:
                groups.append(idx[lo:hi])
            else:
                mid = lo + int(np.searchsorted(span[lo:hi], 0.5 * span[hi - 1]))
                mid = min(max(mid, lo + 1), hi - 1)
                todo.extend(((lo, mid), (mid, hi)))
        return groups

    def _visited(self, a: NDArray, b: NDArray) -> tuple[NDArray, NDArray]:
        """Padded flat indices ``(K, n)`` of cells each segment passes through or runs beside."""
        horiz, vert, general = self._split(a, b)
        n = a.shape[0]
        parts: list[tuple[NDArray, NDArray, NDArray]] = []
        for axis, pick in ((0, horiz), (1, vert)):
            if pick.any():
                _, side_b, ok, _, _ = self._on_line(a[pick], b[pick], axis)
                parts.append((np.flatnonzero(pick), side_b, ok))
        if general.any():
            cell, mask, _, _ = self._crossings(a[general], b[general])
            parts.append((np.flatnonzero(general), cell, mask))
        point = ~(horiz | vert | general)
        if point.any():
            c = np.floor(a[point])
            cell = ((c[:, 1] + 1.0) * self._stride + (c[:, 0] + 1.0)).astype(np.intp)[None, :]
            parts.append((np.flatnonzero(point), cell, np.ones_like(cell, dtype=bool)))
        k = max(p[1].shape[0] for p in parts)
        cells = np.zeros((k, n), dtype=np.intp)
        mask = np.zeros((k, n), dtype=bool)
        for idx, cell, ok in parts:
            cells[: cell.shape[0], idx] = cell
            mask[: cell.shape[0], idx] = ok
        return cells, mask

    def _free_grown(self, a: NDArray, b: NDArray) -> NDArray[np.bool_]:
        """Whether the segments avoid the interiors of the grown occupied cells (``r > 0``)."""
        n = a.shape[0]
        out = np.ones(n, dtype=bool)
        if n == 0:
            return out
        cells, mask = self._visited(a, b)
        s = self._stride
        offsets = (np.array([-s, 0, s])[:, None] + np.array([-1, 0, 1])[None, :]).ravel()
        near = (cells[None, :, :] + offsets[:, None, None]).reshape(-1, n)
        valid = np.tile(mask, (9, 1))
        near = np.where(valid, near, 0)
        occ = self._inner_flat[near] & valid
        kk, seg = np.nonzero(occ)
        if seg.size == 0:
            return out
        flat = near[kk, seg]
        centre = np.stack((flat % s - 0.5, flat // s - 0.5), axis=1)
        blocked = self._overlaps(a[seg], b[seg], centre)
        out[np.unique(seg[blocked])] = False
        return out

    def _overlaps(self, a: NDArray, b: NDArray, centre: NDArray) -> NDArray[np.bool_]:
        """Separating-axis test: segment ``a -> b`` meets the open grown cell at ``centre``."""
        g, r = self._grow, self._r
        angles = np.concatenate(([0.0, 0.5 * math.pi], CHORD_ANGLES))
        axes = np.stack((np.cos(angles), np.sin(angles)), axis=1)
        half = 0.5 * (np.abs(axes[:, 0]) + np.abs(axes[:, 1])) + np.concatenate(
            ([g, g], np.full(8, r))
        )
        pa, pb, pc = a @ axes.T, b @ axes.T, centre @ axes.T
        lo, hi = np.minimum(pa, pb), np.maximum(pa, pb)
        separated = ((hi <= pc - half + TOL) | (lo >= pc + half - TOL)).any(axis=1)
        d = b - a
        length = np.hypot(d[:, 0], d[:, 1])
        has = length > 0.0
        m = np.stack((-d[:, 1], d[:, 0]), axis=1) / np.where(has, length, 1.0)[:, None]
        delta = np.abs(
            (np.arctan2(m[:, 1], m[:, 0]) + math.pi / 16.0) % (math.pi / 8.0) - math.pi / 16.0
        )
        reach = 0.5 * (np.abs(m[:, 0]) + np.abs(m[:, 1])) + g * np.cos(delta)
        gap = np.abs(np.einsum("ij,ij->i", a - centre, m))
        separated |= has & (gap >= reach - TOL)
        return ~separated

    def _free(self, a: NDArray, b: NDArray) -> NDArray[np.bool_]:
        """Line of sight in the configuration space (cell units)."""
        out = self._free0(a, b)
        if self._grow > 0.0 and out.any():
            idx = np.flatnonzero(out)
            out[idx] = self._free_grown(a[idx], b[idx])
        return out

    def is_free(self, point: Sequence[float]) -> bool:
        """Whether a point (metres) lies in the configuration space (touching allowed)."""
        u = self._to_cells(point)
        return bool(self._point_free(u))

    def _point_free(self, u: NDArray) -> bool:
        w, h = self._w, self._h
        m = self._r
        if not (m - TOL <= u[0] <= w - m + TOL and m - TOL <= u[1] <= h - m + TOL):
            return False
        p = snap(u)
        ix, iy = p[0] == np.floor(p[0]), p[1] == np.floor(p[1])
        if self._grow > 0.0:
            return bool(self._free_grown(p[None, :], p[None, :])[0])
        x, y = int(np.floor(p[0])), int(np.floor(p[1]))
        pad = self.grid.padded
        if ix and iy:
            return not (self._lattice_counts[y, x] == 4 or self._pinch[y, x])
        if ix:
            return not (pad[y + 1, x] and pad[y + 1, x + 1])
        if iy:
            return not (pad[y, x + 1] and pad[y + 1, x + 1])
        return not pad[y + 1, x + 1]

    def _to_cells(self, point: Sequence[float]) -> NDArray:
        p = np.asarray(point, dtype=np.float64)
        if p.shape != (2,) or not np.isfinite(p).all():
            raise ParameterError(f"point must be a finite (x, y) pair, got {point!r}")
        return (p - np.asarray(self.grid.origin)) / self.grid.resolution

    @staticmethod
    def _in_rects(
        keys: NDArray,
        stride: int,
        owner: NDArray,
        rects: NDArray,
        shift: NDArray | None = None,
    ) -> tuple[NDArray, NDArray]:
        """Items (sorted ``keys = shift + y·stride + x``) inside inclusive integer rectangles.

        ``rects`` is (q, 4): ``x_lo, x_hi, y_lo, y_hi``; ``shift`` (q,) offsets each one's
        keys (a class block). Returns (owner, position in ``keys``) pairs.
        """
        rows = rects[:, 3] - rects[:, 2] + 1
        rid, pos = ranges(rows)
        y = rects[rid, 2] + pos
        base = y * stride if shift is None else y * stride + shift[rid]
        lo = np.searchsorted(keys, base + rects[rid, 0], side="left")
        hi = np.searchsorted(keys, base + rects[rid, 1], side="right")
        which, offset = ranges(hi - lo)
        return owner[rid[which]], lo[which] + offset

    def _lookup(
        self,
        table: tuple[NDArray, NDArray, int, NDArray, NDArray],
        stride: int,
        owner: NDArray,
        rects: NDArray,
        lo: NDArray | None = None,
        hi: NDArray | None = None,
    ) -> tuple[NDArray, NDArray]:
        """Items of the classes whose tangent lines meet each rectangle's cone ``[lo, hi]``.

        Without a cone every class is looked up. Returns (owner, item) pairs.
        """
        keys, order, size, c_lo, c_hi = table
        n_cls = c_lo.size
        if lo is None or hi is None:
            ok = np.ones((rects.shape[0], n_cls), dtype=bool)
        else:
            ok = np.zeros((rects.shape[0], n_cls), dtype=bool)
            for k in (-2.0, -1.0, 0.0, 1.0, 2.0):
                start = np.maximum(lo[:, None], c_lo[None, :] + k * math.pi)
                end = np.minimum(hi[:, None], c_hi[None, :] + k * math.pi)
                ok |= start <= end + 1e-9
        rid, cls = np.nonzero(ok)
        own, pos = self._in_rects(keys, stride, owner[rid], rects[rid], cls * float(size))
        return own, order[pos]
