"""``wolfnav run`` on real maps: a ROS map.yaml and a MovingAI .map with a .scen row."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from wolfnav.cli.main import main
from wolfnav.sim.metrics import STATUSES
from wolfnav.world.maps import read_movingai_scen

SHARED = Path(__file__).resolve().parents[2].parent / "shared" / "data"
MAPF = SHARED / "movingai" / "mapf"
MAZE = str(MAPF / "maze-32-32-2.map")
MAZE_SCEN = str(MAPF / "scen-random" / "maze-32-32-2-random-1.scen")
ROOM_SCEN = str(MAPF / "scen-random" / "room-32-32-4-random-1.scen")
ROS = str(SHARED / "ros_map" / "room-32-32-4.yaml")
pytestmark = pytest.mark.skipif(not MAPF.is_dir(), reason=f"the shared data {SHARED} is absent")


def test_movingai_scen_row_json(capsys):
    code = main(["run", MAZE, "--scen", MAZE_SCEN, "--row", "3", "--max-steps", "150", "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code in (0, 1)
    assert data["status"] in STATUSES
    assert data["scenario"] == "maze-32-32-2-row3"
    row = read_movingai_scen(MAZE_SCEN)[3]
    assert data["scen_optimal_length"] == pytest.approx(row.optimal_length)
    # The continuous optimum (minus the goal tolerance) never exceeds the octile one.
    assert data["optimal_length"] <= row.optimal_length


def test_ros_map_json(capsys):
    argv = ["run", ROS, "--start", "0.375,0.375", "--goal", "1.875,0.375", "--json"]
    code = main([*argv, "--max-steps", "150", "--radius", "0.05", "--sensor-range", "1.5"])
    data = json.loads(capsys.readouterr().out)
    assert code in (0, 1)
    assert data["status"] in STATUSES
    assert "scen_optimal_length" not in data
    assert data["optimal_length"] == pytest.approx(1.5 - 0.125)


def test_movingai_cells_summary(capsys):
    code = main(["run", MAZE, "--start", "1,2", "--goal", "1,6", "--max-steps", "100"])
    out = capsys.readouterr().out
    assert code in (0, 1)
    assert "maze-32-32-2" in out and "status" in out


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        ([ROS, "--start", "0.375,0.375"], "goal missing"),
        ([ROS], "start and goal missing"),
        ([MAZE], "--scen FILE.scen --row K"),
        ([MAZE, "--scen", MAZE_SCEN, "--row", "333"], "valid rows 0..332"),
        ([MAZE, "--scen", MAZE_SCEN], "--row K is required"),
        ([MAZE, "--scen", ROOM_SCEN, "--row", "0"], "the row is for map 'room-32-32-4.map'"),
        ([MAZE, "--row", "2"], "--row needs --scen"),
        ([MAZE, "--start", "0,0", "--goal", "5,5"], "inside occupied cell"),
        ([ROS, "--start", "0.375,0.375", "--goal", "3.1,0.6"], "goal.position"),
        ([ROS, "--start", "9,9", "--goal", "1,1"], "robot.start"),
        ([MAZE, "--start", "1.5,2", "--goal", "1,6"], "integers"),
        ([MAZE, "--start", "1,2,3", "--goal", "1,6"], "--start expects X,Y"),
        ([MAZE, "--scen", "/no/such.scen", "--row", "1"], "file not found"),
        ([ROS, "--start", "0.4,0.4", "--goal", "1.9,0.4", "--row", "1"], "MovingAI .map"),
        ([MAZE, "--start", "1,2", "--goal", "1,6", "--unknown", "free"], "ROS maps"),
        (["paper-map1-free", "--start", "1,1"], "apply only to map files"),
        (["/no/such.map", "--start", "1,1", "--goal", "2,2"], "file not found"),
    ],
)
def test_errors_are_one_line_and_exit_2(capsys, argv, fragment):
    code = main(["run", *argv, "--json"])
    captured = capsys.readouterr()
    assert code == 2
    assert captured.out == ""
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("wolfnav: error:")
    assert fragment in lines[0]


def _split_map(folder: Path) -> Path:
    """A 12 x 12 MovingAI map cut in two by a wall in column 6, with a .scen row across it."""
    rows = ["." * 6 + "@" + "." * 5] * 12
    path = folder / "split.map"
    path.write_text("type octile\nheight 12\nwidth 12\nmap\n" + "\n".join(rows) + "\n")
    (folder / "split.scen").write_text("version 1\n0\tsplit.map\t12\t12\t1\t5\t10\t5\t9.0\n")
    return path


def test_an_unreachable_scen_row_is_an_error_like_start_and_goal(tmp_path, capsys):
    split = str(_split_map(tmp_path))
    scen = str(tmp_path / "split.scen")
    assert main(["run", split, "--scen", scen, "--row", "0"]) == 2
    err = capsys.readouterr().err
    assert "cannot be reached" in err and "split.scen row 0 gives an octile length of 9" in err
    assert "MovingAI cell (x, y) = (1, 5) to MovingAI cell (x, y) = (10, 5)" in err
    assert main(["run", split, "--start", "1,4", "--goal", "10,7"]) == 2
    err = capsys.readouterr().err
    assert "cannot be reached" in err and "(x, y) = (1, 4) to MovingAI cell (x, y) = (10, 7)" in err


def test_negative_coordinates_reach_start_and_goal(tmp_path, capsys):
    """A ROS map whose origin is negative: ``--start -0.5,-1.5`` is a point, not an option."""
    image = bytes([254]) * (40 * 60)
    (tmp_path / "lab.pgm").write_bytes(b"P5\n60 40\n255\n" + image)
    (tmp_path / "lab.yaml").write_text(
        "image: lab.pgm\nresolution: 0.1\norigin: [-1.0, -2.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    code = main(
        ["run", str(tmp_path / "lab.yaml"), "--start", "-0.5,-1.5", "--goal", "-0.5", "--json"]
    )
    assert code == 2 and "--goal expects X,Y" in capsys.readouterr().err
    code = main(
        ["run", str(tmp_path / "lab.yaml"), "--start", "-0.5,-1.5", "--goal", "1.5,-1.0", "--json"]
    )
    assert code == 0
    assert json.loads(capsys.readouterr().out)["status"] == "reached"
