"""The aligned occupancy memory of grid worlds: hits binned behind cell faces, vertex hits
left out, segments tested against every cell they cross, cell corners as obstacle points."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wolfnav.sensing.lidar import Lidar
from wolfnav.sensing.memory import OccupancyMemory
from wolfnav.world.maps import OccupancyGrid

NO_CIRCLES = np.empty((0, 3))
NO_SEGMENTS = np.empty((0, 4))


def random_grid(
    rng: np.random.Generator, size: int, res: float, origin, fill: float = 0.2, ring: bool = True
) -> OccupancyGrid:
    """A random ``size`` x ``size`` grid, ``fill`` occupied, with an occupied border ring
    (``ring``) or with free cells on the map's edge, where beams end on the outer boundary."""
    occ = rng.random((size, size)) < fill
    if ring:
        occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True
    return OccupancyGrid(occ, res, origin)


def robot_poses(rng: np.random.Generator, grid: OccupancyGrid, n: int) -> list[np.ndarray]:
    """``n`` free cell centres facing +x (so 45-degree beams run through lattice vertices)
    and ``n`` random points of free cells with random headings."""
    free = np.argwhere(~grid.occupied)
    poses = []
    for row, col in free[rng.choice(len(free), n, replace=False)]:
        poses.append(np.r_[grid.center_of(row, col), 0.0])
    for row, col in free[rng.choice(len(free), n, replace=False)]:
        xy = np.asarray(grid.origin) + (np.array([col, row]) + rng.uniform(0.05, 0.95, 2)) * (
            grid.resolution
        )
        poses.append(np.r_[xy, rng.uniform(-math.pi, math.pi)])
    return poses


def lattice_kinds(points: np.ndarray, grid: OccupancyGrid) -> tuple[int, int]:
    """How many of ``points`` lie on exactly one lattice line (faces) and on two (vertices)."""
    u = (points - np.asarray(grid.origin)) / grid.resolution
    on = np.abs(u - np.round(u)) < 1e-9
    return int((on.sum(axis=1) == 1).sum()), int(on.all(axis=1).sum())


# --- scans of grid worlds: no false occupied cells --------------------------------------


@pytest.mark.parametrize(("res", "origin"), [(1.0, (0.0, 0.0)), (0.5, (1.0, -2.0))])
@pytest.mark.parametrize(("beams", "ring"), [(120, True), (360, True), (360, False)])
def test_scans_of_a_grid_world_mark_only_occupied_cells(res, origin, beams, ring):
    rng = np.random.default_rng(11)
    grid = random_grid(rng, 30, res, origin, ring=ring)
    lidar = Lidar(8 * res, 2 * math.pi, beams)
    aligned = OccupancyMemory(grid.bounds, res, 0.3 * res, aligned=True)
    plain = OccupancyMemory(grid.bounds, res, 0.3 * res)
    faces = vertices = 0
    for pose in robot_poses(rng, grid, 25):
        scan = lidar.scan(pose, NO_CIRCLES, NO_SEGMENTS, grid=grid)
        assert scan.hits.any()
        aligned.update(scan)
        plain.update(scan)
        f, v = lattice_kinds(scan.points(), grid)
        faces += f
        vertices += v
    # Every hit of a grid world is on a face, and the cell-centre poses put some on vertices.
    assert faces > 1000 and vertices > 20
    marked = aligned.evidence > 0
    assert marked.sum() > 100
    false_cells = np.argwhere(marked & ~grid.occupied)
    assert false_cells.size == 0, f"free map cells marked occupied: {false_cells.tolist()}"
    # What the alignment buys: binning by floor puts the hits on the faces a beam meets
    # from the +x or +y side into the free cell in front of them.
    assert (plain.evidence > 0)[~grid.occupied].sum() > 10


def test_a_beam_through_a_vertex_marks_no_cell():
    occ = np.zeros((6, 6), dtype=bool)
    occ[[0, -1], :] = occ[:, [0, -1]] = True
    occ[3, 3] = True  # touched at its corner (3, 3) by the 45-degree beam from (1.5, 1.5)
    grid = OccupancyGrid(occ)
    mem = OccupancyMemory(grid.bounds, 1.0, 0.3, aligned=True)
    lidar = Lidar(10.0, 2 * math.pi, 8)
    scan = lidar.scan(np.array([1.5, 1.5, 0.0]), NO_CIRCLES, NO_SEGMENTS, grid=grid)
    diagonal = int(np.argmin(np.abs(scan.angles - math.pi / 4)))
    assert scan.ranges[diagonal] == pytest.approx(1.5 * math.sqrt(2))
    mem.update(scan)
    marked = mem.evidence > 0
    assert not (marked & ~occ).any()
    # The vertex hit says nothing of which of the cells meeting at (3, 3) is occupied.
    assert not marked[3, 3]


def test_hits_on_the_map_boundary_mark_no_cell():
    # An all-free map: every beam ends on the map's boundary (the outside counts as occupied).
    grid = OccupancyGrid(np.zeros((10, 10), dtype=bool))
    mem = OccupancyMemory(grid.bounds, 1.0, 0.3, aligned=True)
    lidar = Lidar(8.0, 2 * math.pi, 120)
    for x, y in [(5.5, 5.5), (1.5, 1.5), (8.3, 2.7)]:
        scan = lidar.scan(np.array([x, y, 0.0]), NO_CIRCLES, NO_SEGMENTS, grid=grid)
        assert scan.hits.any()
        mem.update(scan)
    assert not (mem.evidence > 0).any()
    assert not mem.blocked.any()
    # hit_cells flags them: the cell behind the boundary is outside the memory.
    pts = np.array([[10.0, 5.5], [0.0, 5.5], [5.5, 0.0], [5.5, 10.0], [9.0, 5.5]])
    cos = np.array([1.0, -1.0, 0.0, 0.0, 1.0])
    sin = np.array([0.0, 0.0, -1.0, 1.0, 0.0])
    row, col, void = mem.hit_cells(pts, cos, sin)
    assert void.tolist() == [True, True, True, True, False]
    assert (int(row[-1]), int(col[-1])) == (5, 9)


def test_a_coarser_aligned_memory_marks_only_cells_holding_an_occupied_map_cell():
    occ = np.zeros((16, 16), dtype=bool)
    occ[[0, -1], :] = occ[:, [0, -1]] = True
    occ[2, 10] = True  # the cell [10, 11] x [2, 3]: its corner (10, 3) is hit from (12.5, 5.5)
    grid = OccupancyGrid(occ)
    mem = OccupancyMemory(grid.bounds, 2.0, 0.3, aligned=True, map_cell=1.0)
    lidar = Lidar(10.0, 2 * math.pi, 8)
    scan = lidar.scan(np.array([12.5, 5.5, 0.0]), NO_CIRCLES, NO_SEGMENTS, grid=grid)
    beam = int(np.argmin(np.abs(scan.angles + 3 * math.pi / 4)))
    assert scan.ranges[beam] == pytest.approx(2.5 * math.sqrt(2))  # the hit is (10, 3)
    mem.update(scan)
    holds = occ.reshape(8, 2, 8, 2).any(axis=(1, 3))
    false_cells = np.argwhere((mem.evidence > 0) & ~holds)
    assert false_cells.size == 0, f"memory cells without an occupied map cell: {false_cells}"


# --- hit_cells on hand-made points -------------------------------------------------------


@pytest.mark.parametrize(("cell", "origin"), [(1.0, (0.0, 0.0)), (0.5, (1.0, -2.0))])
def test_hit_on_a_face_goes_to_the_cell_behind_it(cell, origin):
    bounds = (origin[0], origin[1], origin[0] + 5.0 * cell, origin[1] + 5.0 * cell)
    mem = OccupancyMemory(bounds, cell, 0.0, aligned=True)
    o = np.asarray(origin)

    def at(u, v):
        return o + cell * np.array([u, v], dtype=float)

    c, s = math.cos(0.3), math.sin(0.3)
    # (point in lattice units, beam direction, expected (row, col))
    cases = [
        ((3.0, 4.5), (1.0, 0.0), (4, 3)),  # vertical face from -x side, beam +x: the +x cell
        ((3.0, 4.5), (-1.0, 0.0), (4, 2)),  # from the +x side, beam -x: the -x cell
        ((3.0, 4.5), (c, s), (4, 3)),  # oblique beams too
        ((3.0, 4.5), (-c, -s), (4, 2)),
        ((4.5, 3.0), (0.0, 1.0), (3, 4)),  # horizontal face, beam +y: the cell above
        ((4.5, 3.0), (0.0, -1.0), (2, 4)),  # beam -y: the cell below
        ((4.5, 3.0), (s, c), (3, 4)),
        ((4.5, 3.0), (-s, -c), (2, 4)),
        ((3.0 + 4e-7, 1.2), (-1.0, 0.0), (1, 2)),  # within the lattice tolerance of the face
        ((3.0 - 4e-7, 1.2), (1.0, 0.0), (1, 3)),
    ]
    pts = np.array([at(*p) for p, _, _ in cases])
    dirs = np.array([d for _, d, _ in cases])
    row, col, vertex = mem.hit_cells(pts, dirs[:, 0], dirs[:, 1])
    assert list(zip(row.tolist(), col.tolist(), strict=True)) == [e for _, _, e in cases]
    assert not vertex.any()
    # A point inside a cell is binned by floor whatever the beam.
    row, col, vertex = mem.hit_cells(at(2.3, 1.7)[None, :], np.array([-1.0]), np.array([0.0]))
    assert (int(row[0]), int(col[0]), bool(vertex[0])) == (1, 2, False)


def test_hit_on_a_vertex_is_flagged():
    mem = OccupancyMemory((0.0, 0.0, 5.0, 5.0), 1.0, 0.0, aligned=True)
    pts = np.array([[3.0, 4.0], [3.0, 4.0], [2.0 + 3e-7, 1.0 - 3e-7], [2.5, 1.0], [2.0, 1.5]])
    c = math.sqrt(0.5)
    cos = np.array([c, -c, c, c, c])
    sin = np.array([c, c, -c, c, c])
    _, _, vertex = mem.hit_cells(pts, cos, sin)
    assert vertex.tolist() == [True, True, True, False, False]


def test_an_unaligned_memory_bins_by_floor_and_flags_nothing():
    mem = OccupancyMemory((0.0, 0.0, 5.0, 5.0), 1.0, 0.0)
    pts = np.array([[3.0, 4.5], [3.0, 4.5], [4.5, 3.0], [3.0, 4.0], [2.3, 1.7]])
    cos = np.array([1.0, -1.0, 0.0, -1.0, 1.0])
    sin = np.array([0.0, 0.0, -1.0, -1.0, 0.0])
    row, col, vertex = mem.hit_cells(pts, cos, sin)
    assert row.tolist() == [4, 4, 3, 4, 1]
    assert col.tolist() == [3, 3, 4, 3, 2]
    assert not vertex.any()


# --- segments_clear ------------------------------------------------------------------------


def block(mem: OccupancyMemory, rows, cols) -> None:
    """Mark cells occupied the way ``update`` does (the memory's own stamping)."""
    mem._stamp_cells(np.asarray(rows) * mem.width + np.asarray(cols), +1)


def test_segment_clipping_a_blocked_corner_is_caught():
    aligned = OccupancyMemory((0.0, 0.0, 12.0, 12.0), 1.0, 0.3, aligned=True)
    plain = OccupancyMemory((0.0, 0.0, 12.0, 12.0), 1.0, 0.3)
    for mem in (aligned, plain):
        block(mem, [5], [5])  # the cell [5, 6] x [5, 6]
        assert mem.blocked.sum() == 1
    start = np.array([2.0, 2.95])
    # y = x + 0.95 cuts the corner (5, 6): it is inside the cell for 5 < x < 5.05.
    clip = np.array([[9.0, 9.95]])
    # y = x + 1.05 passes the corner 0.035 away; y = x + 1.0015 only 0.001 away.
    beside = np.array([[9.0, 10.05], [9.0, 10.0015]])
    assert not aligned.segments_clear(start, clip)[0]
    assert aligned.segments_clear(np.array([2.0, 3.05]), beside[:1])[0]
    assert aligned.segments_clear(np.array([2.0, 3.0015]), beside[1:])[0]
    # Its samples, half a cell apart, step over the clipped corner: the unaligned memory misses it.
    assert plain.segments_clear(start, clip)[0]
    # Through the middle of the cell, and ending inside it, both see it.
    assert not aligned.segments_clear(
        np.array([1.5, 5.5]), np.array([[9.5, 5.5], [5.5, 5.6]])
    ).any()
    # A segment that stays in free cells, and one of zero length, are clear.
    free = aligned.segments_clear(np.array([1.5, 1.5]), np.array([[10.5, 1.5], [1.5, 1.5]]))
    assert free.all()


def segment_margins(a: np.ndarray, b: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    """For each segment a -> b[i] and box j, max over the segment of the signed L-inf depth
    inside the box (> 0: the segment enters the open box; <= 0: minus its L-inf gap), (k, m).

    The depth is the min of four linear functions of the segment parameter (a concave
    function); its max is at an end or where two of them meet.
    """
    shape = (b.shape[0], boxes.shape[0])
    x0, y0, x1, y1 = (boxes[None, :, i] for i in range(4))
    dx, dy = (b[:, i, None] - a[i] for i in range(2))
    # f_i(t) = alpha_i + beta_i t, (k, m, 4)
    alpha = np.stack(
        [np.broadcast_to(f, shape) for f in (a[0] - x0, x1 - a[0], a[1] - y0, y1 - a[1])], -1
    )
    beta = np.stack([np.broadcast_to(f, shape) for f in (dx, -dx, dy, -dy)], -1)
    ts = [np.zeros(alpha.shape[:2]), np.ones(alpha.shape[:2])]
    for i in range(4):
        for j in range(i + 1, 4):
            with np.errstate(divide="ignore", invalid="ignore"):
                t = (alpha[..., j] - alpha[..., i]) / (beta[..., i] - beta[..., j])
            ts.append(np.where(np.isfinite(t), np.clip(t, 0.0, 1.0), 0.0))
    t = np.stack(ts, axis=-1)  # (k, m, 14)
    g = (alpha[..., None, :] + t[..., None] * beta[..., None, :]).min(axis=-1)
    return g.max(axis=-1)


def sampled_clear(mem: OccupancyMemory, a: np.ndarray, b: np.ndarray, n: int) -> np.ndarray:
    """The brute-force answer: whether ``n`` evenly spaced points of each segment all lie
    in unblocked cells."""
    frac = np.linspace(0.0, 1.0, n)
    blocked = mem.blocked
    out = np.empty(b.shape[0], dtype=bool)
    for i, end in enumerate(b):
        pts = a + frac[:, None] * (end - a)
        row, col = mem.cells(pts)
        out[i] = not blocked[row, col].any()
    return out


@pytest.mark.parametrize(("cell", "inflation"), [(1.0, 0.3), (0.5, 0.5)])
def test_segments_clear_agrees_with_fine_sampling(cell, inflation):
    rng = np.random.default_rng(5)
    size = 24
    bounds = (-3.0, 1.0, -3.0 + size * cell, 1.0 + size * cell)
    aligned = OccupancyMemory(bounds, cell, inflation, aligned=True)
    plain = OccupancyMemory(bounds, cell, inflation)
    stamps = np.flatnonzero(rng.random(size * size) < 0.06)
    for mem in (aligned, plain):
        block(mem, *np.divmod(stamps, size))
    blocked = aligned.blocked
    assert np.array_equal(blocked, plain.blocked) and 0.04 < blocked.mean() < 0.4
    rows, cols = np.nonzero(blocked)
    lo = aligned.origin + np.stack([cols, rows], axis=1) * cell
    boxes = np.concatenate([lo, lo + cell], axis=1)
    lattice = np.array(bounds[:2])
    free = np.argwhere(~blocked)
    agree_plain = []
    checked = 0
    verdicts = set()
    for _ in range(12):
        # From a random free point, and from a free cell centre (as the carrot search does),
        # to random points and to cell centres (centre-to-centre lines pass through vertices).
        r, c = free[rng.integers(len(free))]
        starts = [
            lattice + (np.array([c, r]) + rng.uniform(0.01, 0.99, 2)) * cell,
            lattice + (np.array([c, r]) + 0.5) * cell,
        ]
        for start in starts:
            ends = np.concatenate(
                [
                    lattice + rng.uniform(0.01, size - 0.01, (25, 2)) * cell,
                    lattice + (rng.integers(0, size, (15, 2)) + 0.5) * cell,
                ]
            )
            ends = ends[np.linalg.norm(ends - start, axis=1) > 1e-9]
            got = aligned.segments_clear(start, ends)
            want = sampled_clear(aligned, start, ends, 10_000)
            margin = segment_margins(start, ends, boxes)
            clear_cut = (np.abs(margin) >= 1e-6 * cell).all(axis=1)
            exact = (margin < 0).all(axis=1)
            # The sampling reference is itself right on every segment kept.
            assert np.array_equal(want[clear_cut], exact[clear_cut])
            bad = np.flatnonzero(clear_cut & (got != want))
            assert bad.size == 0, (
                f"start {start.tolist()} ends {ends[bad].tolist()}: got {got[bad]}, "
                f"sampled {want[bad]}"
            )
            checked += int(clear_cut.sum())
            verdicts.update(got[clear_cut].tolist())
            agree_plain.append(np.array_equal(plain.segments_clear(start, ends), got))
    assert checked > 800
    # Both verdicts occur among the segments, and half-cell sampling gets some wrong.
    assert verdicts == {True, False}
    assert not all(agree_plain)


# --- points_near -----------------------------------------------------------------------


@pytest.mark.parametrize(("res", "origin"), [(1.0, (0.0, 0.0)), (0.5, (1.0, -2.0))])
def test_points_near_includes_the_corners_of_occupied_cells(res, origin):
    rng = np.random.default_rng(8)
    grid = random_grid(rng, 24, res, origin, fill=0.15)
    lidar = Lidar(8 * res, 2 * math.pi, 240)
    aligned = OccupancyMemory(grid.bounds, res, 0.3 * res, aligned=True)
    for pose in robot_poses(rng, grid, 10):
        aligned.update(lidar.scan(pose, NO_CIRCLES, NO_SEGMENTS, grid=grid))
    # The same remembered cells and points without alignment: no corners are added.
    plain = OccupancyMemory(grid.bounds, res, 0.3 * res)
    plain.evidence[:] = aligned.evidence
    plain.points[:] = aligned.points
    rows, cols = np.nonzero(aligned.evidence > 0)
    centres = aligned.centers(rows, cols)
    o = np.asarray(origin)
    radius = 3.2 * res
    tested = 0
    for center in centres[rng.choice(len(centres), 8, replace=False)] + 0.3 * res:
        got = aligned.points_near(center, radius)
        remembered = plain.points_near(center, radius)
        near = np.linalg.norm(centres - center, axis=1) <= radius
        assert near.sum() >= 3
        corners = np.array(
            [
                o + np.array([c + dc, r + dr]) * res
                for r, c in zip(rows[near], cols[near], strict=True)
                for dr in (0, 1)
                for dc in (0, 1)
            ]
        )
        gap = np.linalg.norm(got[None, :, :] - corners[:, None, :], axis=2).min(axis=1)
        assert gap.max() < 1e-9
        tested += len(corners)
        # Besides the remembered hit points (on faces, never on vertices) there are only
        # lattice corners, each once, each a corner of an occupied cell.
        u = (got - o) / res
        on_vertex = (np.abs(u - np.round(u)) < 1e-9).all(axis=1)
        u_mem = (remembered - o) / res
        assert not (np.abs(u_mem - np.round(u_mem)) < 1e-9).all(axis=1).any()
        assert remembered.shape[0] >= near.sum()
        key = np.lexsort(remembered.T)
        assert np.array_equal(got[~on_vertex][np.lexsort(got[~on_vertex].T)], remembered[key])
        ij = np.round(u[on_vertex]).astype(int)  # corner (col j, row i): 4 cells share it
        assert len({tuple(x) for x in ij.tolist()}) == ij.shape[0]
        owners = aligned.evidence > 0
        touching = np.zeros(ij.shape[0], dtype=bool)
        for dr in (0, 1):
            for dc in (0, 1):
                r, c = ij[:, 1] - dr, ij[:, 0] - dc
                ok = (r >= 0) & (r < aligned.height) & (c >= 0) & (c < aligned.width)
                touching[ok] |= owners[r[ok], c[ok]]
        assert touching.all()
    assert tested > 50


@pytest.mark.parametrize("aligned", [True, False])
def test_blocked_on_names_a_blocked_cell_exactly_when_segments_clear_says_blocked(aligned):
    rng = np.random.default_rng(11)
    mem = OccupancyMemory((0.0, 0.0, 20.0, 20.0), 1.0, 0.0, aligned=aligned)
    cells = rng.choice(400, 60, replace=False)
    block(mem, cells // 20, cells % 20)
    for _ in range(300):
        a, b = rng.uniform(0.0, 20.0, (2, 2))
        cell = mem.blocked_on(a, b)
        assert (cell < 0) == bool(mem.segments_clear(a, b[None, :])[0])
        if cell >= 0:
            assert mem.cells_blocked(np.array([cell]))[0]


def test_crosses_cell_is_the_interior_slab_test():
    mem = OccupancyMemory((0.0, 0.0, 10.0, 10.0), 1.0, 0.0, aligned=True)
    cell = 3 * 10 + 4  # row 3, col 4: the square [4, 5] x [3, 4]
    assert mem.crosses_cell(np.array([3.5, 3.5]), np.array([5.5, 3.5]), cell)
    assert mem.crosses_cell(np.array([4.5, 3.5]), np.array([4.6, 3.6]), cell)  # inside
    assert not mem.crosses_cell(np.array([3.5, 4.0]), np.array([5.5, 4.0]), cell)  # on an edge
    assert not mem.crosses_cell(np.array([3.0, 3.0]), np.array([4.0, 4.0]), cell)  # a corner
    assert not mem.crosses_cell(np.array([0.5, 0.5]), np.array([3.9, 3.5]), cell)  # stops short
    rng = np.random.default_rng(5)
    block(mem, np.array([3]), np.array([4]))
    for _ in range(500):
        a, b = rng.uniform(2.0, 7.0, (2, 2))
        if mem.crosses_cell(a, b, cell):
            assert not mem.segments_clear(a, b[None, :])[0]


def test_single_point_lookups_agree_with_the_array_ones():
    """``cell_of``, ``cell_blocked`` and ``scan_hit_cells`` are the fast forms of ``cells``,
    ``cells_blocked`` and ``hit_cells`` used every control step: same answers."""
    rng = np.random.default_rng(4)
    grid = random_grid(rng, 24, 0.5, (-3.0, 1.0))
    mem = OccupancyMemory(grid.bounds, 0.5, 0.3, aligned=True, map_cell=0.5)
    lidar = Lidar(4.0, 2 * math.pi, 90)
    for pose in robot_poses(rng, grid, 6):
        scan = lidar.scan(pose, np.empty((0, 3)), np.empty((0, 4)), grid=grid)
        cos, sin = np.cos(scan.angles[scan.hits]), np.sin(scan.angles[scan.hits])
        want = mem.hit_cells(scan.points(), cos, sin)
        got = mem.scan_hit_cells(scan)
        assert all(np.array_equal(a, b) for a, b in zip(want, got, strict=True))
        mem.update(scan)
    pts = rng.uniform(-5.0, 16.0, (200, 2))
    rows, cols = mem.cells(pts)
    assert [mem.cell_of(p) for p in pts] == list(zip(rows.tolist(), cols.tolist(), strict=True))
    flat = rng.integers(0, mem.width * mem.height, 300)
    assert [mem.cell_blocked(int(f)) for f in flat] == mem.cells_blocked(flat).tolist()
