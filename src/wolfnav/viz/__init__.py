"""wolfnav.viz: figures and animations of episodes (headless, Matplotlib object API)."""

from __future__ import annotations

from wolfnav.viz.animate import animate_episode, render_frame
from wolfnav.viz.plot import draw_map, plot_episode, plot_paths

__all__ = ["animate_episode", "draw_map", "plot_episode", "plot_paths", "render_frame"]
