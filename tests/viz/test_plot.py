"""Static figures: files written and readable, the map framed, the legend off the map."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image
from viz.text_layout import text_problems

from wolfnav.errors import ParameterError
from wolfnav.viz import plot_episode, plot_paths


def _legend_labels(ax) -> list[str]:
    legend = ax.get_legend()
    return [] if legend is None else [t.get_text() for t in legend.get_texts()]


def test_plot_episode_writes_a_png(tmp_path, dynamic):
    out = tmp_path / "episode.png"
    fig = plot_episode(dynamic, out)
    with Image.open(out) as im:
        assert im.format == "PNG"
        width, height = im.size
        pixels = np.asarray(im.convert("RGB"))
    assert 700 <= width <= 1600 and 500 <= height <= 1100
    assert (pixels.min(axis=2) < 200).mean() > 0.02
    assert fig.axes[0].get_title().startswith("paper-dynamic-obstacles")


def test_plot_episode_frames_the_bounds_with_equal_aspect(dynamic):
    fig = plot_episode(dynamic)
    ax = fig.axes[0]
    xmin, ymin, xmax, ymax = dynamic.scenario.world.bounds
    assert ax.get_xlim() == pytest.approx((xmin, xmax))
    assert ax.get_ylim() == pytest.approx((ymin, ymax))
    assert ax.get_aspect() == 1.0


def test_title_reports_planner_seed_status_and_lengths(dynamic):
    title = plot_episode(dynamic).axes[0].get_title()
    m = dynamic.metrics
    assert "mgwo" in title and "seed 0" in title and m.status in title
    assert f"{m.path_length:.2f}" in title and f"{m.optimal_length:.2f}" in title


def test_legend_lies_outside_the_map(dynamic):
    fig = plot_episode(dynamic)
    fig.canvas.draw()
    ax = fig.axes[0]
    renderer = fig.canvas.get_renderer()
    legend_box = ax.get_legend().get_window_extent(renderer)
    assert not legend_box.overlaps(ax.get_window_extent(renderer))
    labels = _legend_labels(ax)
    for expected in (
        "robot path (colour: time)",
        "shortest path (oracle)",
        "sensed obstacle points",
        "start",
    ):
        assert expected in labels
    assert "moving obstacle, t = 0" in labels and "moving obstacle, end" in labels


def test_moving_scenario_is_coloured_by_time_with_a_colour_bar(dynamic, map3):
    assert len(plot_episode(dynamic).axes) == 2
    assert len(plot_episode(map3).axes) == 1
    assert len(plot_episode(dynamic, color_by_time=False).axes) == 1


def test_moving_target_shows_its_track(moving_target):
    labels = _legend_labels(plot_episode(moving_target).axes[0])
    assert "target track" in labels and "target, end" in labels


def test_switches_hide_sensed_points_and_oracle(dynamic):
    labels = _legend_labels(plot_episode(dynamic, show_sensed=False, show_oracle=False).axes[0])
    assert "sensed obstacle points" not in labels
    assert "shortest path (oracle)" not in labels


def test_draws_into_a_given_axes(dynamic):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure()
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    assert plot_episode(dynamic, ax=ax, color_by_time=False) is fig
    assert ax.lines and ax.patches


def test_episode_without_scans_or_oracle(tmp_path, short_run):
    out = tmp_path / "short.png"
    plot_episode(short_run, out)
    assert "n/a" in plot_episode(short_run).axes[0].get_title()
    with Image.open(out) as im:
        assert im.format == "PNG"


@pytest.mark.parametrize("suffix", [".svg", ".pdf"])
def test_vector_formats(tmp_path, dynamic, suffix):
    out = tmp_path / f"episode{suffix}"
    plot_episode(dynamic, out)
    head = out.read_bytes()[:200]
    assert (b"%PDF" in head) if suffix == ".pdf" else (b"<svg" in out.read_bytes()[:2000])


@pytest.mark.parametrize("name", ["episode.jpg", "episode", "episode.gif"])
def test_wrong_suffix_raises(tmp_path, dynamic, name):
    with pytest.raises(ParameterError, match="expected a file name ending in"):
        plot_episode(dynamic, tmp_path / name)
    assert not (tmp_path / name).exists()


def test_missing_folder_raises(tmp_path, dynamic):
    with pytest.raises(ParameterError, match="does not exist"):
        plot_episode(dynamic, tmp_path / "nope" / "episode.png")


def test_plot_paths_overlay_two_planners(tmp_path, dynamic, dynamic_apso):
    out = tmp_path / "paths.png"
    fig = plot_paths([dynamic, dynamic_apso], out)
    with Image.open(out) as im:
        assert im.format == "PNG" and im.size[0] > 800
    labels = _legend_labels(fig.axes[0])
    assert any(label.startswith("mgwo (seed 0)") for label in labels)
    assert any(label.startswith("apso (seed 1)") for label in labels)
    assert labels.count("shortest path (oracle)") == 1


def test_plot_paths_grid_side_by_side(tmp_path, dynamic, dynamic_apso):
    out = tmp_path / "grid.png"
    fig = plot_paths([dynamic, dynamic_apso], out, layout="grid")
    titles = [ax.get_title() for ax in fig.axes]
    assert titles[0].startswith("(a) mgwo") and titles[1].startswith("(b) apso")
    with Image.open(out) as im:
        width, height = im.size
    assert width > height


def test_plot_paths_rejects_bad_input(dynamic, map3):
    with pytest.raises(ParameterError, match="at least one"):
        plot_paths([])
    with pytest.raises(ParameterError, match="one scenario"):
        plot_paths([dynamic, map3])
    with pytest.raises(ParameterError, match="layout"):
        plot_paths([dynamic], layout="stack")


def test_every_shape_kind_and_motion(tmp_path):
    from wolfnav.sim import simulate
    from wolfnav.viz import animate_episode
    from wolfnav.world import scenario_from_dict

    scenario = scenario_from_dict(
        {
            "name": "shapes",
            "world": {"bounds": [0, 0, 30, 20]},
            "robot": {"start": [2, 2]},
            "goal": {"position": [27, 17]},
            "obstacles": [
                {"type": "polygon", "points": [[8, 4], [14, 6], [10, 12]]},
                {
                    "type": "rectangle",
                    "min": [18, 10],
                    "max": [20, 14],
                    "motion": {"type": "linear", "velocity": [0.0, -0.5], "bounce": True},
                },
                {"type": "circle", "center": [22, 4], "radius": 1.5},
            ],
            "sim": {"max_steps": 40},
        }
    )
    result = simulate(scenario, planner="mgwo", seed=0, record_scans=True)
    fig = plot_episode(result, tmp_path / "shapes.png")
    assert len(fig.axes[0].patches) >= 5
    with Image.open(tmp_path / "shapes.png") as im:
        width, height = im.size
    assert width > height
    animate_episode(result, tmp_path / "shapes.gif", max_frames=8, dpi=40)
    with Image.open(tmp_path / "shapes.gif") as im:
        assert 2 <= im.n_frames <= 8


def test_bad_dpi_raises(tmp_path, dynamic):
    with pytest.raises(ParameterError, match="dpi"):
        plot_episode(dynamic, tmp_path / "episode.png", dpi=0)


def test_figures_from_worker_threads(tmp_path, dynamic, moving_target):
    from concurrent.futures import ThreadPoolExecutor

    jobs = [(dynamic, tmp_path / "a.png"), (moving_target, tmp_path / "b.png")]
    with ThreadPoolExecutor(max_workers=2) as pool:
        list(pool.map(lambda job: plot_episode(*job), jobs))
    for _, out in jobs:
        with Image.open(out) as im:
            assert im.format == "PNG"


@pytest.mark.parametrize("count", [2, 4, 5, 8])
def test_grid_labels_each_column_under_its_lowest_panel(dynamic, count):
    """Shared axes: x labels under the lowest panel of each column (above an empty slot of
    an unfinished last row too), y labels in the first column only."""
    fig = plot_paths([dynamic] * count, layout="grid")
    ncols = min(count, 3)
    drawn = [ax for ax in fig.axes if ax.axison][:count]
    for i, ax in enumerate(drawn):
        lowest = i + ncols >= count
        assert (ax.get_xlabel() == "x [m]") == lowest, i
        assert all(t.get_visible() for t in ax.get_xticklabels()) or not lowest
        assert (ax.get_ylabel() == "y [m]") == (i % ncols == 0), i


def test_grid_of_three_keeps_every_text_apart(maze, dynamic, dynamic_apso):
    """The figure title above the panel titles (it overlapped "(b) apso" on the maze), the
    x labels above the legend, nothing outside the figure."""
    assert text_problems(plot_paths([maze] * 3, layout="grid")) == []
    assert text_problems(plot_paths([dynamic, dynamic_apso, dynamic], layout="grid")) == []


@pytest.mark.parametrize("count", [1, 2, 5])
def test_grid_layouts_keep_every_text_apart(map3, count):
    assert text_problems(plot_paths([map3] * count, layout="grid")) == []


def test_single_episode_figures_keep_every_text_apart(dynamic, map3, moving_target):
    for result in (dynamic, map3, moving_target):
        assert text_problems(plot_episode(result)) == []


def test_time_coloured_path_has_a_time_coloured_legend_entry(dynamic, map3):
    """The legend draws the path the way the map does: through the time colours when the
    path is coloured by time, one solid colour otherwise."""
    from matplotlib.collections import LineCollection
    from matplotlib.lines import Line2D

    def handle(fig, label):
        legend = fig.axes[0].get_legend()
        for artist, text in zip(legend.legend_handles, legend.get_texts(), strict=True):
            if text.get_text() == label:
                return artist
        raise AssertionError(f"{label!r} not in the legend")

    fig = plot_episode(dynamic)
    fig.canvas.draw()
    path = handle(fig, "robot path (colour: time)")
    assert isinstance(path, LineCollection)
    assert len({tuple(c) for c in path.to_rgba(path.get_array())}) > 5
    track = handle(fig, "moving obstacle track")
    assert isinstance(track, LineCollection)
    static = plot_episode(map3)
    static.canvas.draw()
    assert isinstance(handle(static, "robot path"), Line2D)
