"""The dithering measure (retrace share) on paths whose value is known in closed form."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from wolfnav import simulate
from wolfnav.sim import metrics
from wolfnav.sim.metrics import RETRACE_GAP, RETRACE_STEP, resample, retrace_share, retraced

R = 0.5  # robot radius: eps = R, the gap G = 4 R = 2 m, the sample step R / 4
G = RETRACE_GAP * R
STEP = RETRACE_STEP * R


def polyline(*corners, spacing=0.01):
    """The straight segments between ``corners``, with vertices every ``spacing`` m, as a
    trajectory (x, y, heading 0)."""
    pieces = []
    for a, b in itertools.pairwise(corners):
        a, b = np.asarray(a, float), np.asarray(b, float)
        n = max(1, math.ceil(np.linalg.norm(b - a) / spacing))
        pieces.append(a + np.linspace(0, 1, n + 1)[:-1, None] * (b - a))
    pieces.append(np.asarray(corners[-1], float)[None])
    xy = np.concatenate(pieces)
    return np.column_stack((xy, np.zeros(len(xy))))


def arc(center, radius, start, stop, n=2000):
    """A circular arc from angle ``start`` to ``stop`` (rad) as a trajectory."""
    t = np.linspace(start, stop, n)
    return np.column_stack(
        (center[0] + radius * np.cos(t), center[1] + radius * np.sin(t), np.zeros(n))
    )


def test_a_straight_line_never_retraces():
    assert retrace_share(polyline((0, 0), (20, 0)), R) == 0.0


def test_out_and_back_is_about_half():
    # Back at distance x from the far end, the oldest sample within eps is x + eps behind on
    # the way out, 2x + eps of driving earlier: retraced once 2x + eps >= G.
    length = 20.0
    share = retrace_share(polyline((0, 0), (length, 0), (0, 0)), R)
    expected = (length - (G - R) / 2) / (2 * length)
    assert share == pytest.approx(expected, abs=STEP / length)
    assert 0.45 < share < 0.5


@pytest.mark.parametrize("k", [2, 3, 5, 8])
def test_k_passes_over_one_segment_approach_one(k):
    # Every pass after the first retraces; only the second loses the turn's (G - eps) / 2
    # (the third and later find the pass two before them, a whole lap earlier).
    length = 10.0
    corners = [(length * (i % 2), 0) for i in range(k + 1)]
    share = retrace_share(polyline(*corners), R)
    expected = ((k - 1) * length - (G - R) / 2) / (k * length)
    assert share == pytest.approx(expected, abs=STEP / length)
    assert 1 - 1 / k - 0.04 < share < 1 - 1 / k


def test_a_circle_once_only_closes_over_its_start_and_twice_is_half():
    radius = 5.0
    circumference = 2 * math.pi * radius
    # Driven once it comes back over its own start: the last 2 r asin(eps / 2 r) ~ eps.
    closing = 2 * radius * math.asin(R / (2 * radius))
    once = retrace_share(arc((0, 0), radius, 0, 2 * math.pi), R)
    assert once == pytest.approx(closing / circumference, abs=STEP / circumference)
    assert once < 0.02
    twice = retrace_share(arc((0, 0), radius, 0, 4 * math.pi, n=4000), R)
    assert twice == pytest.approx((circumference + closing) / (2 * circumference), abs=0.005)


def test_curving_and_small_loops_do_not_count():
    corner = polyline((0, 0), (10, 0), (10, 10))
    assert retrace_share(corner, R) == 0.0
    x = np.linspace(0, 30, 3001)
    wiggle = np.column_stack((x, 0.3 * np.sin(2 * math.pi * x / 2.0), np.zeros_like(x)))
    assert retrace_share(wiggle, R) == 0.0
    # A loop round a point under the disc (circumference 2 pi 0.3 < G) is under the gap.
    loop = arc((0, 0), 0.3, 0, 2 * math.pi)
    assert 2 * math.pi * 0.3 < G
    assert retrace_share(loop, R) == 0.0


def test_a_tight_u_turn_counts_only_beyond_the_gap():
    # Out along y = 0, a half circle of radius rho = R / 4, back along y = 2 rho (within eps
    # of the way out). Back at distance y from the turn, the oldest sample within eps is w =
    # sqrt(eps^2 - (2 rho)^2) further on the way out, 2y + pi rho + w of driving earlier.
    rho, length = R / 4, 10.0
    out = polyline((0, 0), (length, 0))
    turn = arc((length, rho), rho, -math.pi / 2, math.pi / 2, n=200)
    back = polyline((length, 2 * rho), (0, 2 * rho))
    trajectory = np.concatenate((out, turn[1:], back[1:]))
    w = math.sqrt(R**2 - (2 * rho) ** 2)
    retraced_length = length - (G - math.pi * rho - w) / 2
    total = 2 * length + math.pi * rho
    assert retrace_share(trajectory, R) == pytest.approx(retraced_length / total, abs=STEP / total)
    points, _ = resample(trajectory[:, :2], STEP)
    flags = retraced(points, R, round(RETRACE_GAP / RETRACE_STEP))
    on_turn = points[:, 0] > length
    assert on_turn.any() and not flags[on_turn].any()


def test_more_vertices_and_turning_on_the_spot_change_nothing():
    rng = np.random.default_rng(3)
    corners = np.cumsum(rng.uniform(-3, 3, (40, 2)), axis=0)
    coarse = np.column_stack((corners, np.zeros(len(corners))))
    fine = polyline(*corners, spacing=0.05)
    assert len(fine) > 10 * len(coarse)
    share = retrace_share(coarse, R)
    assert 0.05 < share < 0.95
    assert retrace_share(fine, R) == pytest.approx(share, abs=0.01)
    spins = np.repeat(coarse, 5, axis=0)
    spins[:, 2] = np.arange(len(spins))
    assert retrace_share(spins, R) == share


def test_the_fast_search_agrees_with_every_pair():
    rng = np.random.default_rng(7)
    walk = np.cumsum(rng.normal(0, 0.4, (300, 2)), axis=0)
    points, _ = resample(walk, STEP)
    gap = 16
    d = np.linalg.norm(points[:, None] - points[None], axis=2)
    older = np.arange(len(points))[None, :] <= np.arange(len(points))[:, None] - gap
    brute = ((d <= R) & older).any(axis=1)
    assert 0.1 < brute.mean() < 0.9
    assert np.array_equal(retraced(points, R, gap), brute)


def test_oscillating_for_ten_thousand_steps():
    # 500 passes of 2 m: the first is new and the second loses (G - eps) / 2, as above.
    s = np.arange(10_001) * 0.1
    x = 2 - np.abs(s % 4 - 2)
    share = retrace_share(np.column_stack((x, np.zeros_like(x), np.zeros_like(x))), R)
    assert share == pytest.approx((1000 - 2 - (G - R) / 2) / 1000, abs=STEP / 1000)


def test_a_long_path_is_sampled_more_coarsely(monkeypatch):
    monkeypatch.setattr(metrics, "MAX_SAMPLES", 400)  # the step becomes 1 m instead of R / 4
    steps = []

    def spy(xy, step):
        points, lengths = resample(xy, step)
        steps.append(lengths[0])
        return points, lengths

    monkeypatch.setattr(metrics, "resample", spy)
    length = 200.0
    share = retrace_share(polyline((0, 0), (length, 0), (0, 0), spacing=0.1), R)
    assert steps == [pytest.approx(1.0)]
    assert share == pytest.approx((length - (G - R) / 2) / (2 * length), abs=1 / length)


def test_a_robot_that_never_moved_has_no_value():
    still = np.zeros((10, 3))
    still[:, 2] = np.linspace(0, 3, 10)
    assert math.isnan(retrace_share(still, R))


def test_episodes_carry_it():
    free = simulate("paper-map1-free", "mgwo", seed=0)
    assert free.metrics.dithering == retrace_share(free.trajectory, free.scenario.robot.radius)
    assert 0.0 <= free.metrics.dithering < 0.01
    assert free.to_dict()["dithering"] == free.metrics.dithering
