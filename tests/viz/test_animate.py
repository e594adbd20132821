"""Animated GIFs: frame count, file size, what the frames show, argument checks."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from PIL import Image, ImageSequence

from wolfnav.errors import ParameterError
from wolfnav.viz import animate_episode
from wolfnav.viz.animate import frame_indices, scan_hits


def _frames(path) -> list[np.ndarray]:
    with Image.open(path) as im:
        assert im.format == "GIF"
        return [np.asarray(f.convert("RGB")) for f in ImageSequence.Iterator(im)]


@pytest.mark.slow  # a whole recorded episode as a GIF: about 13 s
def test_real_episode_gif_is_small_with_at_most_max_frames(tmp_path, map3):
    out = tmp_path / "map3.gif"
    animate_episode(map3, out)
    with Image.open(out) as im:
        assert im.format == "GIF" and im.is_animated
        assert 2 <= im.n_frames <= 200
        assert im.info.get("loop") == 0
    assert out.stat().st_size < 5_000_000


def test_max_frames_caps_the_frame_count(tmp_path, dynamic):
    out = tmp_path / "dynamic.gif"
    animate_episode(dynamic, out, max_frames=25, fps=10, dpi=50)
    frames = _frames(out)
    assert 2 <= len(frames) <= 25
    assert frames[0].shape == frames[-1].shape
    assert not np.array_equal(frames[0], frames[-1])


def test_short_episode_without_scans(tmp_path, short_run):
    out = tmp_path / "short.gif"
    animate_episode(short_run, out, dpi=40)
    assert 1 <= len(_frames(out)) <= short_run.trajectory.shape[0]


def test_moving_target_gif(tmp_path, moving_target):
    out = tmp_path / "target.gif"
    animate_episode(moving_target, out, max_frames=12, dpi=40)
    assert 2 <= len(_frames(out)) <= 12


@given(st.integers(1, 5000), st.integers(1, 400))
def test_frame_indices_spread_from_first_to_last(n_poses, max_frames):
    idx = frame_indices(n_poses, max_frames)
    assert idx[0] == 0 and len(idx) <= max_frames
    assert np.all(np.diff(idx) > 0)
    if max_frames > 1:
        assert idx[-1] == n_poses - 1
        assert len(idx) == min(n_poses, max_frames)


def test_scan_hits_lie_on_obstacles_and_grow_in_time(map3):
    points, steps = scan_hits(map3)
    assert points.shape[0] == steps.shape[0] > 0
    assert np.all(np.diff(steps) >= 0) and steps[-1] < map3.scans.shape[0]
    gap = map3.scenario.world.static_clearance(points)
    assert np.abs(gap).max() < 1e-6


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"fps": 0}, "fps"),
        ({"fps": 120}, "fps"),
        ({"max_frames": 0}, "max_frames"),
        ({"max_frames": 2.5}, "max_frames"),
        ({"dpi": -1}, "dpi"),
    ],
)
def test_bad_arguments_raise(tmp_path, short_run, kwargs, match):
    with pytest.raises(ParameterError, match=match):
        animate_episode(short_run, tmp_path / "bad.gif", **kwargs)


@pytest.mark.parametrize("name", ["movie.mp4", "movie.png", "movie"])
def test_wrong_suffix_raises(tmp_path, short_run, name):
    with pytest.raises(ParameterError, match=r"\.gif"):
        animate_episode(short_run, tmp_path / name)
    assert not (tmp_path / name).exists()
