"""The compiled open-path test (``field_kernel``) answers as ``CostToGo._broken`` does."""

from __future__ import annotations

import numpy as np
import pytest
from kernel_forms import forms

from wolfnav.planners import field_kernel, geodesic
from wolfnav.planners.geodesic import CostToGo
from wolfnav.sensing import memory, segment_kernel
from wolfnav.sensing.memory import OccupancyMemory

KERNELS = forms(field_kernel.chain_broken_loops, field_kernel.CHAIN_BROKEN)


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("aligned", [True, False])
def test_chain_broken_equals_numpy(monkeypatch, kernel, aligned):
    rng = np.random.default_rng(5)
    mem = OccupancyMemory((0.0, 0.0, 30.0, 20.0), 1.0, 0.0, aligned=aligned)
    blocked, pad = mem.padded_blocked
    blocked[pad:-pad, pad:-pad] = rng.random((mem.height, mem.width)) < 0.08
    field = CostToGo(mem, lookahead=5.0)
    answers = []
    for _ in range(300):
        # A random 8-connected walk, sometimes through the goal cell.
        r, c = int(rng.integers(1, mem.height - 1)), int(rng.integers(1, mem.width - 1))
        chain = [r * mem.width + c]
        for _ in range(int(rng.integers(1, 12))):
            r = min(max(r + int(rng.integers(-1, 2)), 0), mem.height - 1)
            c = min(max(c + int(rng.integers(-1, 2)), 0), mem.width - 1)
            chain.append(r * mem.width + c)
        field._goal_cell = chain[-1] if rng.random() < 0.3 else -1
        monkeypatch.setattr(geodesic, "CHAIN_BROKEN", None)
        want = field._broken(chain)
        monkeypatch.setattr(geodesic, "CHAIN_BROKEN", kernel)
        assert field._broken(chain) == want
        answers.append(want)
    assert 0 < sum(answers) < len(answers)


DIJKSTRA = [pytest.param(field_kernel.grid_dijkstra_loops, id="search")]


def test_grid_weights_are_straight_then_diagonal():
    """The kernel's two FIFO queues assume moves 0-3 cost one weight and 4-7 another, and
    it writes the moves out in the order of ``_NEIGHBOURS``."""
    moves = [(dr, dc) for dr, dc, _ in geodesic._NEIGHBOURS]
    assert moves == [(0, 1), (0, -1), (1, 0), (-1, 0), (1, 1), (1, -1), (-1, 1), (-1, -1)]
    assert np.all(geodesic._WEIGHTS[:4] == geodesic._WEIGHTS[0])
    assert np.all(geodesic._WEIGHTS[4:] == geodesic._WEIGHTS[4])
    assert geodesic._WEIGHTS[4] > geodesic._WEIGHTS[0] > 0


@pytest.mark.parametrize("kernel", DIJKSTRA)
@pytest.mark.parametrize(("height", "width"), [(1, 1), (1, 6), (5, 1), (7, 9), (31, 23), (64, 80)])
def test_grid_dijkstra_equals_scipy(monkeypatch, kernel, height, width):
    """Distances and predecessors equal SciPy's Dijkstra over the NumPy-built graph, ties
    included (open grids are full of them), from sources anywhere."""
    rng = np.random.default_rng(height * 100 + width)
    graph = geodesic.GridGraph(height, width)
    reached = 0
    for density in (0.0, 0.05, 0.15, 0.5, 1.0):
        free = rng.random((height, width)) >= density
        source = int(rng.integers(height * width))
        free.ravel()[source] = True
        monkeypatch.setattr(geodesic, "GRID_DIJKSTRA", None)
        want_dist, want_pred = graph.distances(free, source)
        got_dist, got_pred = kernel(free.ravel(), height, width, source, geodesic._WEIGHTS)
        assert got_dist.dtype == want_dist.dtype and got_pred.dtype == want_pred.dtype
        assert np.array_equal(got_dist, want_dist) and np.array_equal(got_pred, want_pred)
        monkeypatch.setattr(geodesic, "GRID_DIJKSTRA", kernel)
        dist, pred = graph.distances(free, source)
        assert np.array_equal(dist, want_dist) and np.array_equal(pred, want_pred)
        reached += int(np.isfinite(want_dist).sum())
    assert reached > height * width  # not only isolated sources


BLOCKED = [pytest.param(field_kernel.blocked_dijkstra_loops, id="search")]


@pytest.mark.parametrize("kernel", BLOCKED)
@pytest.mark.parametrize(
    ("height", "width", "pad"), [(1, 1, 1), (1, 6, 2), (17, 9, 1), (40, 31, 3)]
)
def test_blocked_dijkstra_is_the_free_grid_search(monkeypatch, kernel, height, width, pad):
    """Reading the memory's padded counts (positive: blocked; the pad's own counts, which
    inflation spills into, ignored) with the source free gives SciPy's field over
    ``~blocked`` with the source set free, as ``CostToGo._free`` builds it."""
    rng = np.random.default_rng(height * 7 + width)
    graph = geodesic.GridGraph(height, width)
    monkeypatch.setattr(geodesic, "GRID_DIJKSTRA", None)
    for density in (0.0, 0.1, 0.3, 0.7):
        counts = rng.integers(-1, 4, (height + 2 * pad, width + 2 * pad)).astype(np.int32)
        counts *= rng.random(counts.shape) < density
        source = int(rng.integers(height * width))
        free = ~(counts[pad : pad + height, pad : pad + width] > 0)
        free.ravel()[source] = True
        want = graph.distances(free, source)
        got = kernel(counts, pad, height, width, source, geodesic._WEIGHTS)
        for a, b in zip(got, want, strict=True):
            assert a.dtype == b.dtype and np.array_equal(a, b)


def test_queue_room_compacts_then_grows():
    keys, cells = np.arange(8.0), np.arange(8, dtype=np.int64)
    k2, c2, head, tail = field_kernel._room(keys.copy(), cells.copy(), 5, 8, 4, True)
    assert (head, tail, k2.shape[0]) == (0, 3, 8) and list(c2[:3]) == [5, 6, 7]
    k3, c3, head, tail = field_kernel._room(keys.copy(), cells.copy(), 2, 8, 4, True)
    assert (head, tail, k3.shape[0]) == (0, 6, 16) and list(k3[:6]) == [2, 3, 4, 5, 6, 7]
    k4, _, head, tail = field_kernel._room(keys.copy(), cells.copy(), 0, 8, 40, True)
    assert (head, tail, k4.shape[0]) == (0, 8, 64) and c3.dtype == np.int64
    k5, _, head, tail = field_kernel._room(keys, cells, 1, 3, 5, True)  # room enough: untouched
    assert (head, tail) == (1, 3) and k5 is keys


def test_a_recording_search_queue_only_grows():
    """A recording search's log points into its queues: they keep every entry, in place."""
    keys, cells = np.arange(8.0), np.arange(8, dtype=np.int64)
    k2, c2, head, tail = field_kernel._room(keys.copy(), cells.copy(), 5, 8, 4, False)
    assert (head, tail, k2.shape[0]) == (5, 8, 16) and list(c2[:8]) == list(range(8))
    grown = field_kernel._grown(np.arange(4, dtype=np.int32), 3, 10)
    assert grown.dtype == np.int32 and grown.shape[0] == 16 and list(grown[:3]) == [0, 1, 2]


@pytest.mark.parametrize("kernel", DIJKSTRA)
def test_blocked_source_reaches_nothing_as_in_scipy(monkeypatch, kernel):
    free = np.ones((6, 7), dtype=bool)
    free[2, 3] = False
    graph = geodesic.GridGraph(6, 7)
    monkeypatch.setattr(geodesic, "GRID_DIJKSTRA", None)
    want = graph.distances(free, 2 * 7 + 3)
    got = kernel(free.ravel(), 6, 7, 2 * 7 + 3, geodesic._WEIGHTS)
    assert np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1])
    assert np.isfinite(want[0]).sum() == 1
    for source in (-1, 42):
        with pytest.raises(ValueError, match="source"):
            graph.distances(free, source)


@pytest.mark.skipif(field_kernel.GRID_DIJKSTRA is None, reason="needs the fast extra")
def test_grid_dijkstra_large_open_grid(monkeypatch):
    """A frontier far larger than the queues' first size (they grow and compact)."""
    graph = geodesic.GridGraph(300, 260)
    free = np.random.default_rng(3).random((300, 260)) >= 0.01
    free[150, 130] = True
    monkeypatch.setattr(geodesic, "GRID_DIJKSTRA", None)
    want = graph.distances(free, 150 * 260 + 130)
    got = field_kernel.GRID_DIJKSTRA(free.ravel(), 300, 260, 150 * 260 + 130, geodesic._WEIGHTS)
    assert np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1])


@pytest.mark.parametrize("record", [False, True])
def test_a_paused_search_settles_what_it_was_asked_for(monkeypatch, record):
    """Stopping at target cells and going on pops the cells of one whole run in its order:
    at every pause the target's distance and its chain of predecessors are already final,
    and the finished field is the whole run's."""
    rng = np.random.default_rng(21)
    h, w, pad = 45, 38, 2
    counts = (rng.random((h + 2 * pad, w + 2 * pad)) < 0.12).astype(np.int32)
    source = 20 * w + 17
    whole = field_kernel.blocked_dijkstra_loops(counts, pad, h, w, source, geodesic._WEIGHTS)
    dist, pred, queues, log, at = field_kernel.start_search(h, w, source, record)
    grid = (counts, pad, h, w, source, geodesic._WEIGHTS)
    reachable = np.flatnonzero(np.isfinite(whole[0]))
    targets = [int(t) for t in rng.choice(reachable, 40)] + [int(np.argmax(~np.isfinite(whole[0])))]
    paused = 0
    for target in targets:
        queues, log, finished = field_kernel.search_loops(grid, dist, pred, queues, log, at, target)
        paused += not finished
        assert dist[target] == whole[0][target]
        cell = target
        while cell >= 0 and np.isfinite(whole[0][target]):
            assert pred[cell] == whole[1][cell]
            cell = pred[cell]
    assert paused == 40 and finished  # an unreachable cell runs the search to its end
    field_kernel.search_loops(grid, dist, pred, queues, log, at, -1)
    assert np.array_equal(dist, whole[0]) and np.array_equal(pred, whole[1])
    assert (log[4] >= 0).sum() == (at[7] if record else 0)  # every expansion logged


REWIND = forms(
    (field_kernel.search_loops, field_kernel.rewind_loops),
    None if field_kernel.REWIND is None else (field_kernel.SEARCH, field_kernel.REWIND),
)


@pytest.mark.parametrize("kernels", REWIND)
@pytest.mark.parametrize("seed", range(4))
def test_a_rewound_search_is_a_new_search_over_the_changed_grid(kernels, seed):
    """Paused anywhere (or finished), rewound to a grid with cells blocked or freed (near the
    source, far from it, none, its own cell) and run on: every pause settles what a new search
    over the new grid settles, with its sums, and the finished field is that search's."""
    search, rewind = kernels
    rng = np.random.default_rng(seed)
    h, w, pad = 23 + seed, 31 - seed, 2
    source = int(rng.integers(h * w))
    rewound = 0
    for trial in range(12):
        counts = (rng.random((h + 2 * pad, w + 2 * pad)) < 0.15).astype(np.int32)
        grid = (counts.copy(), pad, h, w, source, geodesic._WEIGHTS)
        dist, pred, queues, log, at = field_kernel.start_search(h, w, source, record=True)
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
        want = field_kernel.blocked_dijkstra_loops(changed, pad, h, w, source, geodesic._WEIGHTS)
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


@pytest.mark.parametrize("kernels", REWIND)
def test_a_change_no_expansion_read_keeps_the_search(kernels):
    """Cells the search has not looked at yet change nothing: no step back."""
    search, rewind = kernels
    h, w, pad = 30, 30, 1
    counts = np.zeros((h + 2 * pad, w + 2 * pad), dtype=np.int32)
    grid = (counts.copy(), pad, h, w, 0, geodesic._WEIGHTS)
    dist, pred, queues, log, at = field_kernel.start_search(h, w, 0, record=True)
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


PATH_KERNELS = [
    pytest.param(
        (field_kernel.chain_loops, field_kernel.mark_chain_loops, None), id="python-loops"
    ),
    pytest.param((None, None, field_kernel.carrot_path_loops), id="python-loops-fused"),
]
if field_kernel.CARROT is not None:
    PATH_KERNELS += [
        pytest.param((field_kernel.CHAIN, field_kernel.MARK_CHAIN, None), id="compiled"),
        pytest.param((None, None, field_kernel.CARROT_PATH), id="compiled-fused"),
    ]
PATH_NAMES = ("CHAIN", "MARK_CHAIN", "CARROT_PATH")


def _carrots(monkeypatch, kernels, seed, answers=None):
    """Carrots and path marks of one field over a random memory, from random positions and
    again from the same one after a wall on its path; the fused kernel's answers (their
    first value) appended to ``answers``."""
    for name, value in zip(PATH_NAMES, kernels, strict=True):
        monkeypatch.setattr(geodesic, name, value)
    fused = kernels[2]
    if fused is not None:

        def counted(*args):
            got = fused(*args)
            answers.append(got[0])
            return got

        monkeypatch.setattr(geodesic, "CARROT_PATH", counted)
    if kernels == (None, None, None):  # the NumPy code throughout, no shared helper
        monkeypatch.setattr(geodesic, "SEARCH", None)  # SciPy's Dijkstra, never rewound
        monkeypatch.setattr(geodesic, "CHAIN_BROKEN", None)
        monkeypatch.setattr(memory, "FIRST_BLOCKED_SAMPLED", None)
        monkeypatch.setattr(memory, "SEGMENT_BLOCKED_SAMPLED", None)
    else:
        monkeypatch.setattr(geodesic, "SEARCH", field_kernel.SEARCH)
        monkeypatch.setattr(geodesic, "CHAIN_BROKEN", field_kernel.CHAIN_BROKEN)
        monkeypatch.setattr(memory, "FIRST_BLOCKED_SAMPLED", segment_kernel.FIRST_BLOCKED_SAMPLED)
        monkeypatch.setattr(
            memory, "SEGMENT_BLOCKED_SAMPLED", segment_kernel.SEGMENT_BLOCKED_SAMPLED
        )
    rng = np.random.default_rng(seed)
    mem = OccupancyMemory((0.0, 0.0, 30.0, 20.0), 0.5, 0.0)
    blocked, pad = mem.padded_blocked
    blocked[pad:-pad, pad:-pad] = rng.random((mem.height, mem.width)) < 0.12
    field = CostToGo(mem, lookahead=4.0)
    goal = np.array([27.3, 17.9])
    out = []
    position = None
    for _ in range(80):
        ahead = [] if position is None else field._chain(field._entry(position), 2)
        if len(ahead) > 2 and rng.random() < 0.25:  # the same place, a wall on its path
            row, col = divmod(int(ahead[2]), mem.width)
            blocked[pad + row, pad + col] = 1
            mem.newly_blocked.append(np.array([0]))
        else:
            position = rng.uniform((0.3, 0.3), (29.7, 19.7))
            if rng.random() < 0.2:  # a new wall: the path may break
                blocked[pad + int(rng.integers(mem.height)), pad + int(rng.integers(mem.width))] = 1
                mem.newly_blocked.append(np.array([0]))
        point, cost = field.carrot(position, goal)
        out.append((point.tobytes(), cost, field._on_path.copy()))
    return out


@pytest.mark.parametrize("kernels", PATH_KERNELS)
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_path_and_carrot_kernels_equal_numpy(monkeypatch, kernels, seed):
    """The carrots, costs and path marks of the path kernels, apart or fused, are the NumPy
    code's; the fused one also finds paths broken by a new wall (and says so, -2)."""
    want = _carrots(monkeypatch, (None, None, None), seed)
    answers = []
    got = _carrots(monkeypatch, kernels, seed, answers)
    if kernels[2] is not None:
        assert -2 in answers and max(answers) >= 0
    assert [w[:2] for w in want] == [g[:2] for g in got]
    assert all(np.array_equal(w[2], g[2]) for w, g in zip(want, got, strict=True))
    assert len({w[0] for w in want}) > 20 and any(np.isfinite(w[1]) and w[1] > 0 for w in want)
