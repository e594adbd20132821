"""``wolfnav run`` and ``wolfnav scenarios``: output, exit codes, one-line errors."""

from __future__ import annotations

import json

import pytest

from wolfnav import __version__
from wolfnav.cli import scenarios
from wolfnav.cli.main import main


def test_scenarios_lists_the_builtins(capsys):
    assert main(["scenarios"]) == 0
    out = capsys.readouterr().out.split()
    assert "paper-map3-local-minima" in out and len(out) >= 7


def test_scenarios_say_what_each_is_unless_names_alone_are_asked(capsys):
    assert main(["scenarios"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert any(line.startswith("paper-map3-local-minima") and "cup" in line for line in lines)
    assert any("Fig. 11: two moving obstacles" in line for line in lines)
    assert main(["scenarios", "--names"]) == 0
    names = capsys.readouterr().out.splitlines()
    assert "paper-map3-local-minima" in names and all(" " not in n for n in names)


def test_run_json_contract(capsys):
    code = main(["run", "paper-map1-free", "--seed", "1", "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code == 0
    assert data["status"] == "reached"
    assert data["collisions"] == 0
    assert data["length_ratio"] == pytest.approx(1.0, abs=0.01)
    assert 0.0 <= data["dithering"] < 0.01
    assert main(["run", "paper-map1-free", "--seed", "1"]) == 0
    assert f"dithering    {data['dithering']:.3f} (share" in capsys.readouterr().out


RAMMED = """
name: rammed
world: {bounds: [0, 0, 20, 4]}
robot: {start: [2, 2], heading: 0.0, radius: 0.5, max_speed: 1.0}
goal: {position: [18, 2]}
obstacles:
  - {type: circle, center: [7, 2], radius: 1.4, motion: {type: linear, velocity: [-4.0, 0.0]}}
sim: {max_steps: 400}
"""


@pytest.mark.parametrize("planner", ["mgwo", "dstar-lite"])
def test_run_exits_1_on_a_collision_with_a_moving_obstacle(planner, tmp_path, capsys):
    path = tmp_path / "rammed.yaml"
    path.write_text(RAMMED)
    assert main(["run", str(path), "--planner", planner]) == 1
    out = capsys.readouterr().out
    assert "status       collision" in out and "collisions 1 (a moving obstacle)" in out
    assert main(["run", str(path), "--planner", planner, "--json"]) == 1
    data = json.loads(capsys.readouterr().out)
    assert (data["status"], data["collisions"], data["collided_with"]) == (
        "collision",
        1,
        "moving",
    )


def test_the_issues_contact_on_the_dynamic_map_is_a_failure(capsys):
    """Issue 19: dstar-lite touches the fast obstacle of paper-dynamic-obstacles (seed 0);
    it used to go on, reach the goal and exit 0 with "collisions 1"."""
    code = main(["run", "paper-dynamic-obstacles", "--planner", "dstar-lite", "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code == 1
    assert (data["status"], data["collided_with"]) == ("collision", "moving")
    assert data["min_clearance"] < 0 and data["length_ratio"] is None


def test_run_json_records_the_resolved_parameters_and_the_version(capsys):
    argv = ["run", "paper-map1-free", "--json", "--max-steps", "20"]
    code = main([*argv, "--param", "n_agents=20", "--param", "alpha_turn=1"])
    data = json.loads(capsys.readouterr().out)
    assert code == 1 and data["status"] == "timeout"
    assert data["wolfnav_version"] == __version__
    params = data["planner_params"]
    assert params["n_agents"] == 20 and params["alpha_turn"] == 1.0  # the overrides
    assert params["n_iter"] == 10 and params["optimizer"] == "mgwo"  # the defaults
    assert params["alpha_obstacle"] == pytest.approx(0.05)  # derived from the robot
    assert params["lookahead"] > 0 and params["optimizer_params"] == {"k": 2.0}
    assert main([*argv, "--planner", "dwa"]) == 1
    dwa = json.loads(capsys.readouterr().out)["planner_params"]
    assert dwa["v_samples"] == 11 and dwa["v_acc"] > 0 and "n_agents" not in dwa


def test_run_summary_and_params(capsys):
    code = main(["run", "paper-map1-free", "--param", "n_agents=6", "--param", "alpha_turn=0.1"])
    out = capsys.readouterr().out
    assert code == 0
    assert "reached" in out and "ratio" in out


def test_run_with_plot(tmp_path, capsys):
    png = tmp_path / "run.png"
    code = main(["run", "paper-map1-free", "--plot", str(png)])
    assert code == 0
    assert png.stat().st_size > 10_000


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["run", "no-such-map"], "no-such-map"),
        (["run", "paper-map1-free", "--planner", "mgwoo"], "did you mean 'mgwo'"),
        (["run", "paper-map1-free", "--param", "n_agents"], "KEY=VALUE"),
        (["run", "paper-map1-free", "--param", "alpha_goal=nan"], "alpha_goal"),
        (["run", "paper-map1-free", "--plot", "out.bmp"], ".png"),
        (["run", "paper-map1-free", "--param", "n_agent=5"], "did you mean 'n_agents'"),
        (["run", "paper-map1-free", "--param", "n_agents=2"], "n_agents must be an integer >= 3"),
        (["run", "paper-map1-free", "--param", "optimizer_params=3"], "must be a mapping"),
        (["run", "paper-map1-free", "--param", "decide_speed=maybe"], "true or false"),
        (["run", "paper-map1-free", "--param", "cell_size=0.0001"], "cell_size"),
        (["optimize", "--function", "sphere", "--shifted", "--shift-seed", "-1"], "shift_seed"),
        (["optimize", "--function", "sphere", "--plot", "conv.jpg"], ".png"),
    ],
)
def test_errors_are_one_line_with_status_2(argv, fragment, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert fragment in err
    assert "Traceback" not in err and err.count("\n") == 1


@pytest.mark.parametrize("command", [["run", "paper-map1-free"], ["bench", "--scenarios", "paper"]])
@pytest.mark.parametrize("value", ["0", "-3", "10" * 12, "nan", "1e9"])
def test_bad_max_steps_names_the_flag(command, value, capsys):
    with pytest.raises(SystemExit) as stop:
        main([*command, "--max-steps", value])
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert "argument --max-steps: expected an integer in 1..10000000" in err
    assert "Traceback" not in err and err.count("\n") == 1


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["run", "paper-map1-free", "--seed", "abc"], "argument --seed: invalid int value"),
        (["bench", "--seeds"], "argument --seeds: expected one argument"),
        (["frobnicate"], "invalid choice: 'frobnicate'"),
    ],
)
def test_argument_errors_are_one_line_naming_the_help(argv, fragment, capsys):
    """argparse's errors, too, are one line (not its usage block) with exit status 2."""
    with pytest.raises(SystemExit) as stop:
        main(argv)
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert fragment in err and "--help" in err and err.count("\n") == 1


def test_an_unknown_planner_in_other_case_gets_a_suggestion(capsys):
    assert main(["run", "paper-map1-free", "--planner", "MGWO"]) == 2
    assert "did you mean 'mgwo'" in capsys.readouterr().err


def test_bad_scenario_file_is_a_clear_error(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "world: {bounds: [0, 0, 10, 10]}\n"
        "robot: {start: [1, 1]}\n"
        "goal: {position: [9, 9]}\n"
        "obstacles:\n"
        "  - {type: circle, center: [5, 5], radius: -1}\n"
    )
    assert main(["run", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "obstacles[0].radius" in err


def test_an_unreachable_goal_is_said_on_stderr(tmp_path, capsys):
    walls = "".join(
        f"  - {{type: rectangle, min: [{a}, {b}], max: [{c}, {d}]}}\n"
        for a, b, c, d in (
            (12, 12, 18, 12.5),
            (12, 17.5, 18, 18),
            (12, 12, 12.5, 18),
            (17.5, 12, 18, 18),
        )
    )
    path = tmp_path / "boxed.yaml"
    path.write_text(
        "world: {bounds: [0, 0, 20, 20]}\nrobot: {start: [2, 2]}\ngoal: {position: [15, 15]}\n"
        f"sim: {{max_steps: 60}}\nobstacles:\n{walls}"
    )
    assert main(["run", str(path), "--planner", "apf"]) == 1
    captured = capsys.readouterr()
    assert "optimal n/a " in captured.out
    assert "cannot be reached from the start even knowing the whole map" in captured.err


def test_ctrl_c_inside_a_kernel_exits_130_in_one_line(monkeypatch, capsys):
    """The SystemError CPython raises for a Ctrl-C that arrived in compiled code is an
    interrupt: exit status 130 and one line, not a traceback."""

    def interrupted(args):
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as ctrl_c:
            raise SystemError("returned a result with an exception set") from ctrl_c

    monkeypatch.setattr(scenarios, "run", interrupted)
    assert main(["scenarios"]) == 130
    assert capsys.readouterr().err == "wolfnav: interrupted\n"
