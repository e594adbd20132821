"""Two families of walls on a plan: ``offices`` (rooms split off one another, their doors
partly narrower than the robot) and ``mazes`` (a maze on a grid of uneven pitch, so its
corridors vary in width, some openings narrowed below the robot).

In both, a door or an opening narrower than the robot never lies on the only way from the
start to the goal: it is narrowed only when the wide ones still join them (a graph search
over rooms or maze cells), so the narrow ones are tempting short cuts, not the route.
"""

from __future__ import annotations

import itertools
from collections import deque
from typing import Any

import numpy as np

from wolfnav.world.generate.build import DIGITS, POINT_MARGIN, Layout, box
from wolfnav.world.geometry import Shape

__all__ = ["mazes", "offices"]

Edge = tuple[int, int]


def _joined(n: int, edges: list[Edge], a: int, b: int) -> bool:
    """Whether ``a`` and ``b`` are joined in the undirected graph of ``n`` nodes."""
    near: list[list[int]] = [[] for _ in range(n)]
    for u, v in edges:
        near[u].append(v)
        near[v].append(u)
    seen = {a}
    todo = deque([a])
    while todo:
        u = todo.popleft()
        if u == b:
            return True
        for v in near[u]:
            if v not in seen:
                seen.add(v)
                todo.append(v)
    return False


def _wall(axis: int, at: float, lo: float, hi: float, t: float) -> Shape:
    """A wall of thickness ``t`` along ``axis`` (0: vertical, at x = ``at``) from ``lo`` to
    ``hi``, its ends extended by ``t / 2``."""
    if axis == 0:
        return box((at - t / 2, lo - t / 2), (at + t / 2, hi + t / 2))
    return box((lo - t / 2, at - t / 2), (hi + t / 2, at + t / 2))


def _wall_with_door(
    axis: int, at: float, lo: float, hi: float, t: float, door: tuple[float, float] | None
) -> list[Shape]:
    if door is None:
        return [_wall(axis, at, lo, hi, t)]
    a, b = door
    out = []
    if a - lo > 1e-6:
        out.append(
            _wall(axis, at, lo, a - t / 2, t) if a - t / 2 > lo else _wall(axis, at, lo, lo, t)
        )
    if hi - b > 1e-6:
        out.append(
            _wall(axis, at, b + t / 2, hi, t) if b + t / 2 < hi else _wall(axis, at, hi, hi, t)
        )
    return out


def _door(rng: np.random.Generator, lo: float, hi: float, width: float) -> tuple[float, float]:
    """A door of ``width`` (the clear gap) in a wall from ``lo`` to ``hi``."""
    slack = hi - lo - width - 0.6
    a = lo + 0.3 + rng.uniform(0.0, max(slack, 0.0))
    return a, a + width


def _width(rng: np.random.Generator, narrow: bool, d: float) -> float:
    return float(rng.uniform(0.4, 0.9) * d if narrow else rng.uniform(1.5, 2.5) * d)


def offices(rng: np.random.Generator, radius: float, size: float, opts: dict[str, Any]) -> Layout:
    """Rooms by recursive splitting of the floor; a random spanning tree of the rooms gets a
    door in each shared wall, other walls one with ``extra_doors`` chance; ``narrow_share``
    of the doors are 0.4 to 0.9 robot diameters wide, the rest 1.5 to 2.5."""
    d, t = 2.0 * radius, float(opts["thickness"])
    rmin, rmax = float(opts["room_min"]), float(opts["room_max"])
    rooms: list[tuple[float, float, float, float]] = []
    walls: list[tuple[int, float, float, float]] = []
    todo = [(0.0, 0.0, size, size)]
    while todo:
        x0, y0, x1, y1 = todo.pop()
        w, h = x1 - x0, y1 - y0
        axis = 0 if w >= h else 1
        side = max(w, h)
        if side < 2 * rmin or (side <= rmax and rng.random() < 0.5):
            rooms.append((x0, y0, x1, y1))
            continue
        lo, hi = (x0, x1) if axis == 0 else (y0, y1)
        cut = round(float(rng.uniform(lo + rmin, hi - rmin)), DIGITS)
        if axis == 0:
            walls.append((0, cut, y0, y1))
            todo += [(x0, y0, cut, y1), (cut, y0, x1, y1)]
        else:
            walls.append((1, cut, x0, x1))
            todo += [(x0, y0, x1, cut), (x0, cut, x1, y1)]
    # Pieces of walls between junctions: each separates exactly two rooms.
    pieces: list[tuple[int, float, float, float, int, int]] = []

    def room_of(x: float, y: float) -> int:
        for k, (x0, y0, x1, y1) in enumerate(rooms):
            if x0 <= x <= x1 and y0 <= y <= y1:
                return k
        return -1

    for axis, at, lo, hi in walls:
        stops = {lo, hi}
        for other_axis, other_at, olo, ohi in walls:
            if other_axis != axis and lo < other_at < hi and (olo == at or ohi == at):
                stops.add(other_at)
        ends = sorted(stops)
        for a, b in itertools.pairwise(ends):
            mid = (a + b) / 2
            eps = 1e-3
            p, q = (
                ((at - eps, mid), (at + eps, mid))
                if axis == 0
                else ((mid, at - eps), (mid, at + eps))
            )
            pieces.append((axis, at, a, b, room_of(*p), room_of(*q)))
    usable = [i for i, p in enumerate(pieces) if p[3] - p[2] >= 2.5 * d + 0.6 and min(p[4:]) >= 0]
    order = [usable[i] for i in rng.permutation(len(usable))]
    parent = list(range(len(rooms)))

    def find(k: int) -> int:
        while parent[k] != k:
            parent[k] = parent[parent[k]]
            k = parent[k]
        return k

    tree, doors = [], {}
    for i in order:
        ra, rb = find(pieces[i][4]), find(pieces[i][5])
        if ra != rb:
            parent[ra] = rb
            tree.append(i)
            doors[i] = rng.random() < opts["narrow_share"]
        elif rng.random() < opts["extra_doors"]:
            doors[i] = rng.random() < opts["narrow_share"]
    centres = np.array([((x0 + x1) / 2, (y0 + y1) / 2) for x0, y0, x1, y1 in rooms])
    a = int(rng.integers(len(rooms)))
    gaps = np.hypot(*(centres - centres[a]).T)
    far = np.flatnonzero(gaps >= opts["far"] * size * 0.8)
    b = int(rng.choice(far)) if far.size else int(np.argmax(gaps))

    def wide_edges() -> list[Edge]:
        return [(pieces[i][4], pieces[i][5]) for i, narrow in doors.items() if not narrow]

    for i in rng.permutation(tree):
        if _joined(len(rooms), wide_edges(), a, b):
            break
        doors[int(i)] = False
    shapes: list[Shape] = []
    narrow_count = 0
    for i, (axis, at, lo, hi, _, _) in enumerate(pieces):
        door = None
        if i in doors:
            narrow_count += doors[i]
            width = min(_width(rng, doors[i], d), hi - lo - 0.6)
            door = _door(rng, lo, hi, width)
        shapes.extend(_wall_with_door(axis, at, lo, hi, t, door))
    edge = radius + POINT_MARGIN + t / 2

    def inside(k: int) -> np.ndarray:
        x0, y0, x1, y1 = rooms[k]
        return np.round(
            [rng.uniform(x0 + edge, x1 - edge), rng.uniform(y0 + edge, y1 - edge)], DIGITS
        )

    note = f"{len(rooms)} rooms, {len(doors)} doors ({narrow_count} narrower than the robot)"
    return Layout((0.0, 0.0, size, size), shapes, inside(a), inside(b), note)


def _pitches(
    rng: np.random.Generator, size: float, lo: float, hi: float, ends: float
) -> np.ndarray:
    """Corridor pitches in [lo, hi] summing to ``size``; the first and last at least ``ends``."""
    widths: list[float] = []
    while sum(widths) < size:
        widths.append(float(rng.uniform(lo, hi)))
    arr = np.array(widths) * size / sum(widths)
    arr[0], arr[-1] = max(arr[0], ends), max(arr[-1], ends)
    return arr * size / arr.sum()


def mazes(rng: np.random.Generator, radius: float, size: float, opts: dict[str, Any]) -> Layout:
    """A perfect maze (randomised depth-first search) on a grid whose columns and rows have
    drawn pitches, ``loops`` of its remaining inner walls removed, and ``narrow_share`` of
    its openings narrowed to 0.4 to 0.9 robot diameters where the start and goal stay
    joined through wide ones. Start and goal in opposite corners."""
    d, t = 2.0 * radius, float(opts["thickness"])
    ends = 2 * (radius + POINT_MARGIN) + t + 0.1
    xs = np.concatenate(
        [[0.0], np.cumsum(_pitches(rng, size, opts["width_min"] * d, opts["width_max"] * d, ends))]
    )
    ys = np.concatenate(
        [[0.0], np.cumsum(_pitches(rng, size, opts["width_min"] * d, opts["width_max"] * d, ends))]
    )
    xs[-1] = ys[-1] = size
    nx, ny = xs.size - 1, ys.size - 1
    cell = lambda i, j: j * nx + i  # noqa: E731
    opened: set[Edge] = set()
    seen = {0}
    stack = [0]
    while stack:
        u = stack[-1]
        i, j = u % nx, u // nx
        options = [cell(a, b) for a, b in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1))
                   if 0 <= a < nx and 0 <= b < ny and cell(a, b) not in seen]  # fmt: skip
        if not options:
            stack.pop()
            continue
        v = int(options[int(rng.integers(len(options)))])
        opened.add((min(u, v), max(u, v)))
        seen.add(v)
        stack.append(v)
    inner = [(cell(i, j), cell(i + 1, j)) for j in range(ny) for i in range(nx - 1)]
    inner += [(cell(i, j), cell(i, j + 1)) for j in range(ny - 1) for i in range(nx)]
    closed = [e for e in inner if e not in opened]
    for k in rng.permutation(len(closed))[: round(opts["loops"] * len(closed))]:
        opened.add(closed[int(k)])
    corners = [(0, nx * ny - 1), (nx - 1, nx * (ny - 1))]
    a, b = corners[int(rng.integers(2))]
    if rng.random() < 0.5:
        a, b = b, a
    narrow: set[Edge] = set()
    ordered = sorted(opened)
    for k in rng.permutation(len(ordered)):
        e = ordered[int(k)]
        if rng.random() < opts["narrow_share"]:
            rest = [f for f in opened if f not in narrow and f != e]
            if _joined(nx * ny, rest, a, b):
                narrow.add(e)
    shapes: list[Shape] = []
    for u, v in inner:
        i, j = u % nx, u // nx
        if v == u + 1:
            axis, at, lo, hi = 0, xs[i + 1], ys[j], ys[j + 1]
        else:
            axis, at, lo, hi = 1, ys[j + 1], xs[i], xs[i + 1]
        if (u, v) in opened and (u, v) not in narrow:
            continue
        door = None
        if (u, v) in narrow:
            door = _door(rng, lo + t / 2, hi - t / 2, _width(rng, True, d))
        shapes.extend(_wall_with_door(axis, float(at), float(lo), float(hi), t, door))

    def centre(k: int) -> np.ndarray:
        i, j = k % nx, k // nx
        return np.round([(xs[i] + xs[i + 1]) / 2, (ys[j] + ys[j + 1]) / 2], DIGITS)

    note = f"{nx} x {ny} cells, {len(narrow)} openings narrower than the robot"
    return Layout((0.0, 0.0, size, size), shapes, centre(a), centre(b), note)
