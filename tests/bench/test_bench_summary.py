"""Summaries from results.jsonl alone: aggregates, the score, Table 3 and its test."""

from __future__ import annotations

import csv
import json
import random

import numpy as np
import pytest
from scipy.stats import wilcoxon

from wolfnav.bench import barn_score, build_summary, load_results, paired_wilcoxon, summarize
from wolfnav.bench.stats import cell_stats, enhancement
from wolfnav.errors import ParameterError


def rec(planner, seed, status="reached", length=10.0, sim_time=12.0, **extra):
    reached = status == "reached"
    record = {
        "scenario": "map",
        "scenario_hash": "0123456789abcdef",
        "planner": planner,
        "params": {},
        "seed": seed,
        "max_steps": None,
        "wolfnav_version": "0.1.0",
        "max_speed": 1.0,
        "status": status,
        "path_length": length,
        "steps": round(sim_time * 10),
        "sim_time": sim_time,
        "collisions": 0,
        "collided_with": None,
        "min_clearance": 0.2,
        "total_turn": 1.0,
        "plan_ms_median": 1.0,
        "plan_ms_p99": 2.0,
        "optimal_length": 10.0,
        "length_ratio": length / 10.0 if reached else None,
        "final_distance": 0.3 if reached else 5.0,
        "error": None,
        "wall_s": 0.5,
    }
    record.update(extra)
    return record


def write(folder, records):
    folder.mkdir(exist_ok=True)
    text = "".join(json.dumps(r) + "\n" for r in records)
    (folder / "results.jsonl").write_text(text)


def test_barn_score():
    assert barn_score(rec("a", 0, sim_time=10.0)) == pytest.approx(0.5)
    assert barn_score(rec("a", 0, sim_time=40.0)) == pytest.approx(0.25)
    assert barn_score(rec("a", 0, sim_time=100.0)) == pytest.approx(1 / 8)
    assert barn_score(rec("a", 0, sim_time=30.0, max_speed=2.0)) == pytest.approx(5 / 30)
    assert barn_score(rec("a", 0, status="timeout")) == 0.0
    assert barn_score(rec("a", 0, status="error", optimal_length=None)) == 0.0
    assert barn_score(rec("a", 0, optimal_length=None)) is None


def test_cell_statistics_count_failures_and_average_reached_runs():
    cell = [
        rec("a", 0, length=10.0, sim_time=10.0),
        rec("a", 1, length=12.0, sim_time=40.0),
        rec("a", 2, status="timeout", length=99.0),
        rec("a", 3, status="error", error="ValueError: x", path_length=None, min_clearance=None),
        rec("a", 4, status="collision", length=5.0, collisions=1, min_clearance=-0.1),
    ]
    stats = cell_stats(cell)
    assert (stats["n"], stats["reached"], stats["errors"], stats["timeouts"]) == (5, 2, 1, 1)
    assert stats["success_rate"] == 0.4
    assert stats["collisions"] == 1 and stats["collision_rate"] == 0.2
    assert stats["path_length_mean"] == pytest.approx(11.0)
    assert stats["path_length_std"] == pytest.approx(np.std([10.0, 12.0], ddof=1))
    assert stats["length_ratio_max"] == pytest.approx(1.2)
    assert stats["min_clearance_min"] == pytest.approx(-0.1)
    assert stats["score"] == pytest.approx((0.5 + 0.25 + 0 + 0 + 0) / 5)


def test_enhancement_rate_on_seeds_where_both_reached():
    rng = np.random.default_rng(1)
    mgwo = [rec("mgwo", s, length=10.0 + 0.1 * rng.random()) for s in range(9)]
    rival = [rec("apso", s, length=10.5 + 0.3 * rng.random()) for s in range(8)]
    rival.append(rec("apso", 8, status="stuck", length=3.0))
    row = enhancement(mgwo, rival)
    lr = np.array([r["path_length"] for r in rival[:8]])
    lm = np.array([r["path_length"] for r in mgwo[:8]])
    assert row["pairs"] == 8 and row["mgwo_shorter"] == 8
    assert row["rate_pct"] == pytest.approx((lr.mean() - lm.mean()) / lr.mean() * 100)
    assert row["wilcoxon_p"] == pytest.approx(wilcoxon(lr - lm).pvalue)
    assert row["p_note"] == ""


def test_wilcoxon_not_applicable_cases():
    assert paired_wilcoxon([1.0] * 5, [0.5] * 5) == (None, "n = 5 < 6")
    assert paired_wilcoxon([2.0] * 7, [2.0] * 7) == (None, "all differences zero")
    p, note = paired_wilcoxon([2.0] * 6, [1.0] * 6)
    assert p == pytest.approx(0.03125) and note == ""


def sample_records():
    records = []
    for seed in range(7):
        records.append(rec("mgwo", seed, length=10.0 + 0.01 * seed))
        records.append(rec("apso", seed, length=10.4 + 0.02 * seed))
        records.append(rec("wdo", seed, length=10.2, status="reached" if seed < 3 else "timeout"))
    records.append(rec("apso", 0, scenario="other", scenario_hash="f" * 16))
    return records


def test_summary_tables(tmp_path):
    summary = build_summary(sample_records())
    assert [(r["scenario"], r["planner"]) for r in summary.rows] == [
        ("map", "mgwo"),
        ("map", "apso"),
        ("map", "wdo"),
        ("other", "apso"),
    ]
    apso, wdo = summary.enhancement
    assert (apso["rival"], apso["pairs"]) == ("apso", 7) and apso["rate_pct"] > 3
    assert (wdo["rival"], wdo["pairs"], wdo["wilcoxon_p"]) == ("wdo", 3, None)
    assert "| map | wdo | 3 |" in summary.markdown
    assert "n/a (n = 3 < 6)" in summary.markdown
    assert [a["rival"] for a in summary.averages] == ["apso", "wdo"]


def test_summaries_reproduce_from_the_file_in_any_order(tmp_path):
    records = sample_records()
    write(tmp_path / "a", records)
    random.Random(3).shuffle(records)
    write(tmp_path / "b", records)
    summarize(tmp_path / "a", figures=False)
    summarize(tmp_path / "b", figures=True)
    for name in ("summary.md", "summary.csv", "enhancement.csv"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()
    assert (tmp_path / "b" / "figures" / "map-length-ratio.png").exists()
    header = (tmp_path / "a" / "summary.csv").read_text().splitlines()[0].split(",")
    assert header[:5] == ["scenario", "scenario_hash", "params", "max_steps", "planner"]
    assert {"success_rate", "length_ratio_max", "score", "plan_ms_p99"} <= set(header)


def test_load_results_keeps_the_last_record_and_skips_bad_lines(tmp_path):
    write(tmp_path, [rec("mgwo", 0, status="error", error="E: x"), rec("mgwo", 0)])
    with open(tmp_path / "results.jsonl", "a") as fh:
        fh.write("{not json\n" + json.dumps({"planner": "mgwo"}) + "\n")
    with pytest.warns(UserWarning, match="skipped 2"):
        records = load_results(tmp_path)
    assert [r["status"] for r in records] == ["reached"]


def test_summarize_needs_a_results_file(tmp_path):
    with pytest.raises(ParameterError, match="no results file"):
        summarize(tmp_path)


def test_dithering_is_averaged_over_runs_and_unknown_in_older_records(tmp_path):
    older = [rec("mgwo", s) for s in range(3)]  # written before the measure: no such field
    newer = [
        rec("apso", 0, dithering=0.1),
        rec("apso", 1, status="timeout", dithering=0.5),
        rec("apso", 2, status="error", error="E: x", dithering=None),
    ]
    assert "dithering" not in older[0]
    write(tmp_path, older + newer)
    summary = summarize(tmp_path, figures=False)
    by_planner = {r["planner"]: r for r in summary.rows}
    assert by_planner["mgwo"]["dithering_mean"] is None
    assert by_planner["apso"]["dithering_mean"] == pytest.approx(0.3)
    with open(tmp_path / "summary.csv", newline="") as fh:
        table = {r["planner"]: r for r in csv.DictReader(fh)}
    assert table["mgwo"]["dithering_mean"] == ""
    assert float(table["apso"]["dithering_mean"]) == pytest.approx(0.3)
    lines = (tmp_path / "summary.md").read_text().splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("| planner |"))
    stop = lines.index("", start)
    table = [[c.strip() for c in line.strip("|").split("|")] for line in lines[start:stop]]
    column = table[0].index("dithering")
    assert {row[0]: row[column] for row in table[2:]} == {"mgwo": "n/a", "apso": "0.300"}
