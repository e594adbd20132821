"""Transitional: the line-of-sight loops now live in :mod:`wolfnav.sensing.sight`."""

from wolfnav.sensing.sight import first_sampled, samples_needed

__all__ = ["first_sampled", "samples_needed"]
