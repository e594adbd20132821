"""The rows of a .scen sweep: aggregated per map, in numeric row order, figures per map."""

from __future__ import annotations

import pytest
from bench.test_bench_summary import rec, write
from viz.text_layout import text_problems

from wolfnav.bench import build_summary, summarize
from wolfnav.bench.figures import length_ratio_figure, length_ratio_figures
from wolfnav.bench.stats import group_records, natural_key

ROWS = (117, 87, 5)


def row_records():
    """Rows 117, 87 and 5 of map ``maze``, mgwo and dstar-lite, seeds 0 and 1, and one
    ordinary scenario."""
    out = []
    for row in ROWS:
        for seed in (0, 1):
            common = {"scenario": f"maze-row{row}", "scenario_hash": f"hash{row}"}
            out.append(rec("mgwo", seed, length=10.0 + row / 100, **common))
            out.append(rec("dstar-lite", seed, length=11.0 + row / 100, **common))
    out[0] = rec(
        "mgwo",
        0,
        status="collision",
        collisions=1,
        length=3.0,
        **{"scenario": "maze-row117", "scenario_hash": "hash117"},
    )
    out.append(rec("mgwo", 0, scenario="open"))
    return out


def test_natural_order():
    names = ["maze-row117", "maze-row87", "maze-row5", "maze-row10"]
    assert sorted(names, key=natural_key) == [
        "maze-row5",
        "maze-row10",
        "maze-row87",
        "maze-row117",
    ]
    settings = [s.scenario for s in group_records(row_records())]
    assert settings == ["maze-row5", "maze-row87", "maze-row117", "open"]


def test_map_aggregate_pools_the_rows():
    summary = build_summary(row_records())
    assert [(m["map"], m["planner"], m["rows"], m["n"]) for m in summary.maps] == [
        ("maze", "mgwo", 3, 6),
        ("maze", "dstar-lite", 3, 6),
    ]
    mgwo = summary.maps[0]
    assert mgwo["success_rate"] == pytest.approx(5 / 6)
    assert mgwo["collision_rate"] == pytest.approx(1 / 6)
    # row 117 seed 0 collided (0); the others reached, l = 10, p = 10 + row / 100
    assert mgwo["spl"] == pytest.approx((10 / 11.17 + 2 * 10 / 10.87 + 2 * 10 / 10.05) / 6)
    assert summary.maps[1]["length_ratio_mean"] == pytest.approx(
        sum(11.0 + r / 100 for r in ROWS) / 3 / 10.0
    )


def test_markdown_shows_the_map_first_then_rows_in_numeric_order():
    text = build_summary(row_records()).markdown
    assert "## maze: 3 .scen rows" in text
    assert "## maze-row" not in text  # no section per row
    per_row = text[text.index("### maze: per row") :]
    lines = [line for line in per_row.splitlines() if line.startswith("| ")][1:]
    order = [int(line.split("|")[1]) for line in lines if line.split("|")[1].strip().isdigit()]
    assert order == [5, 5, 87, 87, 117, 117]
    assert "## open" in text


def test_table3_pools_the_rows_of_a_map():
    summary = build_summary(row_records())
    (pooled,) = [e for e in summary.enhancement if e["scenario"] == "maze"]
    assert (pooled["rows"], pooled["pairs"]) == (3, 5)  # the collision leaves out one pair
    assert pooled["rate_pct"] > 0 and pooled["mgwo_shorter"] == 5
    assert "| maze | dstar-lite | 5 |" in summary.markdown


def test_maps_csv_and_one_figure_per_map(tmp_path, capsys):
    write(tmp_path, row_records())
    summary = summarize(tmp_path, figures=True, progress=True)
    assert (tmp_path / "maps.csv").read_text().splitlines()[0].startswith("map,params,max_steps")
    names = sorted(p.name for p in summary.figures)
    assert names == ["maze-length-ratio.png", "open-length-ratio.png"]
    assert "figures" in capsys.readouterr().err
    rows = length_ratio_figures(row_records(), tmp_path / "all", row_figures=True)
    assert [p.name for p in rows][1:4] == [
        "maze-row5-length-ratio.png",
        "maze-row87-length-ratio.png",
        "maze-row117-length-ratio.png",
    ]


def _ratio_cells(ratios):
    return {
        p: [rec(p, s, length=10.0 * r) for s, r in enumerate(values)]
        for p, values in ratios.items()
    }


def test_length_ratio_figure_points_below_five_boxes_from_five():
    from matplotlib.patches import PathPatch

    cells = _ratio_cells({"mgwo": [1.1], "apso": [1.0 + k / 50 for k in range(6)]})
    fig = length_ratio_figure("maze", cells)
    ax = fig.axes[0]
    boxes = [a for a in ax.patches if isinstance(a, PathPatch)]
    assert len(boxes) == 1  # apso's six; mgwo's one episode is a point, not a flat box
    points = [len(c.get_offsets()) for c in ax.collections]
    assert points == [1, 6]


def test_length_ratio_figure_has_no_offset_and_keeps_a_long_title_inside():
    """Ratios that all round to 1.000x once drew a '+1' offset over the title."""
    cells = _ratio_cells({"mgwo": [1.00047] * 2, "apso": [1.00046] * 2, "wdo": [1.00047] * 2})
    label = "paper-map1-free @0123abcd [n_agents=20, max_iter=40, w=0.5] (max_steps 5000)"
    fig = length_ratio_figure(label, cells)
    assert text_problems(fig) == []
    assert fig.axes[0].yaxis.get_offset_text().get_text() == ""


def test_a_single_episode_sits_on_its_tick():
    fig = length_ratio_figure("maze", _ratio_cells({"mgwo": [1.2], "apso": [1.1]}))
    xs = [float(c.get_offsets()[0][0]) for c in fig.axes[0].collections]
    assert xs == [1.0, 2.0]
