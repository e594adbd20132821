"""``wolfnav run``, ``bench`` and ``optimize`` with another library's optimizer."""

from __future__ import annotations

import json

import pytest

from wolfnav.cli.main import main

pytest.importorskip("mealpy", reason="needs the metaheuristics extra")


def test_run_reaches_the_target_with_mealpy_gwo(capsys: pytest.CaptureFixture) -> None:
    assert main(["run", "paper-map1-free", "--planner", "mealpy:OriginalGWO", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["status"] == "reached" and data["collisions"] == 0
    assert data["planner"] == "mealpy:OriginalGWO"


def test_bench_sweeps_a_library_optimizer_beside_ours(tmp_path, capsys) -> None:
    out = tmp_path / "out"
    args = ["bench", "--scenarios", "paper-dynamic-target", "--planners", "mealpy:OriginalWOA,mgwo"]
    assert main([*args, "--seeds", "1", "--out", str(out), "--no-figures", "--no-progress"]) == 0
    records = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
    assert sorted(r["planner"] for r in records) == ["mealpy:OriginalWOA", "mgwo"]
    assert all(r["status"] == "reached" for r in records)
    woa = next(r for r in records if r["planner"] == "mealpy:OriginalWOA")
    assert woa["planner_params"]["optimizer"] == "mealpy:OriginalWOA"
    assert "mealpy:OriginalWOA" in (out / "summary.md").read_text()
    capsys.readouterr()
    assert main(["bench", "--planners", "mealpy:OriginalWAO", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "close matches:" in err and "mealpy:OriginalWOA," in err and err.count("\n") == 1


def test_optimize_takes_library_names(capsys: pytest.CaptureFixture) -> None:
    argv = ["optimize", "--algorithms", "mgwo,mealpy:OriginalGWO", "--function", "sphere"]
    argv += ["--dim", "2", "--agents", "10", "--iterations", "20", "--seeds", "2", "--json"]
    assert main(argv) == 0
    results = json.loads(capsys.readouterr().out)["results"]
    assert set(results) == {"mgwo", "mealpy:OriginalGWO"}
    assert results["mealpy:OriginalGWO"]["worst"] < 0.2  # measured 0.019; the start is ~1e3
