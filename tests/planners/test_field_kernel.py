"""The cost-to-go's compiled grid work (``field_kernel``): the resumable, rewindable Dijkstra
against SciPy's over an explicit graph, the path test against a plain one, the carrot."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from planners.grid_reference import octile_field

from wolfnav.planners.carrot_kernel import chain_broken
from wolfnav.planners.field_kernel import (
    WEIGHTS,
    _grown,
    _room,
    rewind,
    search,
    start_search,
    whole_search,
)
from wolfnav.planners.geodesic import CostToGo
from wolfnav.sensing.memory import OccupancyMemory


@pytest.mark.parametrize(("height", "width"), [(1, 1), (1, 6), (5, 1), (7, 9), (31, 23)])
@pytest.mark.parametrize("pad", [1, 2])
def test_search_is_dijkstra(height, width, pad):
    """Distances equal SciPy's Dijkstra over the explicit 8-connected graph (no corner
    cutting), from sources anywhere, and every predecessor is one step of a shortest path."""
    rng = np.random.default_rng(height * width + pad)
    for density in (0.0, 0.25):
        counts = np.ones((height + 2 * pad, width + 2 * pad), dtype=np.int32)
        inner = (rng.random((height, width)) < density).astype(np.int32)
        counts[pad:-pad, pad:-pad] = inner
        source = int(rng.integers(height * width))
        free = inner == 0
        free.ravel()[source] = True  # the source counts as free
        want = octile_field(free, source)
        dist, pred = whole_search(counts, pad, height, width, source)
        reach = np.isfinite(want)
        assert np.array_equal(np.isfinite(dist), reach)
        np.testing.assert_allclose(dist[reach], want[reach], rtol=0, atol=1e-9)
        cells = np.flatnonzero(reach & (np.arange(height * width) != source))
        assert pred[source] < 0 and (pred[~reach] < 0).all() and (pred[cells] >= 0).all()
        r, c = np.divmod(cells, width)
        pr, pc = np.divmod(pred[cells], width)
        assert (np.maximum(abs(r - pr), abs(c - pc)) == 1).all()
        step = np.where((r != pr) & (c != pc), math.sqrt(2.0), 1.0)
        np.testing.assert_allclose(dist[cells], dist[pred[cells]] + step, rtol=0, atol=1e-9)


def test_weights_are_straight_then_diagonal():
    """The search's two FIFO queues assume moves 0-3 cost one weight and 4-7 another."""
    assert np.all(WEIGHTS[:4] == 1.0) and np.all(WEIGHTS[4:] == math.sqrt(2.0))


def broken_reference(cells, blocked, pad, goal_cell, edges) -> bool:
    """Plain Python: a move is closed when a cell after the first is blocked, or, for
    ``edges``, when either end or a cell beside a diagonal is (the goal cell is free)."""
    width = blocked.shape[1] - 2 * pad

    def closed(cell):
        r, c = divmod(cell, width)
        return blocked[r + pad, c + pad] > 0 and (not edges or cell != goal_cell)

    for a, b in itertools.pairwise(cells):
        (ra, ca), (rb, cb) = divmod(a, width), divmod(b, width)
        near = [b] if not edges else [a, b, ra * width + cb, rb * width + ca]
        if any(closed(x) for x in near):
            return True
    return False


@pytest.mark.parametrize("edges", [True, False])
def test_chain_broken_against_a_plain_check(edges):
    rng = np.random.default_rng(5)
    h, w, pad = 20, 30, 1
    blocked = np.zeros((h + 2 * pad, w + 2 * pad), dtype=np.int32)
    blocked[pad:-pad, pad:-pad] = rng.random((h, w)) < 0.08
    answers = []
    for _ in range(300):
        # A random 8-connected walk, sometimes ending in the goal cell.
        r, c = int(rng.integers(1, h - 1)), int(rng.integers(1, w - 1))
        walk = [r * w + c]
        for _ in range(int(rng.integers(1, 12))):
            r = min(max(r + int(rng.integers(-1, 2)), 0), h - 1)
            c = min(max(c + int(rng.integers(-1, 2)), 0), w - 1)
            walk.append(r * w + c)
        goal_cell = walk[-1] if rng.random() < 0.3 else -1
        want = broken_reference(walk, blocked, pad, goal_cell, edges)
        assert chain_broken(np.array(walk), blocked, pad, goal_cell, edges) == want
        answers.append(want)
    assert 0 < sum(answers) < len(answers)


def test_queue_room_compacts_then_grows():
    keys, cells = np.arange(8.0), np.arange(8, dtype=np.int64)
    k2, c2, head, tail = _room(keys.copy(), cells.copy(), 5, 8, 4, True)
    assert (head, tail, k2.shape[0]) == (0, 3, 8) and list(c2[:3]) == [5, 6, 7]
    k3, c3, head, tail = _room(keys.copy(), cells.copy(), 2, 8, 4, True)
    assert (head, tail, k3.shape[0]) == (0, 6, 16) and list(k3[:6]) == [2, 3, 4, 5, 6, 7]
    k4, _, head, tail = _room(keys.copy(), cells.copy(), 0, 8, 40, True)
    assert (head, tail, k4.shape[0]) == (0, 8, 64) and c3.dtype == np.int64
    k5, _, head, tail = _room(keys, cells, 1, 3, 5, True)  # room enough: untouched
    assert (head, tail) == (1, 3) and k5 is keys


def test_a_recording_search_queue_only_grows():
    """A recording search's log points into its queues: they keep every entry, in place."""
    keys, cells = np.arange(8.0), np.arange(8, dtype=np.int64)
    k2, c2, head, tail = _room(keys.copy(), cells.copy(), 5, 8, 4, False)
    assert (head, tail, k2.shape[0]) == (5, 8, 16) and list(c2[:8]) == list(range(8))
    grown = _grown(np.arange(4, dtype=np.int32), 3, 10)
    assert grown.dtype == np.int32 and grown.shape[0] == 16 and list(grown[:3]) == [0, 1, 2]


@pytest.mark.parametrize("record", [False, True])
def test_a_paused_search_settles_what_it_was_asked_for(record):
    """Stopping at target cells and going on pops the cells of one whole run in its order:
    at every pause the target's distance and its chain of predecessors are already final,
    and the finished field is the whole run's."""
    rng = np.random.default_rng(21)
    h, w, pad = 45, 38, 2
    counts = (rng.random((h + 2 * pad, w + 2 * pad)) < 0.12).astype(np.int32)
    source = 20 * w + 17
    whole = whole_search(counts, pad, h, w, source)
    dist, pred, queues, log, at = start_search(h, w, source, record)
    grid = (counts, pad, h, w, source, WEIGHTS)
    reachable = np.flatnonzero(np.isfinite(whole[0]))
    targets = [int(t) for t in rng.choice(reachable, 40)] + [int(np.argmax(~np.isfinite(whole[0])))]
    paused = 0
    for target in targets:
        queues, log, finished = search(grid, dist, pred, queues, log, at, target)
        paused += not finished
        assert dist[target] == whole[0][target]
        cell = target
        while cell >= 0 and np.isfinite(whole[0][target]):
            assert pred[cell] == whole[1][cell]
            cell = pred[cell]
    assert paused == 40 and finished  # an unreachable cell runs the search to its end
    search(grid, dist, pred, queues, log, at, -1)
    assert np.array_equal(dist, whole[0]) and np.array_equal(pred, whole[1])
    assert (log[4] >= 0).sum() == (at[7] if record else 0)  # every expansion logged


@pytest.mark.parametrize("seed", range(4))
def test_a_rewound_search_is_a_new_search_over_the_changed_grid(seed):
    """Paused anywhere (or finished), rewound to a grid with cells blocked or freed (near the
    source, far from it, none, its own cell) and run on: every pause settles what a new search
    over the new grid settles, with its sums, and the finished field is that search's."""
    rng = np.random.default_rng(seed)
    h, w, pad = 23 + seed, 31 - seed, 2
    source = int(rng.integers(h * w))
    rewound = 0
    for trial in range(12):
        counts = (rng.random((h + 2 * pad, w + 2 * pad)) < 0.15).astype(np.int32)
        grid = (counts.copy(), pad, h, w, source, WEIGHTS)
        dist, pred, queues, log, at = start_search(h, w, source, record=True)
        first = int(rng.integers(-1, h * w))
        queues, log, done = search(grid, dist, pred, queues, log, at, first)
        changed = counts.copy()
        flips = rng.integers(0, changed.size, int(rng.integers(0, 12)))
        if trial % 4 == 1:
            flips = np.append(flips, (source // w + pad) * (w + 2 * pad) + source % w + pad)
        changed.ravel()[flips] = 1 - changed.ravel()[flips]
        changed.ravel()[flips[::3]] += 2  # a count change that keeps a cell blocked
        went_back = rewind(grid, changed, dist, pred, log, at)
        rewound += bool(went_back)
        assert np.array_equal(grid[0], changed)
        want = whole_search(changed, pad, h, w, source)
        for target in [int(t) for t in rng.integers(0, h * w, 5)] + [-1]:
            queues, log, done = search(grid, dist, pred, queues, log, at, target)
            if target >= 0 and np.isfinite(want[0][target]):
                assert dist[target] == want[0][target]
                cell = target
                while cell >= 0:
                    assert pred[cell] == want[1][cell]
                    cell = pred[cell]
        assert done and np.array_equal(dist, want[0]) and np.array_equal(pred, want[1])
    assert rewound >= 6


def test_a_change_no_expansion_read_keeps_the_search():
    """Cells the search has not looked at yet change nothing: no step back."""
    h, w, pad = 30, 30, 1
    counts = np.zeros((h + 2 * pad, w + 2 * pad), dtype=np.int32)
    grid = (counts.copy(), pad, h, w, 0, WEIGHTS)
    dist, pred, queues, log, at = start_search(h, w, 0, record=True)
    queues, log, done = search(grid, dist, pred, queues, log, at, 3 * w + 3)
    before = (dist.copy(), pred.copy(), at.copy())
    changed = counts.copy()
    changed[pad + 25, pad + 25] = 1  # far beyond the settled corner
    assert not rewind(grid, changed, dist, pred, log, at) and not done
    assert np.array_equal(dist, before[0]) and np.array_equal(pred, before[1])
    assert np.array_equal(at, before[2]) and np.array_equal(grid[0], changed)
    changed[pad + 1, pad + 1] = 1  # right by the source: back to the start
    assert rewind(grid, changed, dist, pred, log, at)
    assert at[6] == 0 and np.isinf(dist).sum() == h * w - 1 and (log[4] < 0).all()


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_carrot_is_the_farthest_visible_cell_of_the_path(seed):
    """On random memories, from random places: the carrot is a point of the field's path
    (a cell centre, or the goal), in sight of the robot, the last such within the
    lookahead, and its cost is that cell's distance; walls dropped on the path are seen."""
    rng = np.random.default_rng(seed)
    mem = OccupancyMemory((0.0, 0.0, 30.0, 20.0), 0.5, 0.0)
    blocked, pad = mem.padded_blocked
    blocked[pad:-pad, pad:-pad] = rng.random((mem.height, mem.width)) < 0.12
    field = CostToGo(mem, lookahead=4.0)
    goal = np.array([27.3, 17.9])
    goal_cell = field.memory.flat_of(goal)
    checked = 0
    for _ in range(60):
        position = rng.uniform((0.3, 0.3), (29.7, 19.7))
        if rng.random() < 0.2:  # a new wall: the path may break
            blocked[pad + int(rng.integers(mem.height)), pad + int(rng.integers(mem.width))] = 1
            mem.newly_blocked.append(np.array([0]))
        point, cost = field.carrot(position, goal)
        if cost == 0.0 or not np.isfinite(cost):
            continue
        path = field._chain(field._entry(position), field.lookahead_cells)
        assert not field._broken(path)
        centres = mem.centers(*np.divmod(path, mem.width))
        if path[-1] == goal_cell:
            centres[-1] = goal
        visible = mem.segments_clear(position, centres)
        k = int(np.flatnonzero(visible)[-1]) if visible.any() else 0
        assert np.array_equal(point, centres[k]) and cost == field.dist[path[k]]
        assert field._on_path[path].all()
        checked += 1
    assert checked > 20
