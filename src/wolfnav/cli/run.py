"""``wolfnav run``: one episode of a planner on a scenario, summarised, plotted or animated.

SCENARIO may also be a real map: a ROS map_server ``map.yaml`` with ``--start X,Y --goal X,Y``
(metres), or a MovingAI ``.map`` with ``--start X,Y --goal X,Y`` (MovingAI cells) or
``--scen FILE.scen --row K``; robot, sensor and step defaults then follow the map's resolution
(``docs/real-maps.md``).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any

import yaml

from wolfnav.cli.arguments import step_limit
from wolfnav.errors import ParameterError
from wolfnav.planners import EXTERNAL, available
from wolfnav.sim import simulate
from wolfnav.viz import animate_episode, plot_episode
from wolfnav.viz._common import output_path
from wolfnav.world import load_scenario

DEFAULT_SCENARIO = "paper-map3-local-minima"


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register ``run``."""
    p = sub.add_parser(
        "run",
        help="run one episode and report its metrics",
        description="Run one online-planning episode. SCENARIO is a built-in name (see "
        "'wolfnav scenarios'), a path to a scenario YAML file, or a map: a ROS map_server "
        "map.yaml (with --start/--goal in metres) or a MovingAI .map (with --start/--goal in "
        "MovingAI cells x,y, or --scen FILE.scen --row K); without it the "
        f"built-in {DEFAULT_SCENARIO!r} runs.",
        epilog="Planners: " + ", ".join(available()) + f"; or {EXTERNAL}. Exit status: 0 "
        "when the target was reached without touching anything, 1 when the episode ended "
        "otherwise (collision: the first contact with a static or moving obstacle ends it; "
        "timeout; stuck), 2 on bad input, 3 when the planner proved from what it had sensed "
        "that the target cannot be reached (unreachable).",
    )
    p.add_argument("scenario", nargs="?", default=DEFAULT_SCENARIO, metavar="SCENARIO")
    p.add_argument(
        "--planner",
        default="mgwo",
        help="planner name, or mealpy:CLASS, niapy:CLASS, nevergrad:NAME (default: mgwo)",
    )
    p.add_argument("--seed", type=int, default=0, help="random seed (default: 0)")
    p.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="planner parameter, repeatable (e.g. --param n_agents=20)",
    )
    p.add_argument("--max-steps", type=step_limit, default=None, help="override the step limit")
    maps = p.add_argument_group("real maps (a ROS map.yaml or a MovingAI .map as SCENARIO)")
    maps.add_argument(
        "--start",
        metavar="X,Y",
        help="start: metres for a map.yaml, MovingAI cell x,y (first map line y = 0) for a .map; "
        "negative values work (--start -1.5,2)",
    )
    maps.add_argument("--goal", metavar="X,Y", help="goal, in the same units as --start")
    maps.add_argument("--scen", metavar="FILE.scen", help="MovingAI problem list (with --row)")
    maps.add_argument(
        "--row", type=int, default=None, metavar="K", help="0-based problem of --scen"
    )
    maps.add_argument(
        "--radius", type=float, default=None, metavar="R", help="robot radius in metres"
    )
    maps.add_argument(
        "--sensor-range", type=float, default=None, metavar="R", help="lidar range in metres"
    )
    maps.add_argument(
        "--unknown",
        choices=("occupied", "free"),
        default=None,
        help="ROS maps: what the unknown cells are (default occupied)",
    )
    p.add_argument("--plot", metavar="PNG", help="draw the map, path and sensed points")
    p.add_argument("--gif", metavar="GIF", help="animate the run")
    p.add_argument("--json", action="store_true", help="print one JSON object of metrics")
    p.set_defaults(handler=run)


def parse_params(items: list[str]) -> dict[str, Any]:
    """``key=value`` strings into a dict; values are read as YAML scalars (1, 0.5, true)."""
    params: dict[str, Any] = {}
    for item in items:
        key, sep, raw = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise ParameterError(f"--param expects KEY=VALUE, got {item!r}")
        try:
            params[key.replace("-", "_")] = yaml.safe_load(raw) if raw.strip() else raw
        except yaml.YAMLError:
            params[key.replace("-", "_")] = raw
    return params


def parse_point(text: str | None, flag: str) -> tuple[float, float] | None:
    """``"X,Y"`` as two floats (None stays None); ParameterError naming the flag otherwise."""
    if text is None:
        return None
    parts = text.replace(" ", "").split(",")
    try:
        x, y = (float(v) for v in parts)
    except ValueError:
        raise ParameterError(f"{flag} expects X,Y (two numbers), got {text!r}") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise ParameterError(f"{flag} expects finite numbers X,Y, got {text!r}")
    return x, y


def summary(result: Any) -> str:
    """A short human-readable report of an episode."""
    m = result.metrics

    def num(value: float, fmt: str, unit: str = "") -> str:
        if value is None or not math.isfinite(value):
            return "n/a"
        return format(value, fmt) + unit

    hit = "" if m.collided_with is None else f" (a {m.collided_with} obstacle)"
    scen = "" if m.scen_optimal_length is None else f"   .scen octile {m.scen_optimal_length:.2f} m"
    lines = [
        f"{result.scenario.name}   planner {result.planner}   seed {result.seed}",
        f"  status       {m.status} after {m.steps} steps ({m.sim_time:.1f} s simulated)",
        f"  path length  {m.path_length:.2f} m   optimal {num(m.optimal_length, '.2f', ' m')}"
        f"   ratio {num(m.length_ratio, '.3f')}{scen}",
        f"  safety       collisions {m.collisions}{hit}   min clearance {m.min_clearance:.3f} m",
        f"  dithering    {num(m.dithering, '.3f')} (share of the path driven over again)",
        f"  planning     median {num(m.plan_ms_median, '.3f', ' ms')}"
        f"   p99 {num(m.plan_ms_p99, '.3f', ' ms')} per step",
    ]
    return "\n".join(lines)


# The exit status of each episode status; any other ending (collision, timeout, stuck) is 1.
EXIT_STATUS = {"reached": 0, "unreachable": 3}


def run(args: argparse.Namespace) -> int:
    """Execute ``wolfnav run``; exit 0 when the target was reached (without contact: the
    first contact ends an episode as a collision), 3 when the planner proved it unreachable,
    1 otherwise."""
    params = parse_params(args.param)
    if args.plot:
        output_path(args.plot, {".png", ".svg", ".pdf"})
    if args.gif:
        output_path(args.gif, {".gif"})
    scenario = load_scenario(
        args.scenario,
        start=parse_point(args.start, "--start"),
        goal=parse_point(args.goal, "--goal"),
        radius=args.radius,
        sensor_range=args.sensor_range,
        scen=args.scen,
        row=args.row,
        unknown=args.unknown,
    )
    result = simulate(
        scenario,
        planner=args.planner,
        seed=args.seed,
        max_steps=args.max_steps,
        record_scans=bool(args.gif),
        **params,
    )
    if args.json:
        print(json.dumps(result.to_dict()))
    else:
        print(summary(result))
    if result.oracle is not None and not result.oracle.reachable:
        print(
            f"wolfnav run: note: the goal cannot be reached from the start even knowing the "
            f"whole map: no collision-free path for a robot of radius {scenario.robot.radius:g} m "
            "among the static obstacles",
            file=sys.stderr,
        )
    if args.plot:
        plot_episode(result, args.plot)
        if not args.json:
            print(f"  plot         {args.plot}")
    if args.gif:
        animate_episode(result, args.gif)
        if not args.json:
            print(f"  animation    {args.gif}")
    return EXIT_STATUS.get(result.status, 1)
