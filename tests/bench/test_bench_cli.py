"""``wolfnav bench``: output, resuming, --summarize-only, one-line errors."""

from __future__ import annotations

import pytest

from wolfnav.cli.main import main


def bench(tiny_yaml, out, *extra):
    return main(
        [
            "bench",
            "--scenarios",
            str(tiny_yaml),
            "--planners",
            "mgwo,apso",
            "--seeds",
            "0-1",
            "--max-steps",
            "20",
            "--out",
            str(out),
            "--no-progress",
            *extra,
        ]
    )


def test_bench_runs_then_resumes(tiny_yaml, tmp_path, capsys):
    out = tmp_path / "out"
    assert bench(tiny_yaml, out, "--no-figures") == 0
    assert "4 episodes: 4 run now (0 errors), 0 already done" in capsys.readouterr().out
    assert bench(tiny_yaml, out, "--no-figures", "--param", "n_agents=4") == 0
    assert "4 run now" in capsys.readouterr().out
    assert bench(tiny_yaml, out) == 0
    text = capsys.readouterr().out
    assert "0 run now (0 errors), 4 already done" in text
    assert (out / "figures" / "tiny_max_steps_20-paths.png").is_file()
    assert (out / "figures" / "tiny_n_agents_4_max_steps_20-length-ratio.png").is_file()
    assert len((out / "results.jsonl").read_text().splitlines()) == 8


def test_summarize_only(tiny_yaml, tmp_path, capsys):
    out = tmp_path / "out"
    assert bench(tiny_yaml, out, "--no-figures") == 0
    (out / "summary.md").unlink()
    capsys.readouterr()
    assert main(["bench", "--summarize-only", "--out", str(out), "--no-figures"]) == 0
    assert "summarised 4 episodes" in capsys.readouterr().out
    assert "## tiny (max_steps 20)" in (out / "summary.md").read_text()


def test_errors_are_one_line_with_the_valid_names(tiny_yaml, tmp_path, capsys):
    out = str(tmp_path / "out")
    assert main(["bench", "--planners", "dwaa", "--out", out]) == 2
    err = capsys.readouterr().err
    assert err.startswith("wolfnav: error: unknown planner 'dwaa'") and "mgwo" in err
    assert err.count("\n") == 1
    assert main(["bench", "--scenarios", "paper-map0", "--out", out]) == 2
    assert "paper-map1-free" in capsys.readouterr().err
    assert main(["bench", "--seeds", "4-1", "--out", out]) == 2
    assert "seeds" in capsys.readouterr().err
    assert main(["bench", "--summarize-only", "--out", str(tmp_path / "none")]) == 2
    assert "no results file" in capsys.readouterr().err


def test_bench_runs_movingai_rows(tmp_path, capsys):
    (tmp_path / "tiny.map").write_text("type octile\nheight 3\nwidth 5\nmap\n.....\n.@@@.\n.....\n")
    scen = tmp_path / "tiny.scen"
    scen.write_text(
        "version 1\n"
        "0\ttiny.map\t5\t3\t0\t0\t1\t0\t1.00000000\n"
        "1\ttiny.map\t5\t3\t0\t0\t4\t0\t4.00000000\n"
        "2\ttiny.map\t5\t3\t0\t1\t4\t1\t4.82842712\n"
    )
    out = tmp_path / "out"
    argv = ["bench", "--scen", str(scen), "--rows", "2", "--planners", "dstar-lite"]
    argv += ["--seeds", "1", "--out", str(out), "--no-progress", "--no-figures"]
    assert main(argv) == 0
    assert "2 episodes: 2 run now (0 errors)" in capsys.readouterr().out
    records = (out / "results.jsonl").read_text().splitlines()
    assert len(records) == 2 and all('"scen_optimal_length"' in r for r in records)
    assert main(argv) == 0
    assert "0 run now (0 errors), 2 already done" in capsys.readouterr().out


def test_bench_rows_without_scen_is_a_one_line_error(tmp_path, capsys):
    assert main(["bench", "--rows", "3", "--out", str(tmp_path)]) == 2
    assert "add --scen" in capsys.readouterr().err


def test_episodes_that_raise_are_recorded_and_exit_1(tiny_yaml, tmp_path, capsys):
    """A cell far too small for the arena fails in every episode's reset: the sweep records
    each error and goes on, and the exit status says that not every episode ran."""
    out = tmp_path / "out"
    assert bench(tiny_yaml, out, "--no-figures", "--param", "cell_size=0.0001") == 1
    captured = capsys.readouterr()
    assert "4 run now (4 errors)" in captured.out
    assert "4 episodes raised an error" in captured.err and "--retry-errors" in captured.err
    assert (out / "results.jsonl").read_text().count('"status": "error"') == 4


def test_too_many_seeds_is_refused_at_once(tiny_yaml, tmp_path, capsys):
    assert (
        main(
            [
                "bench",
                "--scenarios",
                str(tiny_yaml),
                "--seeds",
                "100000000",
                "--out",
                str(tmp_path / "out"),
            ]
        )
        == 2
    )
    assert "at most 100000 seeds" in capsys.readouterr().err


def test_too_many_episodes_is_refused_at_once(tmp_path, capsys):
    argv = ["bench", "--planners", "all", "--seeds", "20000", "--out", str(tmp_path / "out")]
    assert main(argv) == 2
    assert "more than the 1000000 allowed" in capsys.readouterr().err


def _tiny_scen(folder):
    """A 10 x 10 MovingAI map with a wall, and a .scen of 12 rows beside it."""
    rows = ["." * 10] * 4 + ["..@@@@@@.."] + ["." * 10] * 5
    (folder / "box.map").write_text("type octile\nheight 10\nwidth 10\nmap\n" + "\n".join(rows))
    lines = ["version 1"]
    for k in range(12):
        sx, gy = k % 8 + 1, 8
        lines.append(f"{k % 3}\tbox.map\t10\t10\t{sx}\t1\t{9 - sx}\t{gy}\t{10.0 + k:.8f}")
    scen = folder / "box.map.scen"
    scen.write_text("\n".join(lines) + "\n")
    return scen


@pytest.mark.slow  # a .scen sweep with every figure: about 15 s
def test_scen_sweep_aggregates_per_map_and_draws_row_figures_on_request(tmp_path, capsys):
    scen = _tiny_scen(tmp_path)
    out = tmp_path / "out"
    args = ["bench", "--scen", str(scen), "--planners", "dstar-lite", "--seeds", "1"]
    assert main([*args, "--out", str(out)]) == 0
    text = (out / "summary.md").read_text()
    assert "## box: 12 .scen rows" in text and "## box-row" not in text
    per_row = text[text.index("### box: per row") :].split("\n## ")[0]
    numbers = [int(line.split("|")[1]) for line in per_row.splitlines()[4:] if line.startswith("|")]
    assert numbers == sorted(numbers) == list(range(12))
    assert (out / "maps.csv").is_file()
    figures = sorted(p.name for p in (out / "figures").glob("*.png"))
    assert figures == ["box-length-ratio.png"]
    assert "figures" in capsys.readouterr().err
    assert main([*args, "--out", str(out), "--row-figures"]) == 0
    paths = sorted((out / "figures").glob("box-row*-paths.png"))
    assert len(paths) == 12 and len(list((out / "figures").glob("box-row*-length-ratio.png"))) == 12


def test_bench_help_documents_row_figures(capsys):
    with pytest.raises(SystemExit):
        main(["bench", "--help"])
    assert "--row-figures" in capsys.readouterr().out
