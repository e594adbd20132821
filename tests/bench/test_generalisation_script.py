"""benchmarks/generalisation.py end to end on a tiny sweep: the document's outcome table
has one row per family and planner, its counts are those of the records, and
``--summarize-only`` rebuilds the same page with the scenario files gone (the worst
episodes' worlds rebuilt from their seeds)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from wolfnav.bench import load_results, spl

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"
FAMILIES = ("forest", "offices")


def table_rows(doc: str) -> dict[tuple[str, str], dict[str, str]]:
    """The outcome table's rows by (family, planner), bold markers dropped."""
    lines = doc.split("## Outcomes per family and planner", 1)[1].splitlines()
    header = next(line for line in lines if line.startswith("| family | planner"))
    names = [c.strip() for c in header.strip("|").split("|")]
    rows = {}
    for line in lines[lines.index(header) + 2 :]:
        if not line.startswith("|"):
            break
        cells = [c.strip().strip("*") for c in line.strip("|").split("|")]
        row = dict(zip(names, cells, strict=True))
        rows[(row["family"], row["planner"])] = row
    return rows


@pytest.fixture
def script(monkeypatch):
    monkeypatch.syspath_prepend(str(BENCHMARKS))
    import generalisation

    return generalisation


def test_generalisation_doc_matches_the_records(script, tmp_path, capsys):
    results, doc = tmp_path / "res", tmp_path / "doc.md"
    argv = [
        "--families", ",".join(FAMILIES), "--count", "2", "--unreachable", "0.5",
        "--option", "size=16", "--planners", "mgwo", "--seeds", "0-0", "--workers", "1",
        "--results", str(results), "--doc", str(doc), "--no-progress",
    ]  # fmt: skip
    assert script.main(argv) == 0
    text = doc.read_text()
    rows = table_rows(text)
    assert set(rows) == {("forest", "mgwo"), ("offices", "mgwo"), ("all", "mgwo")}

    records = load_results(results)
    assert len(records) == 4
    solvable = {}
    for family in FAMILIES:
        spec = json.loads((results / "worlds" / family / "generation.json").read_text())
        index = (results / "worlds" / family / "index.csv").read_text().splitlines()[1:]
        built = {line.split(",")[1]: line.split(",")[4] for line in index}
        for name, digest in spec["scenario_hash"].items():
            solvable[digest] = built[name] == "reachable"
    for family in (*FAMILIES, "all"):
        mine = [r for r in records if family == "all" or r["scenario"].startswith(family)]
        good = [r for r in mine if solvable[r["scenario_hash"]]]
        bad = [r for r in mine if not solvable[r["scenario_hash"]]]
        reached = sum(r["status"] == "reached" for r in good)
        proved = sum(r["status"] == "unreachable" for r in bad)
        row = rows[(family, "mgwo")]
        assert row["episodes"] == str(len(mine))
        assert row["reached (solvable)"] == f"{reached}/{len(good)}"
        assert row["`unreachable` (unsolvable)"] == f"{proved}/{len(bad)}"
        value = spl(good)[0]
        assert row["SPL"] == ("n/a" if value is None else f"{value:.3f}")
        assert row["dithering"] == "n/a" or float(row["dithering"]) >= 0
    for family in FAMILIES:
        figure = results / "figures" / f"worst-{family}.png"
        assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert f"figures/worst-{family}.png" in text
    assert re.search(r"--count 2 --world-seed 1000 --unreachable 0.5", text)

    for path in (results / "worlds").glob("*/*.yaml"):
        path.unlink()
    for path in (results / "figures").glob("*.png"):
        path.unlink()
    assert script.main([*argv, "--summarize-only"]) == 0
    assert doc.read_text() == text
    assert all((results / "figures" / f"worst-{f}.png").is_file() for f in FAMILIES)
    capsys.readouterr()
