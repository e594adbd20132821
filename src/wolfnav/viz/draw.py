"""Drawing a scenario's map: the figure, its obstacles as exact patches, the start.

:func:`draw_map` is the one function that draws a scenario's map; the static figures
(:mod:`wolfnav.viz.plot`) and the animation (:mod:`wolfnav.viz.animate`) both use it.
Everything uses Matplotlib's object API (``Figure`` + ``FigureCanvasAgg``), never pyplot, so
it works headless and from worker threads.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cache
from typing import TYPE_CHECKING, Any

import numpy as np

from wolfnav.errors import ParameterError
from wolfnav.viz import _common as c

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    from wolfnav.world import Scenario, Shape

_TRACK_SAMPLES = 400


def map_width(bounds: Sequence[float], height: float) -> float:
    """Width (inches) of a map of ``bounds`` drawn ``height`` inches tall, within 0.5-3x."""
    xmin, ymin, xmax, ymax = (float(b) for b in bounds)
    aspect = (xmax - xmin) / (ymax - ymin)
    return min(max(height * aspect, 0.5 * height), 3.0 * height)


def agg_figure(width: float, height: float) -> Figure:
    """A constrained-layout Figure of ``width`` x ``height`` inches on an Agg canvas."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def new_figure(bounds: Sequence[float], *, height: float = 6.0, extra_width: float = 2.3) -> Figure:
    """A figure for one map of ``bounds``, ``height`` tall, with ``extra_width`` for a legend."""
    return agg_figure(map_width(bounds, height) + extra_width, height)


def shape_patch(shape: Shape, **style: Any) -> Patch:
    """A matplotlib patch for a circle, rectangle or polygon (exact, not a tessellation)."""
    from matplotlib import patches

    kind = shape.kind
    if kind == "circle":
        return patches.Circle(tuple(shape.center), shape.radius, **style)
    if kind == "rectangle":
        (x0, y0), (x1, y1) = shape.min, shape.max
        return patches.Rectangle((x0, y0), x1 - x0, y1 - y0, **style)
    if kind == "polygon":
        return patches.Polygon(np.asarray(shape.points), closed=True, **style)
    raise ParameterError(f"cannot draw a shape of type {type(shape).__name__}")


def track_points(offset_at: Any, t_end: float) -> tuple[np.ndarray, np.ndarray]:
    """Times (n,) and offsets (n, 2) of a motion sampled over [0, t_end]."""
    times = np.linspace(0.0, t_end, _TRACK_SAMPLES) if t_end > 0 else np.zeros(1)
    return times, np.array([offset_at(float(t)) for t in times])


def time_lines(xy: np.ndarray, times: np.ndarray, t_end: float, **style: Any) -> Any:
    """A polyline as a LineCollection coloured by the time of each segment."""
    from matplotlib.collections import LineCollection

    cmap, norm = time_colors(t_end)
    lines = LineCollection(
        np.stack((xy[:-1], xy[1:]), axis=1), cmap=cmap, norm=norm, capstyle="round", **style
    )
    lines.set_array(0.5 * (times[:-1] + times[1:]))
    return lines


@cache
def legend_handlers() -> dict[type, Any]:
    """The legend ``handler_map`` of every wolfnav figure: a line coloured by time
    (:func:`time_lines`) shows in the legend as a short line through the same colours,
    not as one solid colour."""
    from matplotlib.collections import LineCollection
    from matplotlib.colors import Normalize
    from matplotlib.legend_handler import HandlerLineCollection

    class TimeLineHandler(HandlerLineCollection):
        def create_artists(
            self,
            legend: Any,
            orig_handle: Any,
            xdescent: float,
            ydescent: float,
            width: float,
            height: float,
            fontsize: float,
            trans: Any,
        ) -> list[Any]:
            x = np.linspace(-xdescent, width - xdescent, 13)
            y = np.full(x.shape, 0.5 * height - ydescent)
            points = np.column_stack((x, y))
            widths = orig_handle.get_linewidths()
            line = LineCollection(
                np.stack((points[:-1], points[1:]), axis=1),
                cmap=orig_handle.get_cmap(),
                norm=Normalize(0.0, 1.0),
                linewidths=widths[0] if len(widths) else 1.5,
                alpha=orig_handle.get_alpha(),
                capstyle="projecting",
                transform=trans,
            )
            line.set_array(np.linspace(0.0, 1.0, x.size - 1))
            return [line]

    return {LineCollection: TimeLineHandler()}


def time_colors(t_end: float) -> tuple[Any, Any]:
    """The colour map and the 0..t_end norm shared by everything coloured by time."""
    from matplotlib import colormaps
    from matplotlib.colors import ListedColormap, Normalize

    # viridis without its palest yellows, which vanish on a white background
    cmap = ListedColormap(colormaps["viridis"](np.linspace(0.0, 0.88, 256)), name="time")
    return cmap, Normalize(0.0, max(float(t_end), 1e-9))


def draw_map(
    ax: Axes, scenario: Scenario, *, t_end: float | None = None, by_time: bool = False
) -> None:
    """Draw the map of ``scenario`` on ``ax``: bounds as the frame, static obstacles grey.

    With ``t_end`` the moving obstacles are drawn too: dashed at t = 0, filled where they
    are at ``t_end``, and a line along their track in between (faint, or coloured by time
    with :func:`time_colors` when ``by_time``). Without ``t_end`` they are left out (an
    animation draws them frame by frame). Sets equal aspect, the limits and the labels.
    """
    xmin, ymin, xmax, ymax = (float(b) for b in scenario.world.bounds)
    grid = scenario.world.grid
    first_static = grid is None
    if grid is not None:
        from matplotlib.colors import to_rgba
        from matplotlib.patches import Rectangle

        rgba = np.zeros((*grid.occupied.shape, 4))
        rgba[grid.occupied] = to_rgba(c.STATIC_FACE)
        gx0, gy0, gx1, gy1 = grid.bounds
        ax.imshow(
            rgba, origin="lower", extent=(gx0, gx1, gy0, gy1), interpolation="nearest", zorder=2
        )
        # An empty patch: the legend entry of the image.
        ax.add_patch(Rectangle((gx0, gy0), 0, 0, facecolor=c.STATIC_FACE, label="occupied cell"))
    for obstacle in scenario.world.static_obstacles:
        label = "static obstacle" if first_static else None
        ax.add_patch(
            shape_patch(
                obstacle.shape,
                facecolor=c.STATIC_FACE,
                edgecolor=c.STATIC_EDGE,
                linewidth=0.8,
                zorder=2,
                label=label,
            )
        )
        first_static = False
    if t_end is not None:
        for i, obstacle in enumerate(scenario.world.moving_obstacles):
            start_label = "moving obstacle, t = 0" if i == 0 else None
            end_label = "moving obstacle, end" if i == 0 else None
            track_label = "moving obstacle track" if i == 0 else None
            ax.add_patch(
                shape_patch(
                    obstacle.shape,
                    fill=False,
                    edgecolor=c.MOVING_EDGE,
                    linestyle="--",
                    linewidth=1.0,
                    zorder=2,
                    label=start_label,
                )
            )
            ax.add_patch(
                shape_patch(
                    obstacle.shape_at(t_end),
                    facecolor=c.MOVING_FACE,
                    edgecolor=c.MOVING_EDGE,
                    linewidth=1.0,
                    alpha=0.85,
                    zorder=2,
                    label=end_label,
                )
            )
            times, offsets = track_points(obstacle.motion.offset, t_end)
            track = obstacle.shape.reference + offsets
            if by_time and track.shape[0] > 1:
                lines = time_lines(
                    track, times, t_end, linewidth=1.2, alpha=0.6, zorder=1, label=track_label
                )
                ax.add_collection(lines)
            else:
                ax.plot(
                    track[:, 0],
                    track[:, 1],
                    color=c.MOVING_EDGE,
                    alpha=0.35,
                    linewidth=1.0,
                    zorder=1,
                    label=track_label,
                )
    ax.set_xlim(xmin, xmax)
    ax.set_ylim(ymin, ymax)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.tick_params(labelsize=8)
    for spine in ax.spines.values():
        spine.set_linewidth(1.6)
        spine.set_color(c.STATIC_EDGE)


def draw_start(ax: Axes, scenario: Scenario) -> None:
    """The start position as a green square."""
    x, y = scenario.robot.start
    ax.plot(
        [x],
        [y],
        linestyle="none",
        marker="s",
        markersize=8,
        markerfacecolor=c.START_COLOR,
        markeredgecolor="white",
        zorder=8,
        label="start",
    )
