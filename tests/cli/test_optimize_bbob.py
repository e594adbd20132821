"""``wolfnav optimize --suite bbob``: the COCO glue on tiny experiments (1-2 functions,
d = 2, one instance), its budget rule, its seeds, its one-line errors and the missing extra.

The tests that run COCO skip when coco-experiment is not installed (the ``coco`` extra);
the argument checks and the missing-extra message need neither package.
"""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

import pytest

from wolfnav.bench import coco
from wolfnav.cli.main import main
from wolfnav.optim import make

# A tiny experiment, given first so that a test's own options override it: a test that
# should fail early never starts the whole suite.
TINY = ("--functions", "1", "--dims", "2", "--instances", "1", "--budget", "30", "--agents", "5")


def _cli(tmp_path: Path, *extra: str, out: str = "out") -> list[str]:
    return ["optimize", "--suite", "bbob", "--out", str(tmp_path / out), *TINY, *extra]


def _error(capsys: pytest.CaptureFixture[str], argv: list[str]) -> str:
    try:
        status = main(argv)
    except SystemExit as exc:  # argparse's own errors (one line: cli.main.OneLineParser)
        status = exc.code
    assert status == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    return err


@pytest.mark.parametrize(
    ("extra", "needle"),
    [
        (("--dims", "7"), "bbob has dimensions 2,3,5,10,20,40, got 7"),
        (("--dims", "2-x"), "--dims must be numbers and ranges"),
        (("--instances", "0-3"), "--instances must lie in 1-15"),
        (("--functions", "25"), "--functions must lie in 1-24"),
        (("--budget", "10", "--agents", "30"), "--budget 10 gives 20 evaluations at d=2"),
        (("--runs", "0"), "--budget and --runs must be >= 1"),
        (("--agents", "2", "--optimizers", "pso,gwo"), "--agents must be >= 3 for gwo, got 2"),
        (("--optimizers", "gwoo"), "unknown optimizer 'gwoo'"),
        (("--function", "sphere"), "--function is an option of the built-in functions"),
        (("--suite", "cec"), "invalid choice: 'cec'"),
    ],
)
def test_bad_arguments_give_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], extra: tuple[str, ...], needle: str
) -> None:
    assert needle in _error(capsys, _cli(tmp_path, *extra))
    assert not (tmp_path / "out").exists()


def test_suite_options_need_the_suite(capsys: pytest.CaptureFixture[str]) -> None:
    assert "--budget needs --suite bbob" in _error(capsys, ["optimize", "--budget", "100"])
    assert "--suite bbob needs --out DIR" in _error(capsys, ["optimize", "--suite", "bbob"])


def test_missing_extra_is_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(sys.modules, "cocoex", None)  # import cocoex raises ImportError
    err = _error(capsys, _cli(tmp_path))
    assert err == (
        "wolfnav: error: --suite bbob needs coco-experiment: pip install 'wolfnav[coco]'\n"
    )


def test_budget_rule_never_exceeds_the_budget() -> None:
    exp = coco.Experiment(("gwo",), (1,), (2, 20), (1,), budget=1000, agents=30, out=Path("x"))
    assert exp.iterations(2) == 65 and 30 * (65 + 1) == 1980 <= 2000
    runs = coco.Experiment(
        ("gwo",), (1,), (2,), (1,), budget=1000, agents=30, out=Path("x"), runs=3
    )
    assert runs.iterations(2) == 21 and 3 * 30 * 22 == 1980


cocoex = pytest.importorskip("cocoex")


def _problem(function: int, dim: int = 2) -> object:
    suite = cocoex.Suite(
        "bbob", "", f"dimensions:{dim} function_indices:{function} instance_indices:1"
    )
    return next(iter(suite))


class _Observer:
    """Counts the restarts ``solve`` signals."""

    restarts = 0

    def signal_restart(self, problem: object) -> None:
        self.restarts += 1


@pytest.mark.parametrize("runs", [1, 3])
def test_solve_spends_the_budget_on_an_unsolved_problem(runs: int) -> None:
    """f24 (Lunacek bi-Rastrigin) is not solved in 20·d evaluations: every run is made, and
    they use all the evaluations the rule gives, never more than budget·d."""
    exp = coco.Experiment(
        ("mgwo",), (24,), (2,), (1,), budget=60, agents=5, out=Path("x"), runs=runs
    )
    problem, observer = _problem(24), _Observer()
    coco.solve(problem, make("mgwo"), exp, observer)
    assert not problem.final_target_hit
    assert problem.evaluations == runs * 5 * (exp.iterations(2) + 1) <= 60 * 2
    assert observer.restarts == runs - 1


def test_solve_stops_at_the_final_target() -> None:
    """On the sphere (f1) with a large budget the run stops at the evaluation that hits
    f − f_opt < 1e-8, well inside the budget, and no restart follows."""
    exp = coco.Experiment(("pso",), (1,), (2,), (1,), budget=5000, agents=10, out=Path("x"), runs=2)
    problem, observer = _problem(1), _Observer()
    coco.solve(problem, make("pso"), exp, observer)
    assert problem.final_target_hit
    assert problem.evaluations < 10 * (exp.iterations(2) + 1)
    assert observer.restarts == 0


def _info(folder: Path) -> str:
    return "\n".join(p.read_text() for p in sorted(folder.rglob("*.info")))


def test_tiny_run_writes_coco_data_that_cocopp_reads(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["--optimizers", "gwo,mgwo", "--functions", "1,15", "--dims", "2", "--instances", "1"]
    assert main([*_cli(tmp_path, *argv, "--budget", "50", "--agents", "10")]) == 0
    out = tmp_path / "out"
    for name in ("gwo", "mgwo"):
        folder = out / "data" / name
        assert "algId = '" + name + "'" in _info(folder)
        assert sorted(p.name for p in folder.glob("data_f*/*.dat")) == [
            "bbobexp_f15_DIM2.dat",
            "bbobexp_f1_DIM2.dat",
        ]
        # "instance:evaluations|precision": within budget·d = 100 evaluations
        evals = [int(e) for e in re.findall(r"\b\d+:(\d+)\|", _info(folder))]
        assert evals and max(evals) <= 100
    text = capsys.readouterr().out
    assert "| 2 | gwo |" in text and "| 2 | mgwo |" in text
    doc = json.loads((out / "summary.json").read_text())
    fractions = doc["solved_fraction"]
    for name in ("gwo", "mgwo"):
        row = fractions[name]["2"]
        assert set(row) == {"all", "separ", "multi"}
        assert 0.0 <= row["multi"] <= row["all"] <= row["separ"] <= 1.0
        assert row["all"] == pytest.approx((row["separ"] + row["multi"]) / 2)
    paired = doc["paired"]["mgwo"]["2"]
    assert paired["vs"] == "gwo" and paired["problems"] == 2
    assert paired["more"] + paired["fewer"] <= 2
    # Same command, same data: a second run into another folder writes identical files.
    assert main([*_cli(tmp_path, *argv, "--budget", "50", "--agents", "10", out="again")]) == 0
    for name in ("gwo", "mgwo"):
        first = sorted((out / "data" / name).rglob("*.dat"))
        second = sorted((tmp_path / "again" / "data" / name).rglob("*.dat"))
        assert [p.read_text() for p in first] == [p.read_text() for p in second]
    # The folders exist now: COCO would write beside them, so the command refuses.
    assert "exists" in _error(capsys, _cli(tmp_path, *argv, "--budget", "50"))


def test_postprocess_writes_the_ecdfs(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["--optimizers", "gwo,pso", "--functions", "1", "--dims", "2", "--instances", "1"]
    assert main([*_cli(tmp_path, *argv, "--budget", "30", "--agents", "5", "--postprocess")]) == 0
    ecdf = tmp_path / "out" / "ecdf"
    assert sorted(p.name for p in ecdf.iterdir()) == ["ecdf_02D_all.png", "ecdf_02D_separ.png"]
    assert (ecdf / "ecdf_02D_all.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "cocopp: 2 ECDF figures" in capsys.readouterr().out


def test_ctrl_c_says_what_was_kept(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    solved: list[str] = []
    real = coco.solve

    def solve_then_stop(problem, opt, exp, observer) -> None:
        if solved:
            raise KeyboardInterrupt
        real(problem, opt, exp, observer)
        solved.append(problem.id)

    monkeypatch.setattr(coco, "solve", solve_then_stop)
    argv = ["--optimizers", "gwo", "--functions", "1,2", "--dims", "2", "--instances", "1"]
    assert main(_cli(tmp_path, *argv, "--budget", "30", "--agents", "5")) == 130
    err = capsys.readouterr().err
    assert err.startswith("wolfnav: interrupted; 1 of 2 problems finished") and err.count("\n") == 1
    assert "bbobexp_f1_DIM2.dat" in [p.name for p in (tmp_path / "out").rglob("*.dat")]
