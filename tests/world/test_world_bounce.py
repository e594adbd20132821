"""Bouncing off static obstacles: never inside one, speed kept, reflections where geometry
says, the same path whatever is asked first; waypoint paths through an obstacle refused."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from wolfnav.errors import ScenarioError
from wolfnav.world import (
    Circle,
    GoalSpec,
    LinearMotion,
    Obstacle,
    Polygon,
    Rectangle,
    RobotSpec,
    Scenario,
    SensorSpec,
    SimSpec,
    StaticMotion,
    WaypointMotion,
    World,
    scenario_from_dict,
)
from wolfnav.world.bounce import MAX_BOUNCES
from wolfnav.world.maps.grid import OccupancyGrid

BOUNDS = (0.0, 0.0, 30.0, 20.0)
# A room with an inner wall, a pillar and a slanted block: none of them on an axis.
ROOM = [
    {"type": "rectangle", "min": [14, 0], "max": [15, 12]},
    {"type": "circle", "center": [22, 14], "radius": 2.0},
    {"type": "polygon", "points": [[4, 14], [9, 17], [6, 19.5]]},
]


def room(mover: dict, goal: list[float] | None = None, **sim: float) -> dict:
    """A scenario dict of ROOM plus one moving obstacle."""
    return {
        "world": {"bounds": list(BOUNDS)},
        "robot": {"start": [1.0, 1.0], "radius": 0.3},
        "goal": {"position": goal or [28.0, 1.0]},
        "obstacles": [*ROOM, mover],
        "sim": {"dt": 0.1, "max_steps": 3000, **sim},
    }


def bouncer(shape: dict, velocity: list[float]) -> dict:
    return {**shape, "motion": {"type": "linear", "velocity": velocity, "bounce": True}}


def overlap(world: World, shape, offsets: np.ndarray) -> np.ndarray:
    """How deep the shape moved by each of ``offsets`` (n, 2) is in the static obstacles or
    the walls (<= 0: clear): exact, shapely on polygons, distances to the circles' centres."""
    if isinstance(shape, Circle):
        return shape.radius - world.static_clearance(shape.center + offsets)
    points = shape.corners() if isinstance(shape, Rectangle) else shape.points
    moved = points[None] + offsets[:, None, :]
    bodies = shapely.polygons(moved)
    lo, hi = moved.min(axis=1), moved.max(axis=1)
    xmin, ymin, xmax, ymax = world.bounds
    worst = np.max(
        np.stack([xmin - lo[:, 0], ymin - lo[:, 1], hi[:, 0] - xmax, hi[:, 1] - ymax]), axis=0
    )
    for obstacle in world.static_obstacles:
        static = obstacle.shape
        if isinstance(static, Circle):
            depth = static.radius - shapely.distance(bodies, shapely.Point(static.center))
        else:
            depth = shapely.area(shapely.intersection(bodies, static.to_shapely()))
        worst = np.maximum(worst, depth)
    return worst


def gap_to_inner(moved) -> float:
    """The distance from the moved shape to ROOM's inner obstacles (not the walls)."""
    body = moved.center if isinstance(moved, Circle) else moved.to_shapely()
    body = shapely.Point(body) if isinstance(moved, Circle) else body
    reach = moved.radius if isinstance(moved, Circle) else 0.0
    gaps = []
    for item in ROOM:
        if item["type"] == "circle":
            gaps.append(body.distance(shapely.Point(item["center"])) - item["radius"])
        elif item["type"] == "rectangle":
            gaps.append(body.distance(shapely.box(*item["min"], *item["max"])))
        else:
            gaps.append(body.distance(shapely.Polygon(item["points"])))
    return min(gaps) - reach


@pytest.mark.parametrize(
    ("shape", "velocity"),
    [
        ({"type": "circle", "center": [3.0, 4.0], "radius": 1.2}, [1.3, 0.77]),
        ({"type": "rectangle", "min": [2.0, 2.0], "max": [4.0, 3.0]}, [0.9, 1.41]),
        ({"type": "polygon", "points": [[20, 3], [23, 4], [21, 6]]}, [-1.1, 0.83]),
    ],
)
def test_a_bouncing_shape_never_overlaps_a_wall_and_keeps_its_speed(shape, velocity):
    s = scenario_from_dict(room(bouncer(shape, velocity), max_steps=20000))
    world = s.world
    mover = world.obstacles[3]
    (times, _, _), horizon = mover.motion.track.covering(2000.0)
    assert horizon >= 2000.0
    samples = np.concatenate([np.linspace(0.0, 2000.0, 20001), times, times + 1e-7])
    offsets = np.array([mover.motion.offset(float(t)) for t in samples])
    assert float(overlap(world, mover.shape, offsets).max()) < 1e-9
    # It really bounces off the inner obstacles, not only the walls: at many reflections it
    # touches one of them.
    touching = sum(gap_to_inner(mover.shape_at(float(t))) < 1e-9 for t in times[1:])
    assert touching >= 5
    speed = math.hypot(*velocity)
    speeds = [np.hypot(*mover.motion.velocity(float(t))) for t in samples[::50]]
    np.testing.assert_allclose(speeds, speed, rtol=1e-12)


def test_reflection_off_a_disc_is_about_the_contact_normal():
    """A unit disc from (-5, 0) at (1, 0) meets the unit disc at (0, 1) when its centre is at
    (-√3, 0) (t = 5 - √3); the normal there is (-√3/2, -1/2), so it leaves at
    (-1/2, -√3/2)."""
    bounds = (-10.0, -10.0, 10.0, 10.0)
    circle = Circle([-5.0, 0.0], 1.0)
    world = World(
        bounds,
        [
            Circle([0.0, 1.0], 1.0),
            Obstacle(circle, LinearMotion([1.0, 0.0], True, bounds, circle.bbox())),
        ],
    )
    motion = world.obstacles[1].motion
    hit = 5.0 - math.sqrt(3.0)
    (times, offsets, velocities), _ = motion.track.covering(hit + 1.0)
    assert times[1] == pytest.approx(hit, abs=1e-12)
    np.testing.assert_allclose(offsets[1], [5.0 - math.sqrt(3.0), 0.0], atol=1e-12)
    np.testing.assert_allclose(velocities[1], [-0.5, -math.sqrt(3.0) / 2.0], atol=1e-12)
    np.testing.assert_allclose(motion.velocity(hit - 0.1), [1.0, 0.0])
    np.testing.assert_allclose(motion.offset(hit + 1.0), offsets[1] + velocities[1], atol=1e-12)


def test_a_square_reflects_off_a_slanted_face_with_its_corner():
    """The square [1, 2] x [1, 2] moving at (1, 0) meets the face x + y = 10 of a ramp with its
    corner (2, 2) at t = 6 (the corner at (8, 2)); the face's normal is -(1, 1)/√2, so it
    leaves at (0, -1)."""
    bounds = (0.0, 0.0, 20.0, 20.0)
    square = Rectangle([1.0, 1.0], [2.0, 2.0])
    ramp = Polygon([[10.0, 0.0], [20.0, 0.0], [20.0, 20.0], [0.0, 20.0], [0.0, 10.0]])
    mover = Obstacle(square, LinearMotion([1.0, 0.0], True, bounds, square.bbox()))
    motion = World(bounds, [ramp, mover]).obstacles[1].motion
    (times, offsets, velocities), _ = motion.track.covering(6.5)
    assert times[1] == pytest.approx(6.0, abs=1e-12)
    np.testing.assert_allclose(offsets[1], [6.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(velocities[1], [0.0, -1.0], atol=1e-12)
    # Then it falls 1 m onto the floor and goes back up.
    np.testing.assert_allclose(motion.velocity(7.5), [0.0, 1.0], atol=1e-12)


def test_the_path_is_a_function_of_time_alone():
    data = room(bouncer({"type": "circle", "center": [3.0, 4.0], "radius": 1.2}, [1.3, 0.77]))
    times = [0.0, 3.3, 57.1, 299.9, 1e3, 4321.5]
    first = scenario_from_dict(data).world.obstacles[3].motion
    ahead = [first.offset(t) for t in times]
    second = scenario_from_dict(data).world.obstacles[3].motion
    second.offset(5000.0)  # asked far ahead first: the same events
    behind = [second.offset(t) for t in reversed(times)][::-1]
    np.testing.assert_array_equal(np.array(ahead), np.array(behind))
    world = scenario_from_dict(data).world
    moved = np.array([world.primitives(t).circles[-1, :2] for t in times])
    np.testing.assert_array_equal(moved, np.array(ahead) + np.array([3.0, 4.0]))


def test_a_bouncing_circle_stays_out_of_the_occupied_cells_of_a_grid():
    occupied = np.zeros((10, 20), dtype=bool)
    occupied[0:6, 9:11] = True  # a wall from the floor
    occupied[7:10, 4] = True  # a stub from the ceiling
    grid = OccupancyGrid(occupied, resolution=1.0)
    circle = Circle([2.5, 2.5], 0.7)
    motion = LinearMotion([0.9, 0.61], True, grid.bounds, circle.bbox())
    world = World(None, [Obstacle(circle, motion)], grid)
    moving = world.obstacles[0].motion
    centres = [circle.center + moving.offset(float(t)) for t in np.linspace(0.0, 1500.0, 15001)]
    assert float(world.static_clearance(np.array(centres)).min()) - 0.7 > -1e-9
    (_, offsets, _), _ = moving.track.covering(1500.0)
    on_cells = grid.distance(circle.center + offsets[1:]) - 0.7
    assert int(np.sum(np.abs(on_cells) < 1e-9)) >= 5  # reflections off the cells themselves


def test_a_waypoint_path_through_a_wall_is_refused_naming_both():
    patrol = {
        "type": "circle",
        "center": [10.0, 5.0],
        "radius": 1.0,
        "motion": {"type": "waypoints", "points": [[10, 5], [10, 15], [20, 15]], "speed": 1.0},
    }
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(room(patrol))
    assert str(info.value) == (
        "<dict>: obstacles[3].motion.points: segment 1 ([10, 15] -> [20, 15]) takes the circle "
        "(radius 1) through obstacles[1] (circle); expected a path that keeps the whole shape "
        "clear of the static obstacles"
    )
    # Its disc, not only its centre: ending 1.5 m from the wall's corner with radius 2.
    graze = {**patrol, "radius": 2.0, "center": [16.5, 16.0]}
    graze["motion"] = {"type": "waypoints", "points": [[16.5, 16], [16.5, 12]], "speed": 1.0}
    with pytest.raises(ScenarioError, match=r"segment 0 .* through obstacles\[0\] \(rectangle\)"):
        scenario_from_dict(room(graze))
    # A rectangle dragged diagonally over the inner wall's top sweeps it.
    slab = {"type": "rectangle", "min": [11, 13], "max": [13, 14]}
    points = [[12, 13.5], [18, 11.5]]
    slab["motion"] = {"type": "waypoints", "points": points, "speed": 1.0, "loop": True}
    with pytest.raises(
        ScenarioError, match=r"segment 0 \(\[12, 13.5\] -> \[18, 11.5\]\) takes the rec"
    ):
        scenario_from_dict(room(slab))
    # The goal's path too.
    data = room(bouncer({"type": "circle", "center": [3.0, 4.0], "radius": 0.5}, [0.2, 0.1]))
    goal_path = [[28, 1], [28, 10], [10, 10]]
    data["goal"]["motion"] = {"type": "waypoints", "points": goal_path, "speed": 0.1}
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(data)
    assert "goal.motion.points: segment 1 ([28, 10] -> [10, 10]) takes the goal through " in str(
        info.value
    )
    assert "obstacles[0] (rectangle)" in str(info.value)


def test_a_waypoint_path_clear_of_the_walls_is_accepted():
    path = [[10, 5], [10, 12], [5, 9]]
    patrol = {
        "type": "circle",
        "center": [10.0, 5.0],
        "radius": 1.0,
        "motion": {"type": "waypoints", "points": path, "speed": 1.0, "loop": True},
    }
    s = scenario_from_dict(room(patrol))
    assert s.world.obstacles[3].motion.loop
    # Touching is not crossing: the circle slides along the inner wall at distance 1.
    patrol["motion"] = {"type": "waypoints", "points": [[13, 5], [13, 10]], "speed": 1.0}
    scenario_from_dict(room({**patrol, "center": [13.0, 5.0]}))


def test_a_bouncing_shape_that_starts_in_an_obstacle_or_rattles_is_refused():
    inside = bouncer({"type": "circle", "center": [15.5, 6.0], "radius": 1.0}, [1.0, 0.0])
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(room(inside))
    assert str(info.value) == (
        "<dict>: obstacles[3].motion: expected a bouncing shape to start clear of the static "
        "obstacles, got the circle (radius 1) overlapping obstacles[0] (rectangle) at t = 0"
    )
    # A disc 1e-6 m narrower than a corridor x in [15, 17] reflects every 1e-6 s.
    tight = bouncer({"type": "circle", "center": [16.0, 5.0], "radius": 0.9999995}, [1.0, 0.0])
    data = room(tight)
    data["obstacles"].append({"type": "rectangle", "min": [17, 0], "max": [18, 12]})
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(data)
    assert str(info.value).startswith(
        f"<dict>: obstacles[3].motion.bounce: expected at most {MAX_BOUNCES} reflections within "
        "300 s, got more"
    )


def grid_scenario(obstacles: list, goal_motion=None) -> Scenario:
    """A 20 x 10 m map: a floor wall under row 4 (cols 5-7) with one more cell on top of its
    left end (row 5, col 5), two rectangles that share the line y = 5 from x = 5 to 6."""
    occupied = np.zeros((10, 20), dtype=bool)
    occupied[4, 5:8] = True
    occupied[5, 5] = True
    grid = OccupancyGrid(occupied, resolution=1.0, source="two-step.map")
    goal = GoalSpec([2.0, 5.0], motion=goal_motion or StaticMotion())
    world = World(None, obstacles, grid)
    return Scenario(
        "steps", world, RobotSpec([1.0, 1.0], radius=0.3), SensorSpec(), goal, SimSpec()
    )


def test_paths_through_the_occupied_cells_of_a_map_are_refused():
    seam = WaypointMotion([[2.0, 5.0], [5.5, 5.0]], 0.5)  # along y = 5 into the step
    with pytest.raises(ScenarioError) as info:
        grid_scenario([], seam)
    assert str(info.value) == (
        "steps: goal.motion.points: segment 0 ([2, 5] -> [5.5, 5]) takes the goal through the "
        "occupied cells of two-step.map; expected a path that keeps the whole shape clear of "
        "the static obstacles"
    )
    grid_scenario([], WaypointMotion([[2.0, 5.0], [4.9, 5.0]], 0.5))  # stops short
    grid_scenario([], WaypointMotion([[2.0, 5.0], [2.0, 4.0], [7.0, 4.0]], 0.5))  # under it
    grid_scenario(
        [], WaypointMotion([[2.0, 5.0], [2.0, 6.0], [8.0, 6.0], [8.0, 5.0], [6.5, 5.0]], 0.5)
    )
    circle = Circle([3.0, 8.0], 0.5)
    through = Obstacle(circle, WaypointMotion([[3.0, 8.0], [7.5, 8.0], [7.5, 2.0]], 1.0))
    with pytest.raises(ScenarioError) as info:
        grid_scenario([through])
    assert "motion.points: segment 1 ([7.5, 8] -> [7.5, 2]) takes the circle (radius 0.5) " in str(
        info.value
    )
    assert "through the occupied cells of two-step.map" in str(info.value)
    beside = Obstacle(circle, WaypointMotion([[3.0, 8.0], [8.5, 8.0], [8.5, 2.0]], 1.0))
    grid_scenario([beside])  # 0.5 m from the wall's right side: touching
    square = Rectangle([2.0, 7.0], [3.0, 8.0])
    dragged = Obstacle(square, WaypointMotion([[2.5, 7.5], [6.0, 4.6]], 1.0))
    with pytest.raises(ScenarioError, match="takes the rectangle through the occupied cells"):
        grid_scenario([dragged])


def test_a_bouncing_goal_reflects_off_a_static_obstacle():
    """The goal at (10, 5) moving (1, 0) meets the inner wall's face x = 14 at t = 4."""
    data = room(bouncer({"type": "circle", "center": [3.0, 4.0], "radius": 0.5}, [0.2, 0.1]))
    data["goal"] = {
        "position": [10.0, 5.0],
        "motion": {"type": "linear", "velocity": [1, 0], "bounce": True},
    }
    goal = scenario_from_dict(data).goal
    np.testing.assert_allclose(goal.position_at(3.0), [13.0, 5.0])
    np.testing.assert_allclose(goal.position_at(6.0), [12.0, 5.0])
    np.testing.assert_array_equal(goal.velocity_at(6.0), [-1.0, 0.0])


def test_a_shape_pinched_between_two_obstacles_stops():
    """A unit disc touching two discs at once, whose normals are 0.1° from opposite, would
    reflect between them about 900 times at one instant: it is pinched and stops."""
    bounds = (-10.0, -10.0, 10.0, 10.0)
    tilt = math.radians(0.05)
    left = Circle([-2.0 * math.cos(tilt), 2.0 * math.sin(tilt)], 1.0 - 1e-12)
    right = Circle([2.0 * math.cos(tilt), 2.0 * math.sin(tilt)], 1.0 - 1e-12)
    disc = Circle([0.0, 0.0], 1.0)
    world = World(
        bounds, [left, right, Obstacle(disc, LinearMotion([1.0, 0.0], True, bounds, disc.bbox()))]
    )
    motion = world.obstacles[2].motion
    (_, _, velocities), horizon = motion.track.covering(10.0)
    assert horizon == math.inf
    np.testing.assert_array_equal(velocities[-1], [0.0, 0.0])
    np.testing.assert_allclose(motion.offset(50.0), [0.0, 0.0], atol=1e-9)
