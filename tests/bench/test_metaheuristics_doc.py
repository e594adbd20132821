"""benchmarks/_metaheuristics_doc.py on a tiny sweep: the tables count only the episodes
every planner has, and the page says how many of the planned ones are in."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from wolfnav.bench import sweep

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"
PLANNERS = ("mgwo", "gwo", "mealpy:OriginalWOA")


def overall_rows(doc: str) -> dict[str, list[str]]:
    lines = doc.split("<!-- sweep:begin -->", 1)[1].splitlines()
    header = next(i for i, line in enumerate(lines) if line.startswith("| planner | episodes"))
    rows = {}
    for line in lines[header + 2 :]:
        if not line.startswith("|"):
            break
        cells = [c.strip() for c in line.strip("|").split("|")]
        rows[cells[0].split(" ")[0].strip("`*")] = cells
    return rows


def test_an_interrupted_sweep_counts_whole_episodes(tiny, tmp_path, monkeypatch) -> None:
    pytest.importorskip("mealpy", reason="needs the metaheuristics extra")
    monkeypatch.syspath_prepend(str(BENCHMARKS))
    from _metaheuristics_doc import write_doc

    out = tmp_path / "out"
    sweep([tiny], list(PLANNERS), 2, out=out, figures=False, progress=False)
    lines = (out / "results.jsonl").read_text().splitlines()
    kept = [
        line
        for line in lines
        if not (json.loads(line)["planner"] == "gwo" and json.loads(line)["seed"] == 1)
    ]
    (out / "results.jsonl").write_text("\n".join(kept) + "\n")  # as if gwo's seed 1 never ran
    doc = tmp_path / "metaheuristics.md"
    doc.write_text("# page\n\nhand-written text\n\n<!-- sweep:begin -->\n<!-- sweep:end -->\n")
    write_doc(doc, out, scenarios=["tiny"], planners=PLANNERS, seeds=2, reference="mgwo")
    text = doc.read_text()
    assert text.startswith("# page\n\nhand-written text")
    assert "**1 of the 2 planned episodes per planner (1 maps x 2 seeds) are in**" in text
    assert "tiny: 1 (0)" in text
    rows = overall_rows(text)
    assert set(rows) == set(PLANNERS)
    assert all(cells[1] == "1" for cells in rows.values())  # seed 0 only, for everyone
    assert rows["mgwo"][5] == "1 (reference)"
    assert rows["mealpy:OriginalWOA"][8] != "n/a"  # its time per step
