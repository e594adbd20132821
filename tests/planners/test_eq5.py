"""Eq (5) and the swarm planner's command against references written from their definitions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wolfnav.planners import SwarmPlanner
from wolfnav.planners.eq5 import eq5_costs, eq5_terms
from wolfnav.planners.sensed import moves_clear_of, segment_min
from wolfnav.planners.swarm_step import command, finish, remainder


def _point_segment(q, a, b) -> float:
    """Distance from the point ``q`` to the segment ``a -> b``, by projection."""
    d = np.subtract(b, a)
    length2 = float(d @ d)
    t = 0.0 if length2 == 0.0 else min(max(float((np.subtract(q, a)) @ d) / length2, 0.0), 1.0)
    return math.dist(q, np.add(a, t * d))


def _eq5_by_hand(p: SwarmPlanner, pose, carrot, static, moving, velocities, phi, s=1.0):
    """Eq (5) from its definition: goal term + alpha_obstacle / clearance + alpha_turn * turn;
    a swept disc closer than the limit to a point (static: anywhere along the move; moving:
    at a third, two thirds and all of the horizon, the robot as far along its move) is
    infeasible: penalty + cost + 100 * the squared distance it is short by."""
    radius, margin = p.spec.radius, p._margin
    limit, lookahead, horizon = radius + margin, p._lookahead, p._horizon
    start = pose[:2]
    end = start + s * lookahead * np.array([math.cos(phi), math.sin(phi)])
    goal = math.dist(end, carrot)
    cost = p.alpha_goal * goal + p._alpha_turn * abs(phi - pose[2])
    near = [
        (q, v)
        for q, v in zip(moving, velocities, strict=True)
        if math.dist(q, start) <= p._reach + math.hypot(*v) * horizon
    ]
    dists = [math.dist(end, q) for q in static]
    violation = 0.0
    if len(static):
        nearest = min(math.dist(start, q) for q in static)
        need = min(limit, nearest - 1e-9)
        swept = min(_point_segment(q, start, end) for q in static)
        violation += max(need**2 - swept**2, 0.0)
    if near:
        nearest = min(math.dist(start, q) for q, _ in near)
        need = min(limit, nearest - 1e-9)
        gaps = []
        for k in (1, 2, 3):
            tau = horizon * k / 3
            at = start + (k / 3) * (end - start)
            gaps += [math.dist(at, np.add(q, tau * np.asarray(v))) for q, v in near]
        violation += max(need**2 - min(gaps) ** 2, 0.0)
        dists += gaps
    if dists:
        cost += p._alpha_obstacle / (max(min(dists), 1e-3 + radius) - radius)
    reach = math.dist(start, carrot) + lookahead
    worst = p.alpha_goal * reach + p._alpha_turn * math.pi + p._alpha_obstacle * 1e3
    penalty = 1000.0 if worst < 1000.0 else 2.0 * worst
    return penalty + cost + 100.0 * violation if violation > 0 else cost


@pytest.fixture
def planner(spec) -> SwarmPlanner:
    p = SwarmPlanner("mgwo")
    p.reset(spec, np.random.default_rng(0))
    return p


@pytest.mark.parametrize("seed", range(6))
def test_eq5_is_its_definition_for_random_scenes(planner, seed):
    """Random walls of points and moving points around the robot, random candidate moves
    (some infeasible), with and without a speed factor."""
    rng = np.random.default_rng(seed)
    p = planner
    pose = np.array([5.0, 5.0, rng.uniform(-3, 3)])
    carrot = pose[:2] + rng.uniform(-4, 4, 2)
    static = pose[:2] + rng.uniform(-2.5, 2.5, (int(rng.integers(0, 30)), 2))
    moving = pose[:2] + rng.uniform(-3, 3, (int(rng.integers(0, 4)), 2))
    velocities = rng.normal(0, 1.5, moving.shape)
    terms = eq5_terms(pose, carrot, 0.0, static, moving, velocities, p.settings)
    X = np.column_stack([pose[2] + rng.uniform(-math.pi, math.pi, 40), rng.uniform(-1, 1, 40)])
    for pack in (X[:, :1].copy(), X):
        out = np.empty(pack.shape[0])
        eq5_costs(pack, terms, out)
        for row, got in zip(pack, out, strict=True):
            s = row[1] if pack.shape[1] == 2 else 1.0
            want = _eq5_by_hand(p, pose, carrot, static, moving, velocities, row[0], s)
            assert got == pytest.approx(want, rel=1e-9, abs=1e-9)


def test_eq5_terms_by_hand(planner):
    """Three candidate moves next to one point, computed here number by number."""
    p = planner  # radius 0.5, margin 0.1 * 0.5 + 0.05 = 0.1, lookahead 1.0, alphas 1, 0.05, 0.05
    assert (p.spec.radius, p._margin, p._lookahead) == (0.5, pytest.approx(0.1), 1.0)
    pose = np.array([0.0, 0.0, 0.0])
    carrot = np.array([3.0, 0.0])
    point = np.array([[1.0, 1.0]])
    terms = eq5_terms(pose, carrot, 0.5, point, np.empty((0, 2)), np.empty((0, 2)), p.settings)
    X = np.array([[0.0], [math.pi / 4], [-math.pi / 2]])
    out = np.empty(3)
    eq5_costs(X, terms, out)
    # Straight on: p' = (1, 0), 2 m from the carrot (+0.5 cost-to-go), 1 m from the point.
    assert out[0] == pytest.approx(1.0 * (2.0 + 0.5) + 0.05 / (1.0 - 0.5))
    # Towards the point: p' 0.414 m from it, inside radius + margin: infeasible.
    gap = math.sqrt(2.0) - 1.0
    short = 0.6**2 - gap**2
    goal = math.dist((math.sqrt(0.5), math.sqrt(0.5)), (3.0, 0.0)) + 0.5
    inner = goal + 0.05 * math.pi / 4 + 0.05 / (max(gap, 0.501) - 0.5)
    assert out[1] == pytest.approx(1000.0 + inner + 100.0 * short)
    # Away from it, a quarter-turn to the right: p' = (0, -1), sqrt(5) from the point.
    turn = 0.05 * math.pi / 2
    want = math.dist((0.0, -1.0), (3.0, 0.0)) + 0.5 + turn + 0.05 / (math.sqrt(5.0) - 0.5)
    assert out[2] == pytest.approx(want)


def test_no_points_leaves_goal_and_turn(planner):
    p = planner
    none = np.empty((0, 2))
    terms = eq5_terms(
        np.array([1.0, 2.0, 0.5]), np.array([4.0, 6.0]), 0.0, none, none, none, p.settings
    )
    out = np.empty(1)
    eq5_costs(np.array([[0.5]]), terms, out)
    end = (1.0 + math.cos(0.5), 2.0 + math.sin(0.5))
    assert out[0] == pytest.approx(math.dist(end, (4.0, 6.0)))


@pytest.mark.parametrize("y", [2.0 * math.pi, 2.0, 0.75, 1e-3])
def test_remainder_is_pythons(y):
    """Exact, ties to even (3 mod 2 is -1, 5 mod 2 is 1), signed zeros and huge values."""
    rng = np.random.default_rng(4)
    xs = [0.0, -0.0, 5e-324, -5e-324, 1e300, -1e300, y, -y, 0.5 * y, -0.5 * y, 1.5 * y]
    xs += [2.5 * y, -2.5 * y, 3.0, 5.0, -3.0, math.pi, -math.pi, math.nextafter(math.pi, 9)]
    xs += list(rng.normal(0.0, 10.0, 300)) + list(np.round(rng.normal(0.0, 40.0, 300)) * 0.5 * y)
    for x in xs:
        got, want = remainder(float(x), y), math.remainder(float(x), y)
        assert math.copysign(1.0, got) == math.copysign(1.0, want) and got == want, x


def test_command_turns_within_the_limit_and_stops_before_a_wall(planner):
    p = planner
    s = p.spec
    pose = np.array([5.0, 5.0, 0.0])
    none = np.empty((0, 2))
    speed, turn = command(pose, 0.2, 1.0, none, p.settings)
    assert turn == pytest.approx(0.2 / s.dt) and speed == pytest.approx(s.max_speed)
    speed, turn = command(pose, math.pi - 0.1, 1.0, none, p.settings)
    assert turn == pytest.approx(s.max_turn_rate)  # clamped, then misaligned by 0.1 ...
    residual = math.pi - 0.1 - s.max_turn_rate * s.dt
    assert speed == pytest.approx(s.max_speed * max(0.0, math.cos(residual)))
    wall = np.array([[5.6, 5.0]])  # 0.6 m ahead: a 0.1 m step leaves 0.5 < radius + margin/2
    assert command(pose, 0.0, 1.0, wall, p.settings)[0] == 0.0
    assert command(pose, math.pi, 1.0, wall, p.settings)[0] == 0.0  # turning first: no speed
    assert command(pose, 0.0, 1.0, wall + 1.0, p.settings)[0] == pytest.approx(s.max_speed)


def test_the_chosen_step_is_checked_against_hits_taken_for_moving_ones_too(planner):
    # The tracker takes some hits of static walls (seen edge-on, partly) for moving ones; a
    # step checked against the static points alone drove into them (13 collisions of mgwo
    # on 480 solvable generated worlds).
    p = planner
    pose = np.array([5.0, 5.0, 0.0])
    none = np.empty((0, 2))
    ahead = np.array([[5.6, 5.0]])
    sensed = (pose, np.array([9.0, 5.0]), 0.0, none, ahead, np.zeros((1, 2)))
    *_, speed, _ = finish(sensed, np.array([0.0]), 0.0, 1e3, p.settings)
    assert speed == 0.0
    sensed = (pose, np.array([9.0, 5.0]), 0.0, none, ahead + 1.0, np.zeros((1, 2)))
    *_, speed, _ = finish(sensed, np.array([0.0]), 0.0, 1e3, p.settings)
    assert speed > 0.0


def test_segment_min_by_projection():
    rng = np.random.default_rng(3)
    for _ in range(100):
        a = rng.uniform(-5, 5, 2)
        ends = a + rng.normal(0, 1, (int(rng.integers(1, 5)), 2))
        ends[0] = a if rng.random() < 0.2 else ends[0]  # a zero-length move
        q = rng.uniform(-6, 6, (int(rng.integers(1, 40)), 2))
        got = np.empty(ends.shape[0])
        segment_min(a, ends, q, got)
        want = [min(_point_segment(x, a, b) for x in q) for b in ends]
        assert got == pytest.approx(want, rel=1e-12, abs=1e-12)


def test_moves_clear_of_keeps_the_limit_or_the_present_gap():
    rng = np.random.default_rng(4)
    for _ in range(100):
        a = rng.uniform(-2, 2, 2)
        ends = a + rng.normal(0, 0.5, (4, 2))
        q = rng.uniform(-3, 3, (int(rng.integers(1, 20)), 2))
        limit = float(rng.uniform(0.1, 1.5))
        here = min(math.dist(x, a) for x in q)
        need = min(limit, here)
        got = moves_clear_of(a, ends, q, limit)
        for b, ok in zip(ends, got, strict=True):
            gap = min(_point_segment(x, a, b) for x in q)
            if abs(gap - need) > 1e-8:  # the rule's 1e-9 slack aside
                assert ok == (gap >= need)
    assert moves_clear_of(np.zeros(2), np.ones((2, 2)), np.empty((0, 2)), 1.0).all()
