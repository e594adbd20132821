"""wolfnav.sensing layer: the range sensor (ray casting), the occupancy memory, the tracker."""

from __future__ import annotations

from wolfnav.sensing.lidar import Lidar, Scan, cast_rays

__all__ = ["Lidar", "Scan", "cast_rays"]
