"""The dynamic window approach baseline (Fox, Burgard & Thrun 1997)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wolfnav.errors import ParameterError
from wolfnav.planners import DWAPlanner, make
from wolfnav.planners.dwa import arc_clearance, arc_end, window_cost, window_grid
from wolfnav.robot.kinematics import Unicycle
from wolfnav.sim import simulate


@pytest.mark.parametrize(
    "params",
    [
        {"heading_weight": -0.1},
        {"clearance_weight": math.nan},
        {"velocity_weight": math.inf},
        {"horizon": 0.0},
        {"horizon": "long"},
        {"v_acc": -1.0},
        {"w_acc": 0.0},
        {"v_samples": 1},
        {"w_samples": 2.5},
        {"w_samples": True},
        {"reverse_fraction": 1.5},
        {"reverse_fraction": -0.1},
        {"safety_margin": -1.0},
        {"cell_size": math.nan},
    ],
)
def test_bad_parameters_raise(params):
    with pytest.raises(ParameterError):
        DWAPlanner(**params)
    with pytest.raises(ParameterError):
        make("dwa", **params)


def test_registered_with_its_name():
    assert make("dwa").name == "dwa"


def test_window_respects_the_acceleration_limits(spec):
    planner = DWAPlanner()
    planner.reset(spec, np.random.default_rng(0))
    planner.v, planner.w = 0.5, 1.0
    v, w = planner.window()
    assert v.min() == pytest.approx(0.4) and v.max() == pytest.approx(0.6)
    assert w.min() == pytest.approx(1.0 - math.pi * 0.1)
    assert w.max() == pytest.approx(1.0 + math.pi * 0.1)
    assert v.size == 11 * 21


def test_commands_change_within_the_window_every_step(arena):
    result = simulate(arena("centred"), "dwa", seed=0, max_steps=300)
    traj = result.trajectory
    turn = np.diff(np.unwrap(traj[:, 2])) / 0.1
    speed = np.linalg.norm(np.diff(traj[:, :2], axis=0), axis=1) / 0.1
    assert np.abs(np.diff(turn)).max() <= math.pi * 0.1 + 1e-6
    assert np.abs(np.diff(speed)).max() <= 0.1 + 1e-6


def test_closed_form_rollouts_match_stepped_unicycle():
    rng = np.random.default_rng(3)
    body = Unicycle(0.5, 1.0, math.pi)
    pose = np.array([1.0, 2.0, 0.7])
    v = rng.uniform(-0.5, 1.0, 60)
    w = rng.uniform(-math.pi, math.pi, 60)
    w[:5] = 0.0
    v[5:10] = 0.0
    steps = 30
    end, heading = arc_end(pose, v, w, 0.1, steps)
    points = rng.uniform(-3.0, 5.0, (40, 2)) + pose[:2]
    min_dist, _ = arc_clearance(pose, v, w, 0.1, steps, points, 0.3)
    for i in range(v.size):
        p = pose.copy()
        visited = [p[:2]]
        for _ in range(steps):
            p = body.step(p, v[i], w[i], 0.1)
            visited.append(p[:2])
        assert end[i] == pytest.approx(p[:2], abs=1e-9)
        assert math.remainder(heading[i] - p[2], 2 * math.pi) == pytest.approx(0.0, abs=1e-9)
        stepped = np.linalg.norm(np.array(visited)[:, None] - points[None], axis=2).min()
        # The arc through the visited positions is at most the stepped distance and
        # within a chord's sagitta of it.
        assert min_dist[i] <= stepped + 1e-9
        assert stepped - min_dist[i] < 0.06


def test_window_grid_spans_both_ranges_evenly():
    v, w = window_grid(-0.2, 0.4, 4, -1.0, 1.0, 3)
    grid_v, grid_w = np.meshgrid(np.linspace(-0.2, 0.4, 4), np.linspace(-1.0, 1.0, 3))
    assert np.allclose(v, grid_v.ravel(), rtol=0, atol=1e-15)
    assert np.allclose(w, grid_w.ravel(), rtol=0, atol=1e-15)
    assert v[3] == 0.4 and w[-1] == 1.0


def test_window_cost_terms():
    pose = np.array([0.0, 0.0, 0.0])
    goal = np.array([10.0, 0.0])
    v = np.array([1.0, 0.5, 1.0])
    w = np.array([0.0, 0.0, 1.0])
    min_dist = np.array([2.0, np.inf, 0.0])
    cost = window_cost(pose, goal, v, w, 0.1, 10, min_dist, np.array([0.15, 1.0, 1.0]), 1.0, 0.5)
    # Straight at the goal at full speed: only the clearance term (0.5 / 2).
    assert cost[0] == pytest.approx(0.25)
    # Half speed and nothing sensed: only the speed term.
    assert cost[1] == pytest.approx(0.5)
    # Turning: a heading error at the arc's end, and a touching point costs 0.5 / 1e-9.
    end, heading = arc_end(pose, v[2:], w[2:], 0.1, 10)
    error = abs(math.atan2(-end[0, 1], 10.0 - end[0, 0]) - heading[0])
    assert cost[2] == pytest.approx(0.15 * error + 0.5e9)


def test_entry_distance_on_a_straight_line():
    pose = np.array([0.0, 0.0, 0.0])
    v, w = np.array([1.0, 0.6, 0.5, -0.5]), np.zeros(4)
    point = np.array([[2.0, 0.3]])
    _, entry = arc_clearance(pose, v, w, 0.1, 30, point, 0.5)
    # The disc of radius 0.5 around the point is entered 0.4 m before x = 2.
    assert entry[0] == pytest.approx(1.6)
    assert entry[1] == pytest.approx(1.6)
    # 0.5 m/s for 3 s stops short of it; backing off moves away from it.
    assert math.isinf(entry[2]) and math.isinf(entry[3])


@pytest.mark.parametrize("obstacles", ["open", "wall", "centred"])
def test_reaches_the_goal_without_collision(obstacles, arena):
    m = simulate(arena(obstacles), "dwa", seed=0).metrics
    assert m.status == "reached"
    assert m.collisions == 0


def test_same_seed_same_trajectory():
    a = simulate("paper-dynamic-obstacles", "dwa", seed=2, max_steps=250)
    b = simulate("paper-dynamic-obstacles", "dwa", seed=2, max_steps=250)
    assert np.array_equal(a.trajectory, b.trajectory)


def sampled_arc(pose, v, w, dt, steps, samples=4001):
    """Brute force: ``samples`` positions along the rollout of one (v, w) (the circle through
    the stepped positions, or the line), and the distance travelled to each."""
    t = np.linspace(0.0, 1.0, samples)
    travelled = t * steps * abs(v) * dt
    delta = w * dt
    if delta == 0.0:
        heading = pose[2]
        xy = pose[:2] + (t * steps * v * dt)[:, None] * [math.cos(heading), math.sin(heading)]
        return xy, travelled
    rho = v * dt / (2.0 * math.sin(0.5 * delta))
    b0 = pose[2] + 0.5 * delta - 0.5 * math.pi
    centre = pose[:2] - rho * np.array([math.cos(b0), math.sin(b0)])
    b = b0 + t * steps * delta
    return centre + rho * np.stack((np.cos(b), np.sin(b)), axis=1), travelled


def test_arc_clearance_against_sampled_arcs():
    rng = np.random.default_rng(11)
    contacts = 0
    for trial in range(40):
        pose = np.array([*rng.uniform(-5, 5, 2), rng.uniform(-np.pi, np.pi)])
        v, w = np.meshgrid(np.linspace(-0.5, 1.0, 4), np.linspace(-2.0, 2.0, 5))
        v, w = v.ravel(), w.ravel()
        w[::4] = 0.0
        points = pose[:2] + rng.normal(
            0.0, 1.5 if trial % 2 else 0.4, (int(rng.integers(1, 40)), 2)
        )
        need = float(rng.uniform(0.05, 0.6))
        steps = int(rng.integers(1, 40))
        min_dist, entry = arc_clearance(pose, v, w, 0.1, steps, points, need)
        for i in range(v.size):
            xy, travelled = sampled_arc(pose, v[i], w[i], 0.1, steps)
            gap = np.linalg.norm(xy[:, None] - points[None], axis=2).min(axis=1)
            spacing = travelled[1] * 1.01 + 1e-12
            assert min_dist[i] == pytest.approx(gap.min(), abs=spacing)
            if v[i] == 0.0:
                continue  # standing still: nothing is travelled, whatever the entry says
            inside = np.flatnonzero(gap < need)
            if inside.size and gap[inside].min() < need - spacing:
                assert entry[i] == pytest.approx(travelled[inside[0]], abs=2 * spacing)
                contacts += 1
            elif not inside.size and gap.min() > need + spacing:
                assert math.isinf(entry[i])
    assert contacts > 50  # first contacts were checked, not only misses
