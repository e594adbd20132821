"""Options that keep generated worlds small, so the tests of every family stay fast (the
defaults' 50 m worlds are exercised by the CLI and the gallery, docs/generated-worlds.md)."""

SMALL = {
    "clutter": {"size": 25, "count": 15},
    "forest": {"size": 20},
    "traps": {"size": 30},
    "offices": {"size": 25},
    "mazes": {"size": 18},
    "barn": {"cells": 30, "margin": 3.0},
}
