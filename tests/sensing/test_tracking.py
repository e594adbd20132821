"""Moving obstacles told from static ones, with their velocities, from scans only."""

from __future__ import annotations

import math

import numpy as np

from wolfnav.sensing.lidar import Lidar
from wolfnav.sensing.memory import OccupancyMemory
from wolfnav.sensing.tracking import MotionTracker

LIDAR = Lidar(8.0, 2 * math.pi, 180)
WALLS = np.array([[2.0, 2.0, 18.0, 2.0], [18.0, 2.0, 18.0, 18.0]])


def run(robot_path, circle_path, radius=0.6, dt=0.1):
    mem = OccupancyMemory((0, 0, 20, 20), 0.3, 0.5)
    tracker = MotionTracker()
    out = []
    for k, (pose, centre) in enumerate(zip(robot_path, circle_path, strict=True)):
        circles = np.empty((0, 3)) if centre is None else np.array([[*centre, radius]])
        scan = LIDAR.scan(np.asarray(pose, float), circles, WALLS)
        tracked = tracker.update(scan, mem, k * dt)
        mem.update(scan, tracked.static)
        out.append((scan, tracked))
    return mem, out


def test_a_crossing_obstacle_is_tracked_with_its_velocity():
    velocity = np.array([0.0, 0.8])
    steps = 40
    robots = [(6.0, 10.0, 0.0)] * steps
    circles = [np.array([10.0, 5.0]) + velocity * 0.1 * k for k in range(steps)]
    _, out = run(robots, circles)
    _, tracked = out[-1]
    assert tracked.moving_points.shape[0] > 0
    est = tracked.moving_velocities.mean(axis=0)
    assert np.linalg.norm(est - velocity) < 0.3
    centre = circles[-1]
    assert np.all(np.linalg.norm(tracked.moving_points - centre, axis=1) < 0.6 + 1e-6)


def test_static_walls_stay_static_while_the_robot_moves():
    steps = 60
    robots = [(4.0 + 0.1 * k, 6.0 + 0.05 * k, 0.3) for k in range(steps)]
    mem, out = run(robots, [None] * steps)
    for _, tracked in out:
        assert tracked.moving_points.shape[0] == 0
    assert mem.occupied_points().shape[0] > 20


def test_moving_hits_are_kept_out_of_the_static_memory():
    velocity = np.array([-0.7, 0.0])
    steps = 50
    robots = [(5.0, 10.0, 0.0)] * steps
    circles = [np.array([14.0, 12.0]) + velocity * 0.1 * k for k in range(steps)]
    mem, _ = run(robots, circles)
    final = circles[-1]
    assert mem.points_near(final, 0.7).shape[0] == 0


def test_the_arena_walls_are_never_tracked_as_moving():
    # Driving along the walls of an empty 20 x 20 m arena: the stretch of wall in range
    # slides along with the robot, its hits fall in cells that earlier beams crossed, and
    # without the arena's bounds the tracker took the walls for an obstacle moving with it.
    arena = np.array([[0, 0, 20, 0], [20, 0, 20, 20], [20, 20, 0, 20], [0, 20, 0, 0]], float)
    poses = [(2.0 + 0.1 * k, 1.5, 0.0) for k in range(120)]

    def moving_steps(tracker):
        mem = OccupancyMemory((0, 0, 20, 20), 0.25, 0.6)
        count = 0
        for k, pose in enumerate(poses):
            scan = LIDAR.scan(np.asarray(pose), np.empty((0, 3)), arena)
            tracked = tracker.update(scan, mem, k * 0.1)
            mem.update(scan, tracked.static)
            count += tracked.moving_points.shape[0] > 0
        return count

    assert moving_steps(MotionTracker(bounds=(0.0, 0.0, 20.0, 20.0), wall_tolerance=1e-6)) == 0
    assert moving_steps(MotionTracker()) > 0


def test_walls_driven_along_or_at_and_back_are_not_tracked_as_moving():
    # A corridor of interior walls (not the arena's): beams grazing a wall cross the cells
    # of its surface before a hit marks them, so its hits land in cells seen free, and the
    # visible stretch slides as the robot drives: walls were tracked as moving at up to
    # 7 m/s, and a robot that backed off from such a "mover" and came back stayed stuck.
    # Their hits lie on the surface traced one scan before: still. What stays ambiguous is
    # a lone far hit at grazing incidence (its neighbours beyond the cluster gap, or out of
    # range): at a fixed bearing it slides along the wall with the robot.
    walls = np.array([[2, 8, 18, 8], [2, 9.5, 18, 9.5], [10, 9.5, 10, 14]], dtype=float)
    along = [(3.0 + 0.1 * k, 8.75, 0.0) for k in range(100)]
    back_and_forth = [(9.0 + 0.07 * (k % 2), 8.75, 0.0) for k in range(60)]
    for poses in (along, back_and_forth):
        mem = OccupancyMemory((0, 0, 20, 20), 0.25, 0.6)
        tracker = MotionTracker(bounds=(0.0, 0.0, 20.0, 20.0), wall_tolerance=1e-6)
        for k, pose in enumerate(poses):
            scan = LIDAR.scan(np.asarray(pose), np.empty((0, 3)), walls)
            tracked = tracker.update(scan, mem, k * 0.1)
            mem.update(scan, tracked.static)
            moving = tracked.moving_points
            assert np.all(np.linalg.norm(moving - pose[:2], axis=1) > 4.0), k
