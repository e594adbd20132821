"""The gallery of docs/generated-worlds.md: one reachable and one unreachable world of each
generated family with the defaults, their oracle paths, and the time each took.

Run from the repository root::

    python benchmarks/generated_gallery.py [--out docs/generated-worlds.png] [--seeds 3]

It prints a Markdown table of the generation and oracle times (seconds) per family over
``--seeds`` reachable worlds (seeds 0, 1, ...) and draws seed 0 (reachable) and seed 1
(unreachable) of each family.
"""

from __future__ import annotations

import argparse
import statistics
import time

from wolfnav.cli.generate import draw_world, verify
from wolfnav.viz.draw import agg_figure
from wolfnav.world.generate import FAMILIES, generate


def main() -> None:
    """Time the families, draw the gallery, print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="docs/generated-worlds.png")
    parser.add_argument("--seeds", type=int, default=3)
    args = parser.parse_args()
    fig = agg_figure(3.0 * len(FAMILIES), 6.4)
    print("| family | worlds | generate s (mean, max) | oracle s (mean, max) | oracle m (mean) |")
    print("|---|---|---|---|---|")
    for col, family in enumerate(FAMILIES):
        gen, orc, lengths = [], [], []
        shown = {}
        for seed in range(args.seeds):
            began = time.perf_counter()
            world = generate(family, seed)
            gen.append(time.perf_counter() - began)
            length, ok, points, seconds = verify(world)
            assert ok, (family, seed)
            orc.append(seconds)
            lengths.append(length)
            if seed == 0:
                shown[0] = (world, points)
        blocked = generate(family, 1, unreachable=True)
        length, ok, points, _ = verify(blocked)
        assert ok and length == float("inf"), (family, "unreachable")
        shown[1] = (blocked, points)
        print(
            f"| {family} | {args.seeds} | {statistics.mean(gen):.2f}, {max(gen):.2f} | "
            f"{statistics.mean(orc):.2f}, {max(orc):.2f} | {statistics.mean(lengths):.1f} |",
            flush=True,
        )
        for row in (0, 1):
            world, path = shown[row]
            ax = fig.add_subplot(2, len(FAMILIES), row * len(FAMILIES) + col + 1)
            draw_world(ax, world, path, " (narrow gap)" if " gap " in world.blocker else "")
    fig.savefig(args.out, dpi=100)
    print(f"gallery: {args.out}")


if __name__ == "__main__":
    main()
