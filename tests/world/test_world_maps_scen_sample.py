"""MovingAI problems as scenario lists: rows spread across buckets, maps found, errors."""

from __future__ import annotations

import pytest

from wolfnav.errors import ParameterError, ScenarioError
from wolfnav.world.maps.scenarios import sample_scen_rows, scen_scenarios

MAP = """type octile
height 4
width 6
map
......
.@@@..
......
......
"""


def scen_text(rows: list[tuple[int, int, int, int, int, float]]) -> str:
    lines = ["version 1"]
    for bucket, sx, sy, gx, gy, length in rows:
        lines.append(f"{bucket}\ttiny.map\t6\t4\t{sx}\t{sy}\t{gx}\t{gy}\t{length:.8f}")
    return "\n".join(lines) + "\n"


ROWS = [
    (0, 0, 0, 1, 0, 1.0),
    (0, 0, 0, 0, 1, 1.0),
    (1, 0, 0, 4, 0, 4.0),
    (1, 0, 2, 5, 2, 5.0),
    (2, 0, 0, 5, 3, 6.41421356),
    (2, 5, 3, 0, 0, 6.41421356),
]


def test_rows_spread_from_easiest_to_hardest_bucket():
    buckets = [k // 10 for k in range(100)]  # ten buckets of ten rows
    rows = sample_scen_rows(buckets, 5, seed=3)
    assert len(rows) == 5 and rows == sorted(rows)
    assert [buckets[r] for r in rows] == [0, 2, 4, 7, 9]


def test_more_rows_than_buckets_repeat_buckets_without_repeating_rows():
    buckets = [0] * 5 + [1] * 5
    rows = sample_scen_rows(buckets, 6, seed=0)
    assert len(set(rows)) == 6
    assert sorted(buckets[r] for r in rows) == [0, 0, 0, 1, 1, 1]


def test_sample_is_deterministic_and_depends_on_the_seed():
    buckets = [k // 10 for k in range(100)]
    assert sample_scen_rows(buckets, 4, seed=1) == sample_scen_rows(buckets, 4, seed=1)
    draws = {tuple(sample_scen_rows(buckets, 4, seed=s)) for s in range(10)}
    assert len(draws) > 1


def test_all_rows_when_asking_for_as_many_or_more():
    assert sample_scen_rows([3, 1, 2], 3) == [0, 1, 2]
    assert sample_scen_rows([3, 1, 2], 10) == [0, 1, 2]


@pytest.mark.parametrize("bad", [0, -2, 1.5, True])
def test_row_count_must_be_a_positive_integer(bad):
    with pytest.raises(ParameterError, match="rows"):
        sample_scen_rows([0, 1], bad)


def test_scen_scenarios_find_the_map_in_the_folder_above(tmp_path):
    (tmp_path / "tiny.map").write_text(MAP)
    (tmp_path / "scen").mkdir()
    scen = tmp_path / "scen" / "tiny.scen"
    scen.write_text(scen_text(ROWS))
    scenarios = scen_scenarios(scen, 3)
    rows = [s.scen.row for s in scenarios]
    assert [s.name for s in scenarios] == [f"tiny-row{k}" for k in rows]
    assert sorted(ROWS[k][0] for k in rows) == [0, 1, 2]  # one row of each bucket
    for s in scenarios:
        assert s.scen is not None and s.scen.file == str(scen.resolve())
        assert s.scen.optimal_length == ROWS[s.scen.row][5]
    assert len(scen_scenarios(scen)) == len(ROWS)


def test_scen_scenarios_without_the_map_say_to_pass_it(tmp_path):
    scen = tmp_path / "tiny.scen"
    scen.write_text(scen_text(ROWS))
    with pytest.raises(ScenarioError, match="--map"):
        scen_scenarios(scen, 2)
    other = tmp_path / "elsewhere"
    other.mkdir()
    (other / "tiny.map").write_text(MAP)
    assert len(scen_scenarios(scen, 2, map_path=other / "tiny.map")) == 2


def test_a_scen_file_without_problems_is_an_error(tmp_path):
    scen = tmp_path / "empty.scen"
    scen.write_text("version 1\n")
    with pytest.raises(ScenarioError, match="no problems"):
        scen_scenarios(scen, 2)
