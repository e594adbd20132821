"""SPL (Anderson et al. 2018) on hand-computed episodes, and the summary built around it."""

from __future__ import annotations

import pytest
from bench.test_bench_summary import rec

from wolfnav.bench import build_summary, spl
from wolfnav.bench.stats import cell_stats, spl_term


@pytest.mark.parametrize(
    ("record", "term"),
    [
        # reached: l / max(p, l) = 10 / 12.5
        (rec("mgwo", 0, length=12.5), 0.8),
        (rec("mgwo", 0, length=20.0, optimal_length=5.0), 0.25),
        # p = l and p < l (the oracle's grid path can be a little longer): 1, not above
        (rec("mgwo", 0, length=10.0), 1.0),
        (rec("mgwo", 0, length=9.7), 1.0),
        # an episode that did not reach scores 0, whatever its length
        (rec("mgwo", 0, status="collision", length=3.0, collisions=1), 0.0),
        (rec("mgwo", 0, status="timeout", length=40.0), 0.0),
        (rec("mgwo", 0, status="stuck", length=4.0), 0.0),
        # reached with a contact (a record of the rule before a contact ended the episode)
        (rec("mgwo", 0, length=10.0, collisions=1), 0.0),
        # an error is a failure; its record holds no optimum, and needs none for a 0
        (rec("mgwo", 0, status="error", length=None, optimal_length=None), 0.0),
        # unknown optimum (no oracle path): not scored, neither 0 nor 1
        (rec("mgwo", 0, status="timeout", optimal_length=None), None),
        (rec("mgwo", 0, length=12.0, optimal_length=None), None),
    ],
)
def test_spl_term(record, term):
    assert spl_term(record) == (None if term is None else pytest.approx(term))


def test_spl_is_the_mean_over_scored_episodes_and_counts_the_rest():
    records = [
        rec("mgwo", 0, length=12.5),  # 0.8
        rec("mgwo", 1, status="collision", length=2.0, collisions=1),  # 0
        rec("mgwo", 2, status="timeout", length=30.0),  # 0
        rec("mgwo", 3, length=10.0),  # 1
        rec("mgwo", 4, status="timeout", optimal_length=None),  # left out
    ]
    value, scored, excluded = spl(records)
    assert value == pytest.approx(1.8 / 4) and (scored, excluded) == (4, 1)
    stats = cell_stats(records)
    assert stats["spl"] == pytest.approx(0.45)
    assert (stats["spl_n"], stats["spl_excluded"]) == (4, 1)
    assert stats["success_rate"] == pytest.approx(2 / 5)
    assert spl([rec("mgwo", 0, optimal_length=None)]) == (None, 0, 1)
    assert spl([]) == (None, 0, 0)


def test_spl_separates_planners_the_barn_score_ties():
    """Both reach every time at top speed, so their BARN scores saturate at 0.5; SPL sees
    that one drives 25 % longer."""
    straight = [rec("mgwo", s, length=10.0, sim_time=10.0) for s in range(3)]
    detour = [rec("apso", s, length=12.5, sim_time=12.5) for s in range(3)]
    a, b = cell_stats(straight), cell_stats(detour)
    assert a["score"] == pytest.approx(0.5) and b["score"] == pytest.approx(0.5)
    assert a["spl"] == pytest.approx(1.0) and b["spl"] == pytest.approx(0.8)


def test_summary_heads_each_table_with_spl_and_shows_the_exclusions():
    records = [rec("mgwo", 0, length=12.5), rec("mgwo", 1, status="timeout", optimal_length=None)]
    summary = build_summary(records)
    header = next(line for line in summary.markdown.splitlines() if line.startswith("| planner"))
    cells = [c.strip() for c in header.strip("|").split("|")]
    assert cells[:3] == ["planner", "n", "SPL"] and cells[-1] == "BARN score"
    assert "| mgwo | 2 | 0.800 (1 excl.) |" in summary.markdown
    (row,) = summary.rows
    assert (row["spl"], row["spl_n"], row["spl_excluded"]) == (pytest.approx(0.8), 1, 1)
