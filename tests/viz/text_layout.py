"""A check the figure tests share: every text a figure draws lies inside the figure and
overlaps no other drawn text (titles, labels, tick labels, offset texts, legend entries)."""

from __future__ import annotations

from matplotlib.text import Text


def text_problems(fig) -> list[str]:
    """What is wrong with the drawn texts of ``fig``: clipped or overlapping ones."""
    drawn = []
    original = Text.draw

    def record(self, renderer):
        original(self, renderer)
        if self.get_visible() and self.get_text().strip():
            drawn.append((self.get_text(), self.get_window_extent(renderer)))

    # Recorded in the first draw, as savefig draws a new figure once (a second draw lays
    # it out again from the first one's positions and can hide an overlap).
    Text.draw = record
    try:
        fig.canvas.draw()
    finally:
        Text.draw = original
    width, height = fig.bbox.width, fig.bbox.height
    problems = []
    for i, (text, box) in enumerate(drawn):
        if box.x0 < -1 or box.y0 < -1 or box.x1 > width + 1 or box.y1 > height + 1:
            problems.append(f"clipped: {text!r}")
        for other, other_box in drawn[i + 1 :]:
            if box.width and other_box.width and box.overlaps(other_box):
                problems.append(f"overlap: {text!r} / {other!r}")
    return problems
