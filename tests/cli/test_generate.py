"""``wolfnav generate``: files, index, the oracle's verdict, determinism, one-line errors."""

from __future__ import annotations

import csv
import math

import pytest
from world.small_worlds import SMALL

from wolfnav.bench.config import resolve_scenarios
from wolfnav.cli.generate import unreachable_indices, verify
from wolfnav.cli.main import main
from wolfnav.world import load_scenario
from wolfnav.world.generate import FAMILIES, generate


def _index(folder):
    with (folder / "index.csv").open(encoding="utf-8") as f:
        return list(csv.DictReader(f))


def test_generate_writes_files_index_and_honours_the_unreachable_share(tmp_path, capsys):
    out = tmp_path / "traps"
    argv = ["generate", "traps", "--count", "5", "--seed", "3", "--out", str(out)]
    argv += ["--unreachable", "0.4", "--option", "size=30"]
    assert main(argv) == 0
    rows = _index(out)
    assert len(rows) == 5
    assert [r["seed"] for r in rows] == ["3", "4", "5", "6", "7"]
    blocked = [r for r in rows if r["construction"] == "unreachable"]
    assert len(blocked) == 2
    assert all(r["verified"] == "True" for r in rows)
    for r in rows:
        text = (out / r["file"]).read_text(encoding="utf-8")
        scenario = load_scenario(out / r["file"])
        assert scenario.name == r["name"]
        if r["construction"] == "unreachable":
            assert r["oracle_length"] == "no path" and r["blocker"]
            assert "oracle: no path" in text and "unreachable by construction" in text
        else:
            length = float(r["oracle_length"])
            assert length >= float(r["straight"]) - 1e-6
            assert f"oracle length: {length:.3f} m" in text
            # What an episode on this file reports as its optimum: less the goal tolerance.
            expect = length - scenario.goal.tolerance
            assert float(r["optimal_length"]) == pytest.approx(expect, abs=1e-3)
    assert "wrote 5 scenarios" in capsys.readouterr().out
    # wolfnav bench --scenarios DIR reads the folder (index.csv is not a scenario).
    assert sorted(s.name for s in resolve_scenarios(str(out))) == sorted(r["name"] for r in rows)


def test_same_seed_same_files(tmp_path):
    for name in ("a", "b"):
        argv = [
            "generate",
            "offices",
            "--count",
            "2",
            "--seed",
            "11",
            "--out",
            str(tmp_path / name),
        ]
        assert main([*argv, "--unreachable", "0.5", "--option", "size=25"]) == 0
    for file in sorted(p.name for p in (tmp_path / "a").iterdir()):
        assert (tmp_path / "a" / file).read_bytes() == (tmp_path / "b" / file).read_bytes()


def test_unreachable_share_is_exact_and_drawn_from_the_seed():
    assert len(unreachable_indices(10, 0.2, 0)) == 2
    assert len(unreachable_indices(7, 1.0, 0)) == 7
    assert unreachable_indices(10, 0.0, 0) == set()
    assert unreachable_indices(10, 0.5, 1) == unreachable_indices(10, 0.5, 1)
    assert {frozenset(unreachable_indices(10, 0.3, s)) for s in range(6)} != {frozenset()}


@pytest.mark.parametrize("family", FAMILIES)
@pytest.mark.parametrize("seed", [0, 1])
def test_the_oracle_confirms_every_unreachable_construction(family, seed):
    world = generate(family, seed, unreachable=True, **SMALL[family])
    length, ok, points, _ = verify(world)
    assert not world.reachable and world.blocker
    assert ok and math.isinf(length) and points.shape == (0, 2)


@pytest.mark.parametrize("family", FAMILIES)
def test_the_oracle_finds_a_path_in_reachable_worlds(family):
    # Seed 0 only: the oracle on circles (256-gons) takes seconds per world, see
    # docs/generated-worlds.md.
    world = generate(family, 0, **SMALL[family])
    length, ok, points, _ = verify(world)
    assert ok and math.isfinite(length)
    assert length <= world.metrics["raster_length"] + 1e-6
    assert points.shape[0] >= 2


def test_preview_draws_a_png(tmp_path):
    png = tmp_path / "g.png"
    argv = ["generate", "mazes", "--count", "2", "--out", str(tmp_path / "m"), "--option"]
    assert main([*argv, "size=18", "--preview", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["mazs"], "unknown world family 'mazs'"),
        (["mazes", "--option", "sise=20"], "did you mean 'size'"),
        (["mazes", "--option", "size"], "expected KEY=VALUE"),
        (["mazes", "--option", "loops=2"], "loops: expected a value in"),
        (["mazes", "--unreachable", "1.5"], "--unreachable"),
        (["mazes", "--count", "0"], "--count"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, extra, message):
    out = tmp_path / "x"
    assert main(["generate", *extra, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_bad_preview_path_fails_before_anything_is_written(tmp_path, capsys):
    out = tmp_path / "x"
    png = tmp_path / "missing" / "g.png"
    assert main(["generate", "mazes", "--out", str(out), "--preview", str(png)]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert not out.exists()
