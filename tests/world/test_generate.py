"""Generated world families: loadable, deterministic, honest about gaps, start and goal."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
import shapely
import yaml
from world.small_worlds import SMALL

from wolfnav.errors import ParameterError
from wolfnav.world import load_scenario
from wolfnav.world.generate import FAMILIES, METRICS, generate
from wolfnav.world.generate.barn import cellular_grid, grid_rectangles
from wolfnav.world.generate.raster import rasterize


def test_every_family_has_small_options():
    assert set(SMALL) == set(FAMILIES)


@pytest.mark.parametrize("family", FAMILIES)
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_family_writes_a_scenario_the_loader_reads_back_equal(family, seed, tmp_path):
    world = generate(family, seed, **SMALL[family])
    path = tmp_path / "w.yaml"
    path.write_text(yaml.safe_dump(world.scenario.to_dict(), sort_keys=False), encoding="utf-8")
    loaded = load_scenario(path)
    assert loaded == world.scenario
    s = loaded
    r = s.robot.radius
    # The loader's rules hold with room to spare, and the goal is clear for the oracle.
    assert float(s.world.static_clearance(s.robot.start)) >= r
    assert float(s.world.static_clearance(s.goal.position)) >= r
    # Connected on the generator's conservative raster, so for the robot's diameter.
    raster = rasterize([o.shape for o in s.world.obstacles], s.world.bounds, r)
    assert raster.connected(s.robot.start, s.goal.position)
    assert world.reachable and world.blocker == ""
    assert set(METRICS) <= set(world.metrics)
    assert all(math.isfinite(world.metrics[k]) for k in METRICS)
    assert world.metrics["tortuosity"] >= 1.0


@pytest.mark.parametrize("family", FAMILIES)
def test_same_seed_same_world_other_seed_other_world(family):
    a = generate(family, 7, **SMALL[family])
    b = generate(family, 7, **SMALL[family])
    c = generate(family, 8, **SMALL[family])
    assert a.scenario.to_dict() == b.scenario.to_dict()
    assert a.metrics == b.metrics
    assert a.scenario.to_dict() != c.scenario.to_dict()


@pytest.mark.parametrize("family", ["clutter", "forest", "offices", "mazes"])
def test_start_and_goal_are_far_apart(family):
    for seed in range(3):
        world = generate(family, seed, **SMALL[family])
        s = world.scenario
        side = s.world.bounds[2] - s.world.bounds[0]
        gap = float(np.hypot(*(s.goal.position - s.robot.start)))
        # offices and mazes place them in far rooms or opposite corners.
        assert gap >= 0.45 * side, (family, seed, gap)


def _distances(scenario):
    geoms = [o.shape.to_shapely() for o in scenario.world.obstacles]
    n = len(geoms)
    d = np.full((n, n), np.inf)
    for i in range(n):
        for j in range(n):
            if i != j:
                d[i, j] = shapely.distance(geoms[i], geoms[j])
    return d


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_clutter_gaps_lie_between_the_asked_diameters(seed):
    radius = 0.4
    world = generate("clutter", seed, size=25, count=15, radius=radius, gap_min=0.3, gap_max=3.0)
    d = _distances(world.scenario)
    nearest = d.min(axis=1)
    diameter = 2 * radius
    assert len(world.scenario.world.obstacles) >= 8
    assert nearest.min() >= 0.3 * diameter - 1e-6
    assert nearest.max() <= 3.0 * diameter + 1e-6
    # The range is used, not one value: some gaps narrower than the robot, some wider.
    assert nearest.min() < diameter < nearest.max()


def test_forest_is_circles_at_least_gap_min_apart():
    world = generate("forest", 3, size=20, gap_min=0.5)
    shapes = [o.shape for o in world.scenario.world.obstacles]
    assert shapes and all(s.kind == "circle" for s in shapes)
    assert _distances(world.scenario).min() >= 0.5 * 1.0 - 1e-6


@pytest.mark.parametrize("kind", ["cup", "nested-cups", "bug-trap", "comb", "spiral"])
def test_each_trap_kind_builds(kind):
    world = generate("traps", 0, kind=kind)
    assert kind in world.scenario.description
    # A trap is a detour: the raster path is longer than the straight line.
    assert world.metrics["tortuosity"] > 1.05


def test_offices_have_doors_narrower_than_the_robot_yet_a_way_through():
    world = generate("offices", 4, narrow_share=0.5)
    note = world.scenario.description
    narrow = int(re.search(r"\((\d+) narrower than the robot\)", note).group(1))
    assert narrow > 0
    # Every piece of wall is a rectangle; some gaps between collinear pieces are < diameter.
    gaps = []
    for a in world.scenario.world.obstacles:
        for b in world.scenario.world.obstacles:
            if a is not b:
                gaps.append(shapely.distance(a.shape.to_shapely(), b.shape.to_shapely()))
    assert any(0.3 < g < 1.0 for g in gaps)


def test_barn_smoothing_follows_the_rule():
    rng = np.random.default_rng(0)
    grid = cellular_grid(rng, 20, 0.35, 0)
    assert 0.25 < grid.mean() < 0.45
    smooth = cellular_grid(np.random.default_rng(0), 20, 0.35, 1)
    padded = np.pad(grid.astype(int), ((1, 1), (0, 0)), constant_values=1)
    padded = np.pad(padded, ((0, 0), (1, 1)), constant_values=0)
    for r in range(20):
        for c in range(20):
            count = padded[r : r + 3, c : c + 3].sum() - padded[r + 1, c + 1]
            expect = 1 if count >= 5 else 0 if count <= 1 else grid[r, c]
            assert smooth[r, c] == expect


def test_barn_rectangles_cover_exactly_the_filled_cells():
    grid = cellular_grid(np.random.default_rng(5), 25, 0.3, 2)
    cover = np.zeros(grid.shape, dtype=int)
    for r0, c0, r1, c1 in grid_rectangles(grid):
        cover[r0:r1, c0:c1] += 1
    assert np.array_equal(cover, grid.astype(int))


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: generate("clutterr", 0), "did you mean 'clutter'"),
        (lambda: generate("clutter", 0, cout=5), "did you mean 'count'"),
        (lambda: generate("clutter", 0, count=-1), "count: expected a value in"),
        (lambda: generate("clutter", 0, gap_min=2.0, gap_max=1.0), "greater than gap_max"),
        (lambda: generate("traps", 0, kind="cupp"), "did you mean 'cup'"),
        (lambda: generate("forest", -1), "seed"),
        (lambda: generate("mazes", 0, size="big"), "size: expected a number"),
    ],
)
def test_bad_family_or_option_is_a_parameter_error(call, message):
    with pytest.raises(ParameterError, match=message):
        call()
