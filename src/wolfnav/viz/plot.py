"""Static figures of episodes: one run on its map, or several planners' runs on one map.

The look follows the paper's Figures 6-12: the map with its obstacles, the start, the
target (a star), the robot's path, and here also what a reader of a benchmark wants: the
full-knowledge shortest path (the oracle, dashed), the obstacle points the robot
remembered, moving obstacles at t = 0 and at the end with their tracks, and a title with
the numbers (status, path length against the optimum, the ratio).

Everything uses the object API (``Figure`` + ``FigureCanvasAgg``), never pyplot, so it
works headless and from worker threads. The map itself is drawn by
:func:`wolfnav.viz.draw.draw_map`, which the animation shares.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from wolfnav.errors import ParameterError
from wolfnav.viz import _common as c
from wolfnav.viz.draw import (
    agg_figure,
    draw_map,
    draw_start,
    map_width,
    new_figure,
    shape_patch,
    time_lines,
)

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from wolfnav.sim import EpisodeResult
    from wolfnav.world import Scenario

__all__ = ["FIGURE_SUFFIXES", "draw_map", "plot_episode", "plot_paths", "shape_patch"]

FIGURE_SUFFIXES = frozenset({".png", ".svg", ".pdf"})


def _draw_goal(ax: Axes, result: EpisodeResult) -> None:
    """The target (star) at its final position, its tolerance circle, and its track if it moved."""
    from matplotlib import patches

    scenario = result.scenario
    goals = np.asarray(result.goal_trajectory, dtype=float)
    final = goals[-1]
    if not scenario.goal.motion.is_static and goals.shape[0] > 1:
        ax.plot(
            goals[:, 0],
            goals[:, 1],
            linestyle=":",
            linewidth=1.5,
            color=c.GOAL_COLOR,
            zorder=6,
            label="target track",
        )
        ax.plot(
            [goals[0, 0]],
            [goals[0, 1]],
            linestyle="none",
            marker="*",
            markersize=13,
            markerfacecolor="none",
            markeredgecolor=c.GOAL_COLOR,
            zorder=8,
            label="target, t = 0",
        )
    ax.add_patch(
        patches.Circle(
            tuple(final),
            scenario.goal.tolerance,
            fill=False,
            edgecolor=c.GOAL_COLOR,
            linestyle=":",
            linewidth=1.0,
            zorder=7,
            label="goal tolerance",
        )
    )
    ax.plot(
        [final[0]],
        [final[1]],
        linestyle="none",
        marker="*",
        markersize=16,
        markerfacecolor=c.GOAL_COLOR,
        markeredgecolor="white",
        markeredgewidth=0.6,
        zorder=8,
        label="target" if scenario.goal.motion.is_static else "target, end",
    )


def _draw_robot(ax: Axes, pose: np.ndarray, radius: float, color: str, label: str | None) -> None:
    """The robot's disc at ``pose`` with a tick along its heading."""
    from matplotlib import patches

    x, y, heading = (float(v) for v in pose)
    ax.add_patch(
        patches.Circle(
            (x, y),
            radius,
            facecolor=c.ROBOT_FACE,
            edgecolor=color,
            linewidth=1.0,
            alpha=0.9,
            zorder=7,
            label=label,
        )
    )
    ax.plot(
        [x, x + 1.6 * radius * math.cos(heading)],
        [y, y + 1.6 * radius * math.sin(heading)],
        color=color,
        linewidth=1.2,
        zorder=7,
    )


def _draw_path(
    ax: Axes,
    result: EpisodeResult,
    *,
    color: str,
    label: str,
    by_time: bool,
    alpha: float = 1.0,
) -> Any:
    """The driven path; returns the LineCollection when coloured by time, else None."""
    xy = np.asarray(result.trajectory, dtype=float)[:, :2]
    if by_time and xy.shape[0] > 1:
        times = np.asarray(result.times, dtype=float)
        lines = time_lines(xy, times, float(times[-1]), linewidth=2.0, zorder=5, label=label)
        ax.add_collection(lines)
        return lines
    ax.plot(xy[:, 0], xy[:, 1], color=color, linewidth=1.8, alpha=alpha, zorder=5, label=label)
    return None


def _draw_sensed(ax: Axes, points: np.ndarray, color: str, label: str | None) -> None:
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    if pts.shape[0] == 0:
        return
    ax.scatter(
        pts[:, 0],
        pts[:, 1],
        s=5,
        color=color,
        linewidths=0,
        alpha=0.9,
        zorder=4,
        label=label,
        rasterized=True,
    )


def _draw_oracle(ax: Axes, result: EpisodeResult, label: str | None) -> bool:
    oracle = result.oracle
    if oracle is None or not oracle.reachable or len(oracle.points) < 2:
        return False
    pts = np.asarray(oracle.points, dtype=float)
    ax.plot(
        pts[:, 0],
        pts[:, 1],
        color=c.ORACLE_COLOR,
        linestyle=(0, (5, 3)),
        linewidth=1.2,
        alpha=0.8,
        zorder=3,
        label=label,
    )
    return True


def _summary(result: EpisodeResult) -> str:
    """Status, path length against the optimum, the ratio (and what a collision touched)."""
    m = result.metrics
    text = (
        f"{m.status} · path {c.number(m.path_length)} m · optimal "
        f"{c.number(m.optimal_length)} m · ratio {c.number(m.length_ratio, 3)}"
    )
    if m.collided_with:
        text += f" · hit a {m.collided_with} obstacle"
    return text


def _moves(scenario: Scenario) -> bool:
    return bool(scenario.world.moving_obstacles) or not scenario.goal.motion.is_static


def _draw_episode(
    ax: Axes,
    result: EpisodeResult,
    *,
    show_sensed: bool,
    show_oracle: bool,
    by_time: bool,
) -> Any:
    """Everything of one episode on ``ax``; returns the time-coloured path, if any."""
    scenario = result.scenario
    draw_map(ax, scenario, t_end=float(result.times[-1]), by_time=by_time)
    if show_oracle:
        _draw_oracle(ax, result, "shortest path (oracle)")
    if show_sensed:
        _draw_sensed(ax, result.sensed_points, c.SENSED_COLOR, "sensed obstacle points")
    lines = _draw_path(ax, result, color=c.PATH_COLOR, label="robot path", by_time=by_time)
    trajectory = np.asarray(result.trajectory, dtype=float)
    radius = scenario.robot.radius
    _draw_robot(ax, trajectory[0], radius, c.PATH_COLOR, None)
    _draw_robot(ax, trajectory[-1], radius, c.PATH_COLOR, "robot (start, end)")
    draw_start(ax, scenario)
    _draw_goal(ax, result)
    return lines


def legend_outside(ax: Axes) -> None:
    """A legend to the right of the axes, so it never covers the map."""
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        ax.legend(
            handles,
            labels,
            loc="upper left",
            bbox_to_anchor=(1.02, 1.0),
            borderaxespad=0.0,
            frameon=False,
            fontsize=8,
        )


def save_figure(fig: Figure, path: str | os.PathLike[str], dpi: float) -> None:
    """Write ``fig`` to ``path`` (.png, .svg or .pdf) at ``dpi``."""
    out = c.output_path(path, FIGURE_SUFFIXES)
    dpi = c.check_dpi(dpi)
    try:
        fig.savefig(out, dpi=dpi, facecolor="white")
    except OSError as exc:
        raise ParameterError(f"{out}: cannot write the figure ({exc})") from None


def plot_episode(
    result: EpisodeResult,
    path: str | os.PathLike[str] | None = None,
    *,
    ax: Axes | None = None,
    show_sensed: bool = True,
    show_oracle: bool = True,
    color_by_time: bool | None = None,
    legend: bool = True,
    dpi: float = 120,
) -> Figure:
    """One episode on its map; written to ``path`` (.png, .svg, .pdf) when given.

    ``color_by_time`` colours the path by time (a colour bar shows the scale); by default
    it does so when something in the scenario moves, so the path can be read against the
    obstacles' and target's motion. ``ax`` draws into an existing axes (its figure is
    returned). The legend sits outside the map, to the right.
    """
    if path is not None:
        c.output_path(path, FIGURE_SUFFIXES)
        c.check_dpi(dpi)
    scenario = result.scenario
    by_time = _moves(scenario) if color_by_time is None else bool(color_by_time)
    if ax is None:
        fig = new_figure(scenario.world.bounds)
        ax = fig.add_subplot()
    else:
        fig = ax.get_figure(root=True)
    lines = _draw_episode(
        ax, result, show_sensed=show_sensed, show_oracle=show_oracle, by_time=by_time
    )
    if lines is not None:
        bar = fig.colorbar(
            lines, ax=ax, location="bottom", shrink=0.5, aspect=40, pad=0.01, label="time [s]"
        )
        bar.ax.tick_params(labelsize=8)
    ax.set_title(
        f"{scenario.name} — {result.planner}, seed {result.seed}\n{_summary(result)}",
        fontsize=10,
    )
    if legend:
        legend_outside(ax)
    if path is not None:
        save_figure(fig, path, dpi)
    return fig


def _check_results(results: Sequence[EpisodeResult]) -> list[EpisodeResult]:
    runs = list(results)
    if not runs:
        raise ParameterError("plot_paths needs at least one episode result")
    names = {r.scenario.name for r in runs}
    if len(names) > 1:
        raise ParameterError(
            f"plot_paths draws one scenario, got several: {', '.join(sorted(names))}"
        )
    return runs


def _run_label(result: EpisodeResult) -> str:
    m = result.metrics
    return (
        f"{result.planner} (seed {result.seed}): {m.status}, "
        f"{c.number(m.path_length, 1)} m, ratio {c.number(m.length_ratio, 3)}"
    )


def _overlay(fig: Figure, runs: list[EpisodeResult], show_sensed: bool, show_oracle: bool) -> None:
    scenario = runs[0].scenario
    ax = fig.add_subplot()
    t_end = max(float(r.times[-1]) for r in runs)
    draw_map(ax, scenario, t_end=t_end if scenario.world.moving_obstacles else None)
    if show_oracle:
        drawn: list[np.ndarray] = []
        for r in runs:
            if r.oracle is None or not r.oracle.reachable:
                continue
            pts = np.asarray(r.oracle.points, dtype=float)
            if any(p.shape == pts.shape and np.allclose(p, pts) for p in drawn):
                continue
            label = "shortest path (oracle)" if not drawn else None
            if _draw_oracle(ax, r, label):
                drawn.append(pts)
    radius = scenario.robot.radius
    for i, r in enumerate(runs):
        color = c.PLANNER_COLORS[i % len(c.PLANNER_COLORS)]
        if show_sensed:
            _draw_sensed(ax, r.sensed_points, color, None)
        _draw_path(ax, r, color=color, label=_run_label(r), by_time=False, alpha=0.8)
        _draw_robot(ax, np.asarray(r.trajectory, dtype=float)[-1], radius, color, None)
    draw_start(ax, scenario)
    _draw_goal(ax, runs[0])
    ax.set_title(f"{scenario.name}: {len(runs)} runs", fontsize=10)
    legend_outside(ax)


def _grid(fig: Figure, runs: list[EpisodeResult], show_sensed: bool, show_oracle: bool) -> None:
    ncols = min(len(runs), 3)
    nrows = math.ceil(len(runs) / ncols)
    # One map in every panel: shared axes, the x labels only under the lowest panel of each
    # column and the y labels left of the first (which also spares the layout engine
    # measuring a hundred inner labels).
    axes = fig.subplots(nrows, ncols, squeeze=False, sharex=True, sharey=True)
    for i, r in enumerate(runs):
        ax = axes[i // ncols][i % ncols]
        _draw_episode(ax, r, show_sensed=show_sensed, show_oracle=show_oracle, by_time=False)
        if i + ncols < len(runs):
            ax.tick_params(labelbottom=False)
            ax.set_xlabel("")
        if i % ncols:
            ax.tick_params(labelleft=False)
            ax.set_ylabel("")
        m = r.metrics
        ax.set_title(
            f"({chr(ord('a') + i % 26)}) {r.planner}, seed {r.seed}\n{m.status}, "
            f"{c.number(m.path_length, 1)} m, ratio {c.number(m.length_ratio, 3)}",
            fontsize=9,
        )
    for j in range(len(runs), nrows * ncols):
        axes[j // ncols][j % ncols].set_axis_off()
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncols=4, frameon=False, fontsize=8)
    fig.suptitle(runs[0].scenario.name, fontsize=11)


def plot_paths(
    results: Sequence[EpisodeResult],
    path: str | os.PathLike[str] | None = None,
    *,
    layout: Literal["overlay", "grid"] = "overlay",
    show_sensed: bool = False,
    show_oracle: bool = True,
    dpi: float = 120,
) -> Figure:
    """Several runs (planners, seeds) of one scenario, with the oracle's shortest path.

    ``layout="overlay"`` draws every path on one map in its own colour, the legend giving
    each run's status, length and ratio; ``layout="grid"`` draws one map per run side by
    side, labelled (a), (b), ... like the paper's Figures 6-10. Written to ``path`` (.png,
    .svg, .pdf) when given.
    """
    runs = _check_results(results)
    if layout not in ("overlay", "grid"):
        raise ParameterError(f"layout must be 'overlay' or 'grid', got {layout!r}")
    if path is not None:
        c.output_path(path, FIGURE_SUFFIXES)
        c.check_dpi(dpi)
    bounds = runs[0].scenario.world.bounds
    if layout == "overlay":
        fig = new_figure(bounds, extra_width=3.6)
        _overlay(fig, runs, show_sensed, show_oracle)
    else:
        ncols = min(len(runs), 3)
        nrows = math.ceil(len(runs) / ncols)
        fig = agg_figure(map_width(bounds, 4.2) * ncols + 0.6, 4.2 * nrows + 0.9)
        _grid(fig, runs, show_sensed, show_oracle)
    if path is not None:
        save_figure(fig, path, dpi)
    return fig
