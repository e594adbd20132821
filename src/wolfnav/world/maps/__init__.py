"""Real maps: occupancy grids read from ROS map_server files and the MovingAI benchmarks.

Every reader returns an :class:`OccupancyGrid` (row 0 at the bottom, world y up) or raises
:class:`~wolfnav.errors.MapError` naming the file, the line or field and what was expected.
:class:`MapFile` names a map on disk for scenario files. Scenarios on maps
(``scenario_from_grid``, ``load_map_scenario``) are in :mod:`wolfnav.world.maps.scenarios`,
which this package does not import: they are built of :class:`wolfnav.world.World`, which
itself reads grids from here.
"""

from __future__ import annotations

from wolfnav.world.maps.grid import OccupancyGrid
from wolfnav.world.maps.mapfile import MAP_FORMATS, MapFile, map_file_of, map_format
from wolfnav.world.maps.movingai import (
    ScenRow,
    check_scen_rows,
    movingai_to_cell,
    movingai_to_world,
    parse_movingai_map,
    parse_movingai_scen,
    read_movingai_map,
    read_movingai_scen,
    world_to_movingai,
)
from wolfnav.world.maps.octile import OctileGraph, octile_length, octile_lengths
from wolfnav.world.maps.rosmap import MAP_MODES, UNKNOWN_RULES, read_ros_map

__all__ = [
    "MAP_FORMATS",
    "MAP_MODES",
    "UNKNOWN_RULES",
    "MapFile",
    "OccupancyGrid",
    "OctileGraph",
    "ScenRow",
    "check_scen_rows",
    "map_file_of",
    "map_format",
    "movingai_to_cell",
    "movingai_to_world",
    "octile_length",
    "octile_lengths",
    "parse_movingai_map",
    "parse_movingai_scen",
    "read_movingai_map",
    "read_movingai_scen",
    "read_ros_map",
    "world_to_movingai",
]
