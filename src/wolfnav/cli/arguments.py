"""Argument types shared by the subcommands: a bad value is reported against its flag."""

from __future__ import annotations

import argparse

from wolfnav.world.specs import MAX_STEPS


def step_limit(text: str) -> int:
    """``--max-steps``: an integer in 1..MAX_STEPS (argparse names the flag on error)."""
    try:
        value = int(text)
    except ValueError:
        value = 0
    if not 1 <= value <= MAX_STEPS:
        raise argparse.ArgumentTypeError(f"expected an integer in 1..{MAX_STEPS}, got {text!r}")
    return value
