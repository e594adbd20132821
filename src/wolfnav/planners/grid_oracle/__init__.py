"""Full-knowledge oracles on occupancy grids: exact octile length and the any-angle optimum.

* **Octile** (the MovingAI ``.scen`` ``optimal_length``): :class:`OctileGraph` and
  :func:`octile_length`, from :mod:`wolfnav.world.maps.octile` (re-exported here). Lengths are
  in cells; multiply by ``grid.resolution`` for metres.
* **Any-angle, exact and slow**: :func:`anyangle_length` runs
  :class:`~wolfnav.planners.oracle.VisibilityGraph` (shapely) over the merged occupied squares.
  Two occupied cells that touch only at a corner close the gap between them (an ``1e-6·res``
  square is added at the shared corner), as octile moves do. Centre to centre it is never
  longer than ``octile · res``: every octile step is a free segment. Fine up to 32 x 32; the
  shapely visibility tests take minutes on 256 x 256 maps.
* **Any-angle, exact and fast**: :class:`GridAnyAngle` (and :func:`grid_shortest_path`, which
  the simulator calls) computes the same optimum with every geometric test done on the grid.

The fast oracle
---------------
The configuration space is the polygon oracle's: each occupied cell (a closed square) is
grown by the robot radius ``r`` as ``VisibilityGraph`` grows obstacles (a round buffer with 4
segments per quarter circle, circumscribed: ``grow = r / cos(pi/16)``), the grid's box shrinks
by ``r``, and two cells touching only at a corner block that corner (for ``r = 0`` the pinch
point itself). For ``grow < 0.5`` cell (``r < 0.49`` cell, e.g. the default ``0.25·res``) the
grown cells of non-touching cells never meet, so the configuration-space corners are known in
closed form: a convex obstacle corner of the grid (a lattice point with exactly one occupied
cell around it) gives one node for ``r = 0`` and the 5 vertices of its grown quarter arc for
``r > 0``. Shortest paths bend only at such nodes, along lines tangent to the obstacle at both
ends, so the exact optimum is the shortest path of that tangent visibility graph, found by A*:

* **line of sight** of a batch of segments in one NumPy pass: all crossings with the x and the
  y grid lines as ``(K, n)`` arrays give the cells each segment enters (blocked if one is
  occupied; touching is allowed) and the lattice points it passes (blocked at a pinch); a
  segment along a grid line is blocked where both cells beside it are occupied. For ``r > 0``
  the segments that pass are then tested against the grown cells near the cells they visit
  (separating axes of a segment and a grown square: 10 fixed axes and its own normal).
* **which nodes to test**, per expanded node, without testing all of them: square windows of
  half-size 4, 8, 16, ... cells around the node. Inside the first window every candidate is
  tested; a node beyond a window can be visible only along a direction whose ray leaves the
  window unblocked. Those directions form intervals between *critical* directions (the
  visible grazing corners found so far, the border lattice points where an obstacle edge
  meets the window's border, the window's corners, the axes and the node's tangent cone): a
  ray's first hit can only slide out of the window, or jump, at one of them, so all rays of
  one interval leave the window or none does, and one ray per interval (plus one through a
  grazing corner between two closed intervals, for lines that pass exactly between two
  corners) decides which directions stay open. The next ring is searched only inside the
  open cones, row by row, and only for the items whose tangent lines can point that way
  (corners by occupied quadrant, arc vertices by their pi/8 class); a ray or candidate in an
  open interval is tested only beyond the previous window, which its direction already
  crossed freely. The search stops when nothing is open. Visibility lists are cached per
  node and computed for up to 256 nodes at once (the top of the open list, then the nodes
  around the expanded one), so repeated queries on a map get faster.
* **taut paths**: a shortest path turns towards the obstacle it wraps at every node, so
  successors on the other side of the arriving line are skipped.
* **heuristic**: ``max(straight line, (D - 3) / κ - grow)`` with ``D`` the distance on the
  8-connected graph of lattice points (unit edges beside a free cell, diagonals of free cells,
  pinch points removed) from the goal's cell, one ``scipy`` Dijkstra per query, and
  ``κ = sqrt(4 - 2 sqrt 2)`` the largest ratio of an octile to a straight length: a free segment
  between lattice points has a lattice path of octile length along the cells it crosses, so
  ``D / κ`` never exceeds the any-angle distance (3 cells cover the goal's own cell). A* with
  this admissible heuristic (re-opening nodes when a shorter path appears) is exact.

Tolerances: coordinates within ``1e-9`` cell of a grid line count as on it (touching); the
separating-axis tests accept touching within ``1e-9`` cell. ``grid_shortest_path`` falls back
to the shapely oracle for a radius of 0.49 cell or more, or when the world also has shapes.
"""

from wolfnav.planners.grid_oracle.search import (
    GridAnyAngle,
    anyangle_graph,
    anyangle_length,
    grid_anyangle,
    grid_shortest_path,
)
from wolfnav.world.maps.octile import OctileGraph, octile_length, octile_lengths

__all__ = [
    "GridAnyAngle",
    "OctileGraph",
    "anyangle_graph",
    "anyangle_length",
    "grid_anyangle",
    "grid_shortest_path",
    "octile_length",
    "octile_lengths",
]
