"""Image decoding for ROS map_server maps: Netpbm (PGM/PPM, own reader) and PNG/BMP (Pillow).

Netpbm files (``P2``/``P5`` grey, ``P3``/``P6`` colour; 8-bit, or 16-bit big-endian when
``maxval > 255``) are read here with NumPy so the values do not depend on the Pillow version;
PNG and BMP go through Pillow. Every failure is a MapError naming the image file.
"""

from __future__ import annotations

import io
import re
import warnings
from dataclasses import dataclass

import numpy as np
from PIL import Image

from wolfnav.errors import MapError
from wolfnav.world.maps._io import MAX_CELLS, show

__all__ = ["RasterImage", "decode_image"]

_SEP = re.compile(rb"(?:\s|#[^\r\n]*)*")
_NUM = re.compile(rb"[0-9]+")
_NETPBM = {b"P2": (1, False), b"P3": (3, False), b"P5": (1, True), b"P6": (3, True)}
_PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@dataclass(frozen=True, eq=False)
class RasterImage:
    """Decoded pixels: ``colour`` ``(H, W, C)`` (C = 1 grey or 3 RGB), ``alpha`` ``(H, W)`` or
    ``None``, all integers in ``0 .. maxval``; row 0 is the top of the image."""

    colour: np.ndarray
    alpha: np.ndarray | None
    maxval: int


def _check_size(width: int, height: int, label: str) -> None:
    if width < 1 or height < 1:
        raise MapError(f"{label}: image size {width} x {height}: expected at least 1 x 1 pixels")
    if width * height > MAX_CELLS:
        raise MapError(
            f"{label}: image size {width} x {height} has more than the {MAX_CELLS} pixels accepted"
        )


def _netpbm(data: bytes, label: str) -> RasterImage:
    channels, binary = _NETPBM[data[:2]]
    pos = 2
    values: list[int] = []
    for name in ("width", "height", "maxval"):
        sep = _SEP.match(data, pos)
        if sep is None or sep.end() == pos:
            raise MapError(f"{label}: Netpbm header field '{name}': expected whitespace before it")
        pos = sep.end()
        num = _NUM.match(data, pos)
        if num is None or num.end() - num.start() > 6:
            got = show(data[pos : pos + 12]) if pos < len(data) else "end of file"
            raise MapError(
                f"{label}: Netpbm header field '{name}': expected a number of at most 6 "
                f"digits, got {got}"
            )
        values.append(int(num.group()))
        pos = num.end()
    width, height, maxval = values
    _check_size(width, height, label)
    if not 1 <= maxval <= 65535:
        raise MapError(f"{label}: Netpbm header field 'maxval': expected 1..65535, got {maxval}")
    if pos >= len(data) or data[pos : pos + 1] not in (b" ", b"\t", b"\n", b"\r", b"\v", b"\f"):
        raise MapError(f"{label}: Netpbm header: expected one whitespace byte after 'maxval'")
    pos += 1
    count = width * height * channels
    if binary:
        dtype = np.dtype(">u2") if maxval > 255 else np.dtype(np.uint8)
        need = count * dtype.itemsize
        if len(data) - pos < need:
            raise MapError(
                f"{label}: truncated pixel data: expected {need} bytes for {width} x {height} "
                f"pixels, found {len(data) - pos}"
            )
        samples = np.frombuffer(data, dtype=dtype, count=count, offset=pos).astype(np.int64)
    else:
        tokens = data[pos:].split(maxsplit=count)[:count]
        if len(tokens) < count:
            raise MapError(
                f"{label}: truncated pixel data: expected {count} numbers for {width} x "
                f"{height} pixels, found {len(tokens)}"
            )
        arr = np.array(tokens)
        digits = np.char.isdigit(arr) & (np.char.str_len(arr) <= 6)
        if not digits.all():
            k = int(np.argmin(digits))
            raise MapError(
                f"{label}: pixel value {k}: expected a number, got {show(bytes(tokens[k]))}"
            )
        samples = arr.astype(np.int64)
    over = samples > maxval
    if over.any():
        k = int(np.argmax(over))
        row, col = divmod(k // channels, width)
        raise MapError(
            f"{label}: pixel (row {row}, column {col}) has value {int(samples[k])}, more than "
            f"maxval {maxval}"
        )
    return RasterImage(samples.reshape(height, width, channels), None, maxval)


def _pillow(data: bytes, label: str) -> RasterImage:
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            with Image.open(io.BytesIO(data), formats=["PNG", "BMP"]) as img:
                _check_size(img.width, img.height, label)
                img.load()
                mode = img.mode
                if mode == "P" or mode == "PA":
                    img = img.convert(
                        "RGBA" if "transparency" in img.info or mode == "PA" else "RGB"
                    )
                elif mode == "1":
                    img = img.convert("L")
                elif mode in ("I;16", "I;16B", "I;16L", "I;16N"):
                    img = img.convert("I")
                mode = img.mode
                pixels = np.asarray(img)
    except MapError:
        raise
    except Exception as err:
        raise MapError(f"{label}: cannot decode the image ({type(err).__name__}: {err})") from None
    maxval = 255
    if mode == "L":
        colour, alpha = pixels[:, :, None], None
    elif mode == "LA":
        colour, alpha = pixels[:, :, :1], pixels[:, :, 1]
    elif mode == "RGB":
        colour, alpha = pixels, None
    elif mode == "RGBA":
        colour, alpha = pixels[:, :, :3], pixels[:, :, 3]
    elif mode == "I":
        if pixels.size and (pixels.min() < 0 or pixels.max() > 65535):
            raise MapError(f"{label}: 32-bit grey values outside 0..65535 are not supported")
        colour, alpha, maxval = pixels[:, :, None], None, 65535
    else:
        raise MapError(
            f"{label}: unsupported image mode {mode!r}; expected grey, grey+alpha, RGB or RGBA"
        )
    colour = np.asarray(colour, dtype=np.int64)
    alpha = None if alpha is None else np.asarray(alpha, dtype=np.int64)
    return RasterImage(colour, alpha, maxval)


def decode_image(data: bytes, label: str) -> RasterImage:
    """Decode PGM/PPM (``P2``, ``P3``, ``P5``, ``P6``), PNG or BMP bytes."""
    if data[:2] in _NETPBM:
        return _netpbm(data, label)
    if data.startswith(_PNG_MAGIC) or data.startswith(b"BM"):
        return _pillow(data, label)
    raise MapError(
        f"{label}: unsupported image format (starts with {show(data[:8])}); expected PGM "
        f"(P5 or P2), PPM (P6 or P3), PNG or BMP"
    )
