"""Which nodes each origin sees: the grid oracle's growing windows and open cones.

:class:`GridCones` adds to :class:`~wolfnav.planners.grid_oracle.sight.GridSight` the
visibility search of :mod:`wolfnav.planners.grid_oracle` (square windows of half-size 4, 8,
16, ... cells; the next ring is searched only inside the cones that left the last one open).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from wolfnav.planners.grid_oracle.geometry import (
    FIRST_WINDOW,
    GROWTH,
    TOL,
    TWO_PI,
    Directions,
    grazing,
    ranges,
    tangent,
)
from wolfnav.planners.grid_oracle.sight import GridSight


class GridCones(GridSight):
    """Visibility lists of batches of origins (:meth:`_visible`)."""

    def _exit(self, o: NDArray, direction: NDArray, win: NDArray) -> tuple[NDArray, NDArray]:
        """Where rays from ``o`` leave their lattice windows ``x0, x1, y0, y1``, and whether
        through a side on the grid's border (the outside is wall: such rays are closed)."""
        dx, dy = direction[:, 0], direction[:, 1]
        with np.errstate(divide="ignore", invalid="ignore"):
            tx = np.where(
                dx > 0,
                (win[:, 1] - o[:, 0]) / dx,
                np.where(dx < 0, (win[:, 0] - o[:, 0]) / dx, np.inf),
            )
            ty = np.where(
                dy > 0,
                (win[:, 3] - o[:, 1]) / dy,
                np.where(dy < 0, (win[:, 2] - o[:, 1]) / dy, np.inf),
            )
        via_x = tx <= ty
        via_y = ty <= tx
        end = o + np.minimum(tx, ty)[:, None] * direction
        end[:, 0] = np.where(via_x, np.where(dx > 0, win[:, 1], win[:, 0]), end[:, 0])
        end[:, 1] = np.where(via_y, np.where(dy > 0, win[:, 3], win[:, 2]), end[:, 1])
        border_x = ((dx > 0) & (win[:, 1] == self._w)) | ((dx < 0) & (win[:, 0] == 0))
        border_y = ((dy > 0) & (win[:, 3] == self._h)) | ((dy < 0) & (win[:, 2] == 0))
        return end, (via_x & border_x) | (via_y & border_y)

    def _sector_rows(
        self,
        origins: NDArray,
        dirs: Directions,
        win_all: NDArray,
        prev_all: NDArray,
        shrink: int,
        strip: tuple[float, float],
    ) -> tuple[NDArray, NDArray, NDArray, NDArray]:
        """Row rectangles covering the new ring of each window inside its open directions.

        The open intervals (and isolated open rays) of ``dirs`` are cones from the origin,
        widened by a hair; each is cut by the rows of items (lattice points, ``strip`` =
        (-0.5, 0.5), or cells, (0, 1), with ``shrink`` = 1 on the window's upper bounds) and
        each row keeps the items within the x-range of the cone over the strip, clipped to the
        ring. Returns (owner, rects ``x_lo, x_hi, y, y``, the cone's angles ``lo``, ``hi``);
        a cone may list an item twice.
        """
        nxt = dirs.following()
        idx = np.arange(dirs.owner.size)
        prev_open = np.empty_like(dirs.interval_open)
        prev_open[nxt] = dirs.interval_open
        lone = dirs.ray_effective & ~dirs.interval_open & ~prev_open
        upper = np.where(nxt <= idx, dirs.angle[nxt] + TWO_PI, dirs.angle[nxt])
        # Runs of consecutive open intervals within one quadrant make one cone each.
        opened = dirs.interval_open
        quadrant = np.floor((0.5 * (dirs.angle + upper) + math.pi) / (0.5 * math.pi))
        after = np.zeros(idx.size, dtype=bool)
        after[1:] = (
            opened[:-1] & (dirs.owner[1:] == dirs.owner[:-1]) & (quadrant[1:] == quadrant[:-1])
        )
        first = opened & ~after
        run = np.cumsum(first) - 1
        last = np.zeros(int(first.sum()), dtype=np.intp)
        last[run[opened]] = idx[opened]
        begin = idx[first]
        owner = np.concatenate((dirs.owner[begin], dirs.owner[lone]))
        lo_angle = np.concatenate((dirs.angle[begin], dirs.angle[lone])) - 1e-9
        hi_angle = np.concatenate((upper[last], dirs.angle[lone])) + 1e-9
        if owner.size == 0:
            empty = np.zeros(0)
            return owner, np.zeros((0, 4), dtype=np.int64), empty, empty
        o = origins[owner]
        d1 = np.stack((np.cos(lo_angle), np.sin(lo_angle)), axis=1)
        d2 = np.stack((np.cos(hi_angle), np.sin(hi_angle)), axis=1)
        box = win_all[owner].astype(np.float64)
        ys = [o[:, 1], self._exit(o, d1, win_all[owner])[0][:, 1]]
        ys.append(self._exit(o, d2, win_all[owner])[0][:, 1])
        for cx, cy in ((0, 2), (1, 2), (0, 3), (1, 3)):
            c = np.stack((box[:, cx], box[:, cy]), axis=1) - o
            inside = (d1[:, 0] * c[:, 1] - d1[:, 1] * c[:, 0] >= 0) & (
                c[:, 0] * d2[:, 1] - c[:, 1] * d2[:, 0] >= 0
            )
            ys.append(np.where(inside, box[:, cy], o[:, 1]))
        y_lo = np.min(ys, axis=0)
        y_hi = np.max(ys, axis=0)
        item = win_all[owner] - np.array([0, shrink, 0, shrink])
        inner = prev_all[owner] - np.array([0, shrink, 0, shrink])
        first = np.maximum(np.ceil(y_lo - strip[1]) - 1, item[:, 2]).astype(np.int64)
        last = np.minimum(np.floor(y_hi - strip[0]) + 1, item[:, 3]).astype(np.int64)
        sec, pos = ranges(last - first + 1)
        row = first[sec] + pos
        xs_lo, xs_hi = [], []
        for off in strip:
            dy = row + off - o[sec, 1]
            a, b = d1[sec], d2[sec]
            lo = np.full(row.size, -np.inf)
            hi = np.full(row.size, np.inf)
            with np.errstate(divide="ignore", invalid="ignore"):
                lim1 = a[:, 0] * dy / a[:, 1]
                lim2 = dy * b[:, 0] / b[:, 1]
            hi = np.where(a[:, 1] > 0, np.minimum(hi, lim1), hi)
            lo = np.where(a[:, 1] < 0, np.maximum(lo, lim1), lo)
            lo = np.where(b[:, 1] > 0, np.maximum(lo, lim2), lo)
            hi = np.where(b[:, 1] < 0, np.minimum(hi, lim2), hi)
            empty = ((a[:, 1] == 0) & (a[:, 0] * dy < 0)) | ((b[:, 1] == 0) & (-dy * b[:, 0] < 0))
            empty |= lo > hi
            xs_lo.append(np.where(empty, np.inf, lo + o[sec, 0]))
            xs_hi.append(np.where(empty, -np.inf, hi + o[sec, 0]))
        x_lo = np.minimum(xs_lo[0], xs_lo[1])
        x_hi = np.maximum(xs_hi[0], xs_hi[1])
        apex = (o[sec, 1] >= row + strip[0]) & (o[sec, 1] <= row + strip[1])
        x_lo = np.where(apex, np.minimum(x_lo, o[sec, 0]), x_lo)
        x_hi = np.where(apex, np.maximum(x_hi, o[sec, 0]), x_hi)
        keep = x_lo <= x_hi
        sec, row, x_lo, x_hi = sec[keep], row[keep], x_lo[keep], x_hi[keep]
        if shrink:
            lo_i, hi_i = np.floor(x_lo), np.floor(x_hi)
        else:
            lo_i, hi_i = np.ceil(x_lo - TOL), np.floor(x_hi + TOL)
        lo_i = np.maximum(lo_i, item[sec, 0]).astype(np.int64)
        hi_i = np.minimum(hi_i, item[sec, 1]).astype(np.int64)
        mid_row = (row >= inner[sec, 2]) & (row <= inner[sec, 3])
        left_hi = np.where(mid_row, np.minimum(hi_i, inner[sec, 0] - 1), hi_i)
        right_lo = np.maximum(lo_i, inner[sec, 1] + 1)
        rects = np.concatenate(
            (
                np.stack((lo_i, left_hi, row, row), axis=1),
                np.stack((right_lo, hi_i, row, row), axis=1)[mid_row],
            )
        )
        owners = np.concatenate((owner[sec], owner[sec][mid_row]))
        cone_lo = np.concatenate((lo_angle[sec], lo_angle[sec][mid_row]))
        cone_hi = np.concatenate((hi_angle[sec], hi_angle[sec][mid_row]))
        ok = rects[:, 0] <= rects[:, 1]
        return owners[ok], rects[ok], cone_lo[ok], cone_hi[ok]

    def _seen(
        self,
        origins: NDArray,
        owner: NDArray,
        target: NDArray,
        inside: NDArray,
        prev: NDArray | None,
    ) -> NDArray[np.bool_]:
        """Line of sight (no grown cells) from ``origins[owner]`` to ``target``.

        For targets flagged ``inside`` (their direction lies in an open interval of the
        previous window, whose rays all leave it free) only the part beyond that window is
        tested.
        """
        o = origins[owner]
        begin = o.copy()
        if prev is not None and inside.any():
            idx = np.flatnonzero(inside)
            begin[idx] = self._exit(o[idx], target[idx] - o[idx], prev[owner[idx]])[0]
        return self._free0(begin, target)

    def _rays_open(
        self,
        origins: NDArray,
        owner: NDArray,
        direction: NDArray,
        win: NDArray,
        prev: NDArray | None,
        prefix: NDArray,
    ) -> NDArray[np.bool_]:
        """Whether rays from ``origins[owner]`` along ``direction`` leave window ``win`` free.

        Rays flagged in ``prefix`` are known to leave the previous window ``prev`` free, so
        only their part between the two windows is tested.
        """
        o = origins[owner]
        end, closed = self._exit(o, direction, win)
        begin = o.copy()
        if prev is not None and prefix.any():
            idx = np.flatnonzero(prefix)
            begin[idx] = self._exit(o[idx], direction[idx], prev[idx])[0]
        out = ~closed
        if out.any():
            idx = np.flatnonzero(out)
            out[idx] = self._free0(begin[idx], end[idx])
        return out

    @staticmethod
    def _cone(cone: NDArray | None, owner: NDArray, d: NDArray) -> NDArray[np.bool_]:
        """Directions along lines tangent at each origin's vertex (all without ``cone``)."""
        if cone is None:
            return np.ones(owner.size, dtype=bool)
        return tangent(d, cone[owner])

    def _candidates(
        self,
        cone: NDArray | None,
        dirs: Directions | None,
        owner: NDArray,
        d: NDArray,
        shape_test: Callable[[NDArray, NDArray], NDArray],
        shape: NDArray,
    ) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
        """Which candidates (offsets ``d`` from their owners' origins) pass the cone, their
        own test (``shape_test(d, shape)``, e.g. grazing or tangent), a non-zero length and,
        with ``dirs``, its accepted directions; and which of them lie inside its open
        sectors."""
        keep = self._cone(cone, owner, d)
        keep[keep] = shape_test(d[keep], shape[keep])
        keep &= np.abs(d).sum(axis=1) > 1e-9
        inside = np.zeros(owner.size, dtype=bool)
        if dirs is not None:
            keep[keep] = dirs.accept(owner[keep], np.arctan2(d[keep, 1], d[keep, 0]))
            inside[keep] = dirs.inside_open(owner[keep], np.arctan2(d[keep, 1], d[keep, 0]))
        return keep, inside

    def _border_points(self, owner: NDArray, win: NDArray) -> tuple[NDArray, NDArray]:
        """Window corners and border lattice points where an obstacle edge meets the border.

        Only there can a ray's first hit slide out of the window, so these (with the visible
        grazing corners) split the directions into intervals of equal exit status.
        """
        x0, x1, y0, y1 = win.T
        pad = self.grid.padded
        parts_o = [np.repeat(owner, 4)]
        corners = np.stack((x0, y0, x1, y0, x0, y1, x1, y1), axis=1).reshape(-1, 2)
        parts_xy = [corners.astype(np.float64)]
        # Along each side, the inside cells next to it: (first, count, fixed, horizontal).
        for first, count, fixed, horizontal in (
            (x0 + 1, x1 - x0 - 1, y0, True),
            (x0 + 1, x1 - x0 - 1, y1 - 1, True),
            (y0 + 1, y1 - y0 - 1, x0, False),
            (y0 + 1, y1 - y0 - 1, x1 - 1, False),
        ):
            rid, pos = ranges(count)
            along = first[rid] + pos
            at = fixed[rid]
            if horizontal:
                change = pad[at + 1, along] != pad[at + 1, along + 1]
                border = y0[rid] if fixed is y0 else y1[rid]
                xy = np.stack((along, border), axis=1)
            else:
                change = pad[along, at + 1] != pad[along + 1, at + 1]
                border = x0[rid] if fixed is x0 else x1[rid]
                xy = np.stack((border, along), axis=1)
            parts_o.append(owner[rid[change]])
            parts_xy.append(xy[change].astype(np.float64))
        return np.concatenate(parts_o), np.concatenate(parts_xy)

    def _visible(self, origins: NDArray, arms: NDArray | None) -> tuple[NDArray, NDArray, NDArray]:
        """Nodes seen from each origin (cell units) on lines tangent at the node.

        With ``arms`` (m, 4) the line must also be tangent at the origin's vertex. Returns
        ``(owner, node, length)``.
        """
        cone = arms
        m = origins.shape[0]
        w, h = self._w, self._h
        arc = self._grow > 0.0
        fx = np.floor(origins[:, 0]).astype(np.int64)
        fy = np.floor(origins[:, 1]).astype(np.int64)
        found: list[tuple[NDArray, NDArray, NDArray]] = []
        active = np.arange(m)
        dirs: Directions | None = None
        prev: NDArray | None = None
        half = FIRST_WINDOW
        while active.size:
            win = np.stack(
                (
                    np.maximum(0, fx[active] - half),
                    np.minimum(w, fx[active] + 1 + half),
                    np.maximum(0, fy[active] - half),
                    np.minimum(h, fy[active] + 1 + half),
                ),
                axis=1,
            )
            win_all = np.zeros((m, 4), dtype=np.int64)
            win_all[active] = win
            # Convex corners of the new ring: the critical directions (and nodes for r = 0).
            if dirs is None:
                c_own, c_id = self._lookup(self._corner_lookup, w + 1, active, win)
            else:
                r_own, rects, lo, hi = self._sector_rows(
                    origins, dirs, win_all, prev, 0, (-0.5, 0.5)
                )
                c_own, c_id = self._lookup(self._corner_lookup, w + 1, r_own, rects, lo, hi)

            d = self._corner_xy[c_id] - origins[c_own]
            keep, c_inside = self._candidates(
                cone, dirs, c_own, d, grazing, self._corner_sign[c_id]
            )
            c_own, c_id, d, c_inside = c_own[keep], c_id[keep], d[keep], c_inside[keep]
            if not arc:
                seen = self._seen(origins, c_own, self._corner_xy[c_id], c_inside, prev)
                c_own, c_id, d = c_own[seen], c_id[seen], d[seen]
                found.append((c_own, c_id, np.hypot(d[:, 0], d[:, 1])))
            else:
                if dirs is None:
                    n_own, n_id = self._lookup(
                        self._node_lookup, w, active, win - np.array([0, 1, 0, 1])
                    )
                else:
                    r_own, rects, lo, hi = self._sector_rows(
                        origins, dirs, win_all, prev, 1, (0.0, 1.0)
                    )
                    n_own, n_id = self._lookup(self._node_lookup, w, r_own, rects, lo, hi)

                dn = self._node_xy[n_id] - origins[n_own]
                keep, n_inside = self._candidates(
                    cone, dirs, n_own, dn, tangent, self._node_arms[n_id]
                )
                n_own, n_id, dn, n_inside = n_own[keep], n_id[keep], dn[keep], n_inside[keep]
                target = self._node_xy[n_id]
                # One line-of-sight pass for the corners and the nodes of the ring.
                seen = self._seen(
                    origins,
                    np.concatenate((c_own, n_own)),
                    np.concatenate((self._corner_xy[c_id], target)),
                    np.concatenate((c_inside, n_inside)),
                    prev,
                )
                ok = seen[c_own.size :]
                seen = seen[: c_own.size]
                c_own, c_id, d = c_own[seen], c_id[seen], d[seen]
                if ok.any():
                    idx = np.flatnonzero(ok)
                    ok[idx] = self._free_grown(origins[n_own[idx]], target[idx])
                found.append((n_own[ok], n_id[ok], np.hypot(dn[ok, 0], dn[ok, 1])))
            c_angle = np.arctan2(d[:, 1], d[:, 0])
            # The critical directions of this window and which of them stay open.
            b_own, b_xy = self._border_points(active, win)
            db = b_xy - origins[b_own]
            b_angle = np.arctan2(db[:, 1], db[:, 0])
            keep = self._cone(cone, b_own, db)
            if dirs is not None:
                keep &= dirs.accept(b_own, b_angle)
            parts = [
                (
                    b_own[keep],
                    b_angle[keep],
                    np.zeros(int(keep.sum()), np.int8),
                    np.zeros(int(keep.sum()), bool),
                    np.full((int(keep.sum()), 2), np.nan),
                    np.zeros(int(keep.sum()), bool),
                ),
                (
                    c_own,
                    c_angle,
                    np.ones(c_own.size, np.int8),
                    np.ones(c_own.size, bool),
                    self._corner_xy[c_id],
                    c_inside,
                ),
            ]
            if dirs is None:
                base = [0.0, 0.5 * math.pi, math.pi, -0.5 * math.pi]
                own = np.repeat(active, 4)
                ang = np.tile(base, active.size)
                if cone is not None:
                    # The lines of the origin's two arms bound its tangent cone.
                    a = arms[active]
                    ax, ay, bx, by = a[:, 0], a[:, 1], a[:, 2], a[:, 3]
                    xs = np.stack((ax, -ax, bx, -bx), axis=1).ravel()
                    ys = np.stack((ay, -ay, by, -by), axis=1).ravel()
                    own = np.concatenate((own, np.repeat(active, 4)))
                    ang = np.concatenate((ang, np.arctan2(ys, xs)))
                parts.append(
                    (
                        own,
                        ang,
                        np.zeros(own.size, np.int8),
                        np.zeros(own.size, bool),
                        np.full((own.size, 2), np.nan),
                        np.zeros(own.size, bool),
                    )
                )
            else:
                parts.append(
                    (
                        dirs.owner,
                        dirs.angle,
                        dirs.kind,
                        dirs.ray_open & (dirs.kind == 1),
                        dirs.target,
                        np.ones(dirs.owner.size, bool),
                    )
                )
            new = Directions(
                m,
                np.concatenate([p[0] for p in parts]),
                np.concatenate([p[1] for p in parts]),
                np.concatenate([p[2] for p in parts]),
                np.concatenate([p[3] for p in parts]),
                np.concatenate([p[4] for p in parts]),
                np.concatenate([p[5] for p in parts]),
            )
            nxt = new.following()
            lo_ang = new.angle
            hi_ang = np.where(nxt <= np.arange(nxt.size), new.angle[nxt] + TWO_PI, new.angle[nxt])
            mid = 0.5 * (lo_ang + hi_ang)
            mid = np.where(mid > math.pi, mid - TWO_PI, mid)
            md = np.stack((np.cos(mid), np.sin(mid)), axis=1)
            test = self._cone(cone, new.owner, md)
            prefix_mid = np.zeros(new.owner.size, dtype=bool)
            if dirs is not None:
                test &= dirs.accept(new.owner, mid)
                prefix_mid[test] = dirs.inside_open(new.owner[test], mid[test])
            idx = np.flatnonzero(test)
            owners = new.owner[idx]
            new.interval_open[idx] = self._rays_open(
                origins,
                owners,
                md[idx],
                win_all[owners],
                None if prev is None else prev[owners],
                prefix_mid[idx],
            )
            # The exact ray through a grazing corner beside an open interval is open (the
            # limit of free rays, touching the corner); between two closed intervals it is
            # tested, for lines that pass exactly between two corners.
            before = np.empty_like(new.interval_open)
            before[nxt] = new.interval_open
            ray = new.ray_open & (new.kind == 1)
            beside = new.interval_open | before
            new.ray_open = ray & beside
            idx = np.flatnonzero(ray & ~beside)
            if idx.size:
                owners = new.owner[idx]
                new.ray_open[idx] = self._rays_open(
                    origins,
                    owners,
                    new.target[idx] - origins[owners],
                    win_all[owners],
                    None if prev is None else prev[owners],
                    new.prefix[idx],
                )
            new.finish()
            full = (win[:, 0] == 0) & (win[:, 1] == w) & (win[:, 2] == 0) & (win[:, 3] == h)
            alive_flags = np.zeros(m, dtype=bool)
            alive_flags[active] = ~full
            any_open = np.zeros(m, dtype=bool)
            any_open[new.owner[new.interval_open | new.ray_open]] = True
            alive_flags &= any_open
            if prev is None:
                prev = np.zeros((m, 4), dtype=np.int64)
            prev[active] = win
            active = np.flatnonzero(alive_flags)
            dirs = new.subset(alive_flags) if active.size else None
            half *= GROWTH
        owner = np.concatenate([f[0] for f in found])
        node = np.concatenate([f[1] for f in found])
        length = np.concatenate([f[2] for f in found])
        return owner, node, length
