"""The bench tables count unreachable claims, and the wrong ones (the oracle had a path)."""

from __future__ import annotations

import math

from wolfnav.bench.markdown import _failures
from wolfnav.bench.stats import cell_stats, spl


def record(status, optimal):
    return {"status": status, "optimal_length": optimal, "path_length": 10.0, "collisions": 0}


def test_claims_are_counted_and_wrong_ones_flagged():
    rows = [record("unreachable", math.nan), record("unreachable", 12.0), record("reached", 9.0)]
    stats = cell_stats(rows)
    assert (stats["unreachable"], stats["unreachable_wrong"], stats["reached"]) == (2, 1, 1)
    assert _failures(stats) == "unreachable 2 (1 with a path)"
    # The correct claim has no optimum and drops out of SPL; the wrong one scores 0.
    assert spl(rows) == (0.45, 2, 1)


def test_a_correct_claim_alone_is_no_failure_of_note():
    stats = cell_stats([record("unreachable", None)])
    assert _failures(stats) == "unreachable 1"
    assert stats["spl"] is None and stats["spl_excluded"] == 1
