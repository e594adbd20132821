"""ROS map_server maps: a ``map.yaml`` metadata file and the PGM/PNG image it names.

Semantics follow ROS 1 ``map_server`` (image_loader.cpp) and Nav2 ``nav2_map_server``
(map_io.cpp); where they differ the Nav2 behaviour is used (``docs/real-maps-formats.md``):

* the grey value ``x`` of a pixel (0..255 scale) is the mean of its colour channels; in
  ``trinary`` mode an alpha channel is averaged in as a fourth channel (opacity).
* ``p = (255 - x) / 255`` (``p = x / 255`` with ``negate``): occupied if ``p > occupied_thresh``,
  free if ``p < free_thresh``, otherwise undecided; the comparisons are strict.
* ``scale``: a pixel that is not fully opaque is unknown; undecided pixels get the value
  ``rint(100 (p - free) / (occupied - free))``.
* ``raw``: the value is ``round(x)`` (``negate`` is ignored, as in Nav2); values outside 0..100
  are unknown. The boolean grid reads a raw value ``v`` as ``p = v / 100`` with the same
  thresholds.

Undecided cells (trinary −1, scale intermediate values, raw −1 or intermediate values) form
``grid.unknown`` and become occupied (default) or free by the ``unknown`` rule.
The image's top row is the largest y: it becomes the last grid row.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any, Literal

import numpy as np
import yaml

from wolfnav.errors import MapError, ParameterError
from wolfnav.world._util import StrictLoader, fmt
from wolfnav.world.maps._io import read_bytes
from wolfnav.world.maps.grid import OccupancyGrid
from wolfnav.world.maps.image import RasterImage, decode_image

__all__ = ["MAP_MODES", "UNKNOWN_RULES", "read_ros_map"]

MAP_MODES = ("trinary", "scale", "raw")
UNKNOWN_RULES = ("occupied", "free")
_MAX_YAML_BYTES = 1 << 20

# classes of the lookup table
_FREE, _OCCUPIED, _UNDECIDED = 0, 1, 2


def _load_yaml(data: bytes, label: str) -> tuple[dict[str, Any], dict[str, int]]:
    """The top-level mapping and the 1-based line of each of its keys."""
    if len(data) > _MAX_YAML_BYTES:
        raise MapError(f"{label}: {len(data)} bytes is too large for a map.yaml")
    loader = None
    try:
        loader = StrictLoader(data)
        node = loader.get_single_node()
        doc = None if node is None else loader.construct_document(node)
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark or err.context_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""
        problem = err.problem or err.context or "syntax error"
        raise MapError(f"{label}: {where}invalid YAML: {problem}") from None
    except yaml.YAMLError as err:
        raise MapError(f"{label}: invalid YAML: {str(err).splitlines()[0]}") from None
    except RecursionError:
        raise MapError(f"{label}: invalid YAML: nested too deeply") from None
    except Exception as err:
        raise MapError(f"{label}: invalid YAML: {type(err).__name__}: {err}") from None
    finally:
        if loader is not None:
            loader.dispose()
    if not isinstance(doc, dict):
        got = "an empty file" if doc is None else f"a {type(doc).__name__}"
        raise MapError(
            f"{label}: expected a mapping with the fields image, resolution, origin, negate, "
            f"occupied_thresh and free_thresh, got {got}"
        )
    lines: dict[str, int] = {}
    for key, _ in node.value:
        if isinstance(key, yaml.ScalarNode) and isinstance(key.value, str):
            lines.setdefault(key.value, key.start_mark.line + 1)
    return doc, lines


class _Fields:
    """Typed access to the YAML fields with MapErrors naming the file, line and field."""

    def __init__(self, doc: dict[str, Any], lines: dict[str, int], label: str) -> None:
        self.doc = doc
        self.lines = lines
        self.label = label

    def fail(self, key: str, message: str) -> MapError:
        line = self.lines.get(key)
        where = f"line {line}: " if line is not None else ""
        return MapError(f"{self.label}: {where}field '{key}': {message}")

    def get(self, key: str, expected: str) -> Any:
        if key not in self.doc:
            raise MapError(f"{self.label}: missing required field '{key}'; expected {expected}")
        return self.doc[key]

    def number(self, key: str, value: Any, expected: str) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.fail(key, f"expected {expected}, got {fmt(value)}")
        number = float(value)
        if not math.isfinite(number):
            raise self.fail(key, f"expected {expected}, got {fmt(value)}")
        return number


def _parse_fields(fields: _Fields) -> dict[str, Any]:
    image = fields.get("image", "the image file name")
    if not isinstance(image, str) or not image.strip():
        raise fields.fail("image", f"expected an image file name, got {fmt(image)}")
    res = fields.number("resolution", fields.get("resolution", "metres per pixel"), "a number")
    if res <= 0.0:
        raise fields.fail("resolution", f"expected a positive number of metres, got {fmt(res)}")
    origin = fields.get("origin", "[x, y, yaw]")
    if not isinstance(origin, list) or len(origin) != 3:
        raise fields.fail("origin", f"expected [x, y, yaw] (3 numbers), got {fmt(origin)}")
    ox, oy, yaw = (fields.number("origin", v, "[x, y, yaw] (3 finite numbers)") for v in origin)
    if abs(yaw) > 1e-12:
        raise fields.fail(
            "origin", f"unsupported yaw {fmt(yaw)}: rotated maps are not supported; expected 0"
        )
    negate = fields.get("negate", "0 or 1")
    if negate not in (0, 1) or isinstance(negate, float):
        raise fields.fail("negate", f"expected 0, 1, true or false, got {fmt(negate)}")
    thresholds = {}
    for key in ("occupied_thresh", "free_thresh"):
        value = fields.number(key, fields.get(key, "a number in [0, 1]"), "a number in [0, 1]")
        if not 0.0 <= value <= 1.0:
            raise fields.fail(key, f"expected a number in [0, 1], got {fmt(value)}")
        thresholds[key] = value
    if not thresholds["free_thresh"] < thresholds["occupied_thresh"]:
        raise fields.fail(
            "free_thresh",
            f"expected free_thresh < occupied_thresh, got {fmt(thresholds['free_thresh'])} >= "
            f"{fmt(thresholds['occupied_thresh'])}",
        )
    mode = fields.doc.get("mode", "trinary")
    if mode not in MAP_MODES or not isinstance(mode, str):
        raise fields.fail("mode", f"expected one of trinary, scale, raw, got {fmt(mode)}")
    return {
        "image": image,
        "resolution": res,
        "origin": (ox, oy),
        "negate": bool(negate),
        "occupied_thresh": thresholds["occupied_thresh"],
        "free_thresh": thresholds["free_thresh"],
        "mode": mode,
    }


def classify(
    img: RasterImage, mode: str, negate: bool, occupied_thresh: float, free_thresh: float
) -> tuple[np.ndarray, np.ndarray]:
    """ROS values (int8, -1 / 0..100) and classes (free 0, occupied 1, undecided 2) per pixel.

    Both are in image layout (row 0 at the top). Computed with lookup tables over the
    possible channel sums, so the per-pixel work is two integer gathers.
    """
    colour = img.colour
    channels = colour.shape[2]
    total = colour.sum(axis=2)
    if mode == "trinary" and img.alpha is not None:
        total = total * (3 // channels) + img.alpha
        parts = 4
    else:
        parts = channels
    levels = parts * img.maxval
    x = np.arange(levels + 1, dtype=np.float64) * 255.0 / levels
    p = x / 255.0 if negate else (255.0 - x) / 255.0
    if mode == "raw":
        raw = np.floor(x + 0.5)
        valid = raw <= 100.0
        value = np.where(valid, raw, -1.0)
        prob = raw / 100.0
        cls = np.where(
            valid & (prob > occupied_thresh),
            _OCCUPIED,
            np.where(valid & (prob < free_thresh), _FREE, _UNDECIDED),
        )
    else:
        occ = p > occupied_thresh
        free = p < free_thresh
        cls = np.where(occ, _OCCUPIED, np.where(free, _FREE, _UNDECIDED))
        if mode == "scale":
            mid = np.rint((p - free_thresh) / (occupied_thresh - free_thresh) * 100.0)
            value = np.where(occ, 100.0, np.where(free, 0.0, np.clip(mid, 0.0, 100.0)))
        else:
            value = np.where(occ, 100.0, np.where(free, 0.0, -1.0))
    values = value.astype(np.int8)[total]
    classes = cls.astype(np.uint8)[total]
    if mode == "scale" and img.alpha is not None:
        see_through = img.alpha < img.maxval
        values[see_through] = -1
        classes[see_through] = _UNDECIDED
    return values, classes


def read_ros_map(
    yaml_path: str | os.PathLike[str],
    *,
    unknown: Literal["occupied", "free"] = "occupied",
) -> OccupancyGrid:
    """Read a ROS map_server map (``map.yaml`` and its PGM/PNG/BMP image).

    ``unknown`` decides what the undecided cells become in ``grid.occupied``: ``"occupied"``
    (default: an unexplored cell may hide a wall, so neither the oracle nor the collision check
    may pass through it) or ``"free"``. ``grid.unknown`` keeps the mask either way and
    ``grid.values`` the ROS ``OccupancyGrid.data`` numbers.
    """
    if unknown not in UNKNOWN_RULES:
        raise ParameterError(f"unknown: expected 'occupied' or 'free', got {unknown!r}")
    path = Path(yaml_path)
    label = str(path)
    doc, lines = _load_yaml(read_bytes(path, "a ROS map_server map.yaml file"), label)
    fields = _Fields(doc, lines, label)
    meta = _parse_fields(fields)
    try:
        image_path = Path(meta["image"])
        if not image_path.is_absolute():
            image_path = path.parent / image_path
        data = read_bytes(image_path, "a PGM, PNG or BMP image")
    except MapError as err:
        raise fields.fail("image", str(err)) from None
    except (ValueError, OSError) as err:
        raise fields.fail("image", f"invalid image path {fmt(meta['image'])} ({err})") from None
    img = decode_image(data, str(image_path))
    values, classes = classify(
        img, meta["mode"], meta["negate"], meta["occupied_thresh"], meta["free_thresh"]
    )
    undecided = classes[::-1] == _UNDECIDED
    occupied = classes[::-1] == _OCCUPIED
    if unknown == "occupied":
        occupied |= undecided
    return OccupancyGrid(
        occupied=np.ascontiguousarray(occupied),
        resolution=meta["resolution"],
        origin=meta["origin"],
        unknown=np.ascontiguousarray(undecided),
        values=np.ascontiguousarray(values[::-1]),
        source=label,
    )
