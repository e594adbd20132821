"""Exception types raised by wolfnav.

Every error a user can cause (a bad parameter, a malformed scenario file, an
impossible start) is one of these, so callers can catch ``WolfnavError`` and the
command line can turn it into a one-line message with a non-zero exit status.
"""

from __future__ import annotations


class WolfnavError(Exception):
    """Base class of every error wolfnav raises on purpose."""


class ParameterError(WolfnavError, ValueError):
    """A parameter has an invalid value (wrong range, NaN, wrong shape, unknown name)."""


class ScenarioError(WolfnavError, ValueError):
    """A scenario (file or object) is malformed or physically impossible."""


class MapError(ScenarioError):
    """A map file (ROS map_server, MovingAI) cannot be read."""


class DependencyError(WolfnavError, ImportError):
    """An optional dependency is missing; the message says which extra installs it."""
