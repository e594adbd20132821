"""Animated GIF of an episode: the robot, its scan, the moving world, frame by frame.

The static map comes from :func:`wolfnav.viz.draw.draw_map`; on top of it each frame
shows the robot's disc and heading, the path driven so far, the current lidar scan (rays
faint, hits bold) and every scan hit so far (what the robot has seen: its memory as it
grows), the moving obstacles where they are at that moment and the (possibly moving)
target. Frames are rendered with Matplotlib's Agg canvas and written with Pillow on one
shared palette without dithering, so Pillow stores only the part of each frame that
changed and a GIF of a few hundred frames stays well below a few megabytes.
"""

from __future__ import annotations

import math
import numbers
import os
from typing import TYPE_CHECKING, Any

import numpy as np
from PIL import Image

from wolfnav.errors import ParameterError
from wolfnav.sensing import Lidar
from wolfnav.viz import _common as c
from wolfnav.viz.draw import agg_figure, draw_map, draw_start, map_width, shape_patch

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from wolfnav.sim import EpisodeResult

__all__ = ["Frames", "animate_episode", "frame_indices", "render_frame", "scan_hits"]

_MAX_FPS = 50.0
_PALETTE_COLORS = 96
_HOLD_LAST_MS = 1500
_MEMORY_CELLS = 500


def frame_indices(n_poses: int, max_frames: int) -> np.ndarray:
    """At most ``max_frames`` evenly spread pose indices, always the first and the last."""
    count = min(int(n_poses), int(max_frames))
    if count <= 1:
        return np.zeros(1, dtype=int)
    return np.unique(np.round(np.linspace(0, n_poses - 1, count)).astype(int))


def scan_hits(result: EpisodeResult) -> tuple[np.ndarray, np.ndarray]:
    """Every scan hit in world coordinates (h, 2) and the step it was first seen (h,).

    Hits closer together than 1/500 of the map width are merged into the first one seen,
    so the point cloud grows with what was discovered, not with the number of scans.
    """
    if result.scans is None or len(result.scans) == 0:
        return np.empty((0, 2)), np.empty(0, dtype=int)
    scenario = result.scenario
    ranges = np.asarray(result.scans, dtype=float)
    poses = np.asarray(result.trajectory, dtype=float)[: ranges.shape[0]]
    angles = poses[:, 2:3] + _relative_angles(result)[None, :]
    hit = ranges < scenario.sensor.range
    steps = np.nonzero(hit)[0]
    xs = poses[steps, 0] + ranges[hit] * np.cos(angles[hit])
    ys = poses[steps, 1] + ranges[hit] * np.sin(angles[hit])
    points = np.column_stack((xs, ys))
    if points.shape[0] == 0:
        return points, steps
    xmin, ymin, xmax, _ = scenario.world.bounds
    cell = (xmax - xmin) / _MEMORY_CELLS
    keys = np.floor((points - (xmin, ymin)) / cell).astype(np.int64)
    _, first = np.unique(keys, axis=0, return_index=True)
    first.sort()
    return points[first], steps[first]


def _relative_angles(result: EpisodeResult) -> np.ndarray:
    """The sensor's beam angles relative to the heading, exactly as the Lidar casts them."""
    sensor = result.scenario.sensor
    return np.asarray(Lidar(sensor.range, sensor.fov, sensor.beams).relative_angles)


def _check_args(fps: float, max_frames: int, dpi: float) -> float:
    if isinstance(fps, bool) or not isinstance(fps, numbers.Real) or not math.isfinite(fps):
        raise ParameterError(f"fps must be a number in (0, {_MAX_FPS:g}], got {fps!r}")
    if not 0 < fps <= _MAX_FPS:
        raise ParameterError(f"fps must be a number in (0, {_MAX_FPS:g}], got {fps!r}")
    c.positive_int(max_frames, "max_frames")
    c.check_dpi(dpi, high=300.0)
    return 1000.0 / float(fps)


class _Scene:
    """The artists that change from frame to frame, over the static map."""

    def __init__(self, fig: Figure, ax: Axes, result: EpisodeResult) -> None:
        from matplotlib import patches
        from matplotlib.collections import LineCollection

        self.fig, self.ax = fig, ax
        self.follow(result)
        scenario = result.scenario
        self.radius = scenario.robot.radius
        self.moving = list(scenario.world.moving_obstacles)
        self.moving_patches = []
        for i, obstacle in enumerate(self.moving):
            patch = shape_patch(
                obstacle.shape,
                facecolor=c.MOVING_FACE,
                edgecolor=c.MOVING_EDGE,
                linewidth=1.0,
                zorder=2,
                label="moving obstacle" if i == 0 else None,
            )
            ax.add_patch(patch)
            self.moving_patches.append(patch)
        self.has_scans = self.scans is not None and self.scans.shape[0] > 0
        if self.has_scans:
            self.relative = _relative_angles(result)
            self.rays = LineCollection(
                [], colors=c.RAY_COLOR, linewidths=0.5, alpha=0.25, zorder=3, label="lidar rays"
            )
            ax.add_collection(self.rays)
            self.seen = ax.scatter(
                [], [], s=2, color=c.SENSED_COLOR, linewidths=0, zorder=4, label="hits so far"
            )
            self.hits = ax.scatter(
                [], [], s=9, color=c.HIT_COLOR, linewidths=0, zorder=6, label="current hits"
            )
        if not scenario.goal.motion.is_static:
            (self.goal_trail,) = ax.plot(
                [], [], linestyle=":", linewidth=1.4, color=c.GOAL_COLOR, zorder=6
            )
        else:
            self.goal_trail = None
        self.tolerance = patches.Circle(
            tuple(self.goals[0]),
            scenario.goal.tolerance,
            fill=False,
            edgecolor=c.GOAL_COLOR,
            linestyle=":",
            linewidth=1.0,
            zorder=7,
        )
        ax.add_patch(self.tolerance)
        (self.goal,) = ax.plot(
            [],
            [],
            linestyle="none",
            marker="*",
            markersize=15,
            markerfacecolor=c.GOAL_COLOR,
            markeredgecolor="white",
            markeredgewidth=0.6,
            zorder=8,
            label="target",
        )
        (self.path,) = ax.plot(
            [], [], color=c.PATH_COLOR, linewidth=1.8, zorder=5, label="robot path"
        )
        self.body = patches.Circle(
            tuple(self.trajectory[0, :2]),
            self.radius,
            facecolor=c.ROBOT_FACE,
            edgecolor=c.PATH_COLOR,
            linewidth=1.0,
            zorder=9,
            label="robot",
        )
        ax.add_patch(self.body)
        (self.heading,) = ax.plot([], [], color=c.PATH_COLOR, linewidth=1.4, zorder=9)
        self.header = f"{scenario.name} — {result.planner}, seed {result.seed}"
        self.title = ax.set_title(self.header, fontsize=9)

    def follow(self, result: EpisodeResult) -> None:
        """Take the record to draw from ``result``: the same episode, possibly further on
        (the artists stay; a scan-less start keeps drawing no scans)."""
        self.result = result
        self.trajectory = np.asarray(result.trajectory, dtype=float)
        self.goals = np.asarray(result.goal_trajectory, dtype=float)
        self.times = np.asarray(result.times, dtype=float)
        self.scans = None if result.scans is None else np.asarray(result.scans, dtype=float)
        if self.scans is not None and self.scans.shape[0] > 0:
            self.memory, self.memory_steps = scan_hits(result)

    def dynamic(self) -> list[Any]:
        """The changing artists, in drawing order."""
        arts: list[Any] = [*self.moving_patches, self.tolerance, self.goal, self.path]
        arts += [self.body, self.heading, self.title]
        if self.has_scans:
            arts += [self.rays, self.seen, self.hits]
        if self.goal_trail is not None:
            arts.append(self.goal_trail)
        return sorted(arts, key=lambda a: a.get_zorder())

    def update(self, i: int) -> None:
        """Move every artist to pose index ``i``."""
        from matplotlib.transforms import Affine2D

        t = float(self.times[i])
        pose = self.trajectory[i]
        for obstacle, patch in zip(self.moving, self.moving_patches, strict=True):
            dx, dy = obstacle.motion.offset(t)
            patch.set_transform(Affine2D().translate(float(dx), float(dy)) + self.ax.transData)
        if self.has_scans:
            j = min(i, self.scans.shape[0] - 1)
            origin = self.trajectory[j]
            angles = origin[2] + self.relative
            ranges = self.scans[j]
            ends = origin[:2] + ranges[:, None] * np.column_stack((np.cos(angles), np.sin(angles)))
            starts = np.broadcast_to(origin[:2], ends.shape)
            self.rays.set_segments(np.stack((starts, ends), axis=1))
            hit = ranges < self.result.scenario.sensor.range
            self.hits.set_offsets(ends[hit] if hit.any() else np.empty((0, 2)))
            count = int(np.searchsorted(self.memory_steps, j, side="right"))
            self.seen.set_offsets(self.memory[:count] if count else np.empty((0, 2)))
        goal = self.goals[i]
        if self.goal_trail is not None:
            self.goal_trail.set_data(self.goals[: i + 1, 0], self.goals[: i + 1, 1])
        self.goal.set_data([goal[0]], [goal[1]])
        self.tolerance.set_center((float(goal[0]), float(goal[1])))
        self.path.set_data(self.trajectory[: i + 1, 0], self.trajectory[: i + 1, 1])
        x, y, heading = (float(v) for v in pose)
        self.body.set_center((x, y))
        reach = 1.8 * self.radius
        self.heading.set_data(
            [x, x + reach * math.cos(heading)], [y, y + reach * math.sin(heading)]
        )
        status = ""
        if i == self.trajectory.shape[0] - 1:
            m = self.result.metrics
            status = f" · {m.status}, path {c.number(m.path_length, 1)} m"
        self.title.set_text(f"{self.header}\nt = {t:.1f} s{status}")


class _Blitter:
    """Draws the static figure once, then per frame only the changing artists over it."""

    def __init__(self, fig: Figure, artists: list[Any]) -> None:
        self.fig, self.artists = fig, artists
        for artist in artists:
            artist.set_animated(True)
        fig.canvas.draw()
        self.background = fig.canvas.copy_from_bbox(fig.bbox)

    def render(self) -> np.ndarray:
        """The current frame as an RGB array (height, width, 3) of uint8."""
        canvas = self.fig.canvas
        canvas.restore_region(self.background)
        for artist in self.artists:
            self.fig.draw_artist(artist)
        rgba = np.asarray(canvas.buffer_rgba())
        return np.ascontiguousarray(rgba[..., :3])


def _palette(images: list[Image.Image]) -> Image.Image:
    """One palette for the whole GIF: the drawing colours exactly, the rest adapted.

    The named colours come first so small marks (the start square, the target) keep
    their colour; the remaining entries are a median cut of a few representative frames,
    for antialiased edges and translucent rays.
    """
    from matplotlib.colors import to_rgb

    named = [
        c.STATIC_FACE, c.STATIC_EDGE, c.MOVING_FACE, c.MOVING_EDGE, c.PATH_COLOR,
        c.ROBOT_FACE, c.SENSED_COLOR, c.START_COLOR, c.GOAL_COLOR, c.RAY_COLOR,
        c.HIT_COLOR, "white", "black",
    ]  # fmt: skip
    fixed = [round(255 * v) for name in named for v in to_rgb(name)]
    width = max(im.width for im in images)
    sheet = Image.new("RGB", (width, sum(im.height for im in images)), "white")
    top = 0
    for im in images:
        sheet.paste(im, (0, top))
        top += im.height
    adaptive = sheet.quantize(colors=_PALETTE_COLORS - len(named), method=Image.Quantize.MEDIANCUT)
    rest = adaptive.getpalette()[: 3 * (_PALETTE_COLORS - len(named))]
    palette = Image.new("P", (1, 1))
    palette.putpalette(fixed + rest)
    return palette


def _figure(result: EpisodeResult, dpi: float) -> tuple[Figure, Axes]:
    bounds = result.scenario.world.bounds
    height = 5.6
    fig = agg_figure(map_width(bounds, height) + 0.3, height + 0.6)
    fig.set_dpi(dpi)
    ax = fig.add_subplot()
    draw_map(ax, result.scenario)
    draw_start(ax, result.scenario)
    return fig, ax


class Frames:
    """The frames of one episode's record on one figure: the map, the legend and the layout
    drawn once (laid out with the last frame's title), then per frame only what changes.

    :meth:`frame` draws pose index ``i`` of the record; :meth:`follow` takes a newer record
    of the same episode (one being run, as the Gymnasium environment renders it).
    """

    def __init__(self, result: EpisodeResult, dpi: float = 80) -> None:
        c.check_dpi(dpi, high=300.0)
        fig, ax = _figure(result, dpi)
        self.scene = _Scene(fig, ax, result)
        handles, labels = ax.get_legend_handles_labels()
        fig.legend(handles, labels, loc="outside lower center", ncols=4, frameon=False, fontsize=7)
        self.scene.update(self.scene.trajectory.shape[0] - 1)
        fig.canvas.draw()
        fig.set_layout_engine("none")
        self.blitter = _Blitter(fig, self.scene.dynamic())

    def follow(self, result: EpisodeResult) -> None:
        """Draw from ``result`` from now on: a newer record of the same episode."""
        self.scene.follow(result)

    def frame(self, i: int | None = None) -> np.ndarray:
        """Pose index ``i`` (default the last) as an RGB array (height, width, 3) of uint8:
        the robot, its path so far, its scan (when recorded), the target and the moving
        obstacles at that time."""
        self.scene.update(self.scene.trajectory.shape[0] - 1 if i is None else int(i))
        return self.blitter.render()


def render_frame(result: EpisodeResult, *, dpi: float = 80) -> np.ndarray:
    """The last frame of ``result``'s animation as an RGB array (height, width, 3) of uint8."""
    return Frames(result, dpi).frame()


def animate_episode(
    result: EpisodeResult,
    path: str | os.PathLike[str],
    *,
    fps: float = 20,
    max_frames: int = 200,
    dpi: float = 80,
) -> None:
    """Write an animated GIF of ``result`` to ``path`` (must end in .gif).

    At most ``max_frames`` frames, evenly spread over the episode (first and last pose
    included), played at ``fps`` frames per second (at most 50, the GIF timing limit);
    the last frame is held for 1.5 s. The scan is drawn when the episode was simulated
    with ``record_scans=True``.
    """
    out = c.output_path(path, {".gif"})
    frame_ms = _check_args(fps, max_frames, dpi)

    drawn = Frames(result, dpi)
    indices = frame_indices(result.trajectory.shape[0], max_frames)
    last = Image.fromarray(drawn.frame(indices[-1]))
    palette = _palette([Image.fromarray(drawn.frame(indices[0])), last])

    frames: list[Any] = []
    for i in indices:
        image = Image.fromarray(drawn.frame(i))
        frames.append(image.quantize(palette=palette, dither=Image.Dither.NONE))
    durations = [max(20, round(frame_ms / 10) * 10)] * len(frames)
    durations[-1] = max(durations[-1], _HOLD_LAST_MS)
    try:
        frames[0].save(
            out,
            format="GIF",
            save_all=True,
            append_images=frames[1:],
            duration=durations,
            loop=0,
            optimize=False,
        )
    except OSError as exc:
        raise ParameterError(f"{out}: cannot write the animation ({exc})") from None
