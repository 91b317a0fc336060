"""Images as grids: PGM (8/16 bit, binary and plain, parsed here) and whatever Pillow opens.

Images store their top row first, so their rows are flipped: image row 0 becomes the grid's
last row, and world y grows upwards as in ROS. Malformed files raise
:class:`polyplan.InvalidMapError` naming the file (and, for PGM headers, the line).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np

from polyplan.core import check_choice, check_flag, check_number, option_error
from polyplan.errors import InvalidMapError
from polyplan.io.files import PathLike, is_uint, read_bytes, where

__all__ = ["check_thresholds", "decode_image", "encode_image", "free_pixels", "load_grey"]


_WHITESPACE = b" \t\r\n\v\f"


def _read_pgm(path: Path, data: bytes) -> tuple[np.ndarray, int]:
    """Grey values (rows, cols) of a binary (P5) or plain (P2) PGM file, and its maxval."""
    magic = data[:2]
    n = len(data)
    pos, line = 2, 1
    header = []
    what = ("width", "height", "maximum grey value")
    while len(header) < 3:
        while pos < n:
            ch = data[pos:pos + 1]
            if ch == b"#":
                end = data.find(b"\n", pos)
                pos = n if end < 0 else end
            elif ch in _WHITESPACE:
                line += ch == b"\n"
                pos += 1
            else:
                break
        if pos >= n:
            raise InvalidMapError(
                f"{where(path, line)}: the PGM header ends before the {what[len(header)]}"
            )
        start = pos
        while pos < n and data[pos:pos + 1] not in _WHITESPACE and data[pos:pos + 1] != b"#":
            pos += 1
        token = data[start:pos]
        if not token.isdigit():
            raise InvalidMapError(
                f"{where(path, line)}: expected the PGM {what[len(header)]} (a whole "
                f"number), got {token[:20].decode('latin-1')!r}"
            )
        header.append(int(token))
    width, height, maxval = header
    if not 0 < maxval < 65536:
        raise InvalidMapError(
            f"{where(path, line)}: the PGM maximum grey value must be 1..65535, got {maxval}"
        )
    if magic == b"P5":
        # Exactly one whitespace byte separates the header from the raster.
        if pos >= n or data[pos:pos + 1] not in _WHITESPACE:
            raise InvalidMapError(
                f"{where(path, line)}: expected one whitespace byte after the PGM maximum "
                "grey value"
            )
        pos += 1
        size = 2 if maxval > 255 else 1
        need = width * height * size
        raster = data[pos:pos + need]
        if len(raster) < need:
            raise InvalidMapError(
                f"{where(path)}: the PGM raster after the header (line {line}) holds "
                f"{len(raster)} bytes, expected {need} ({width} x {height} pixels of {size} "
                "byte(s)); the file is truncated"
            )
        values = np.frombuffer(raster, ">u2" if size == 2 else np.uint8)
        if values.max(initial=0) > maxval:
            raise InvalidMapError(
                f"{where(path)}: the PGM raster holds grey values above the maximum "
                f"{maxval} given in the header (line {line})"
            )
    else:
        text = re.sub(r"#[^\n]*", " ", data[pos:].decode("latin-1"))
        tokens = text.split()
        need = width * height
        if len(tokens) < need:
            raise InvalidMapError(
                f"{where(path, line + text.rstrip().count(chr(10)))}: the plain PGM holds "
                f"{len(tokens)} grey values, expected {need} ({width} x {height}); the file is "
                "truncated"
            )
        tokens = tokens[:need]
        if all(is_uint(t) for t in tokens):
            values = np.array([int(t) for t in tokens], np.int64)
        else:
            values = np.full(1, maxval + 1)
        if values.max(initial=0) > maxval:
            # Find the offending value again, this time with its line.
            for k, m in enumerate(re.finditer(r"\S+", text)):
                if k >= need:  # pragma: no cover - the values before were all fine
                    break
                tok = m.group()
                if not is_uint(tok) or int(tok) > maxval:
                    at = line + text.count("\n", 0, m.start())
                    raise InvalidMapError(
                        f"{where(path, at)}: grey value {tok[:20]!r} is not a whole number "
                        f"in 0..{maxval}"
                    )
    return np.asarray(values).reshape(height, width), maxval


def load_grey(path: Path, data: bytes, *, average: bool
               ) -> tuple[np.ndarray, np.ndarray | None]:
    """Grey values scaled to [0, 1] (rows, cols) in image order (top row first), and the
    alpha channel in [0, 1] when the image has one.

    PGM files are parsed here (8 and 16 bit, P5 and P2); anything else is opened with
    Pillow. ``average`` turns colour into grey by the mean of the channels (what ROS
    map_server does) instead of Pillow's luma weights.
    """
    if data[:2] in (b"P5", b"P2") and data[2:3] in _WHITESPACE:
        values, maxval = _read_pgm(path, data)
        return values.astype(np.float64) / maxval, None
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(path) as img:
            img.load()
            mode = img.mode
            alpha = None
            if mode in ("RGBA", "LA", "PA") or (mode == "P" and "transparency" in img.info):
                alpha = np.asarray(img.convert("RGBA"))[..., 3].astype(np.float64) / 255.0
            if mode.startswith("I;16") or mode == "I":
                grey = np.asarray(img, dtype=np.float64) / 65535.0
            elif mode == "F":
                grey = np.asarray(img, dtype=np.float64)
            elif average and mode not in ("L", "1", "LA"):
                grey = np.asarray(img.convert("RGB"), dtype=np.float64).mean(axis=2) / 255.0
            else:
                grey = np.asarray(img.convert("L"), dtype=np.float64) / 255.0
    # Pillow reports a broken chunk as a SyntaxError.
    except (OSError, UnidentifiedImageError, ValueError, SyntaxError,
            Image.DecompressionBombError) as exc:
        raise InvalidMapError(f"{where(path)}: cannot read the image: {exc}") from exc
    return np.clip(grey, 0.0, 1.0), alpha


def free_pixels(grey: np.ndarray, *, negate: bool, occupied_thresh: float,
                free_thresh: float, unknown_blocked: bool = True) -> np.ndarray:
    """ROS map_server's trinary rule: which pixels (grey values in [0, 1]) are free.

    The occupancy probability is ``p = 1 - v`` (``p = v`` with ``negate``); a pixel is free
    when ``p < free_thresh``, occupied when ``p > occupied_thresh``, and unknown between
    (free only with ``unknown_blocked=False``). The one home of the rule, for
    :func:`decode_image` and :func:`gridbridge.io.ros.decode_ros`.
    """
    occupancy = grey if negate else 1.0 - grey
    if unknown_blocked:
        return occupancy < free_thresh
    return occupancy <= occupied_thresh


def check_thresholds(occupied_thresh: Any, free_thresh: Any) -> tuple[float, float]:
    """The two ROS thresholds, checked: ``0 <= free_thresh <= occupied_thresh <= 1``."""
    occ = check_number("occupied_thresh", occupied_thresh, minimum=0)
    if occ > 1:
        raise option_error("occupied_thresh", "a number in [0, 1]", occupied_thresh)
    free = check_number("free_thresh", free_thresh, minimum=0)
    if free > occ:
        raise option_error("free_thresh", f"a number in [0, occupied_thresh = {occ}]",
                           free_thresh)
    return occ, free


def decode_image(path: PathLike, *, negate: bool = False, occupied_thresh: float = 0.65,
                 free_thresh: float = 0.196, unknown: str = "blocked") -> np.ndarray:
    """The blocked cells of an image (PNG, PGM, BMP, ... anything Pillow opens), read by
    ROS map_server's rule (what :func:`gridbridge.read_image` reads).

    Colour is turned into grey by the mean of the channels (as map_server does), grey
    values are scaled to [0, 1] (16-bit images by their maximum), and each pixel's
    occupancy ``p = 1 - v`` (``v`` with ``negate``) is compared with the thresholds, as in
    :func:`gridbridge.io.ros.decode_ros`: free when ``p < free_thresh``, occupied when
    ``p > occupied_thresh``, unknown between (map_saver's grey 205 is unknown). The alpha
    channel is ignored. The image's top row becomes the grid's last row, so that y grows
    upwards.

    Parameters
    ----------
    path : str or Path
    negate : bool, default False
        Bright is occupied (``p = v``).
    occupied_thresh, free_thresh : float, default 0.65 and 0.196
        ROS map_server's thresholds (map_saver's defaults), ``0 <= free <= occupied <= 1``.
    unknown : {"blocked", "free"}, default "blocked"
        Whether unknown pixels are blocked (a planner must not count on unmapped space) or
        free.

    Returns
    -------
    bool ndarray of shape (rows, cols)
        In grid order: the image's bottom row first.

    Raises
    ------
    InvalidMapError
        When the file cannot be read or is no image Pillow knows.
    InvalidOptionError
        For thresholds outside [0, 1] or in the wrong order, or another ``unknown``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> import numpy as np
    >>> from PIL import Image
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "map.png"
    >>> Image.fromarray(np.array([[0, 254, 205], [254, 254, 40]], np.uint8)).save(path)
    >>> decode_image(path).astype(int).tolist()
    [[0, 0, 1], [1, 0, 1]]
    >>> decode_image(path, unknown="free").astype(int).tolist()
    [[0, 0, 1], [1, 0, 0]]
    """
    negate = check_flag("negate", negate)
    occ, free = check_thresholds(occupied_thresh, free_thresh)
    unknown = check_choice("unknown", unknown, ("blocked", "free"))
    p, data = read_bytes(path, "image")
    grey, _ = load_grey(p, data, average=True)
    keep = free_pixels(grey, negate=negate, occupied_thresh=occ, free_thresh=free,
                       unknown_blocked=unknown == "blocked")
    return (~keep)[::-1].copy()


def encode_image(blocked: np.ndarray, path: PathLike) -> Path:
    """Write blocked cells as an 8-bit greyscale image, free white (255) and blocked black
    (0), the last row on top; the format follows the file name's suffix (``.png``, ...)."""
    from PIL import Image

    p = Path(path)
    pixels = np.where(blocked[::-1], 0, 255).astype(np.uint8)
    try:
        Image.fromarray(pixels, mode="L").save(p)
    except (OSError, ValueError, KeyError) as exc:
        raise InvalidMapError(f"cannot write image {p}: {exc}") from exc
    return p
