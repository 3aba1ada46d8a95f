"""Plain (ASCII) Netpbm images, P1 / P2 / P3, rewritten as their raw forms P4 / P5 / P6.

Pillow reads the plain forms a number at a time, in a loop no budget can stop (a 4000 x 4000
P2 PGM took 11.8 s, in an interface job whose Cancel cannot reach it); the raw forms it reads at
once. :func:`plain_to_raw` parses the header, then the numbers a chunk of text at a time into
one numpy array (2 bytes a value; the same file in 3 s), checking the deadline and Cancel
between chunks (:func:`planner.budget.check`), and writes the same image raw, so Pillow decodes
the same pixels (docs/security.md). A value above the header's maximum is refused, as Pillow
refuses it in a plain file.

>>> raw = plain_to_raw(b"P2\\n# a comment\\n3 1\\n15\\n0 7 15\\n", "map")
>>> raw
b'P5\\n3 1\\n15\\n\\x00\\x07\\x0f'
>>> plain_size(b"P1 2 2 0110")
(2, 2)
"""

from __future__ import annotations

import re
import warnings

import numpy as np

from planner.budget import check
from planner.errors import MapError

RAW = {b"P1": b"P4", b"P2": b"P5", b"P3": b"P6"}
"""The raw form of each plain form."""
CHANNELS = {b"P1": 1, b"P2": 1, b"P3": 3}
CHUNK = 1 << 20
"""Bytes of text parsed at a time."""
_NUMBER = re.compile(rb"(?:\s|#[^\r\n]*)*(\d{1,9})(?!\d)")
_BITS = np.zeros(256, dtype=bool)
_BITS[list(b"01 \t\n\r\v\f")] = True


def is_plain(data: bytes) -> bool:
    """Whether ``data`` starts as a plain PBM, PGM or PPM file."""
    return data[:2] in RAW


def _header(data: bytes, what: str) -> tuple[list[int], int]:
    """Width, height (and the maximum value, except in P1), and where the raster starts."""
    numbers, pos = [], 2
    for _ in range(2 if data[:2] == b"P1" else 3):
        match = _NUMBER.match(data, pos)
        if match is None:
            raise MapError(what, "image", "not a readable image (a broken plain Netpbm header)")
        numbers.append(int(match.group(1)))
        pos = match.end()
    if len(numbers) == 3 and not 0 < numbers[2] < 65536:
        raise MapError(what, "image", f"not a readable image (the maximum value {numbers[2]} is not 1 … 65535)")
    return numbers, pos


def plain_size(data: bytes, what: str = "image") -> tuple[int, int]:
    """(width, height) from a plain Netpbm header, before anything else is read."""
    numbers, _ = _header(data, what)
    return numbers[0], numbers[1]


def plain_to_raw(data: bytes, what: str) -> bytes:
    """The plain Netpbm file ``data`` as the same image in the raw form."""
    magic = data[:2]
    numbers, pos = _header(data, what)
    width, height = numbers[0], numbers[1]
    count = width * height * CHANNELS[magic]
    if magic == b"P1":
        text = np.frombuffer(data, dtype=np.uint8, offset=pos)
        if not _BITS[text].all():
            raise MapError(what, "image", "corrupt plain PBM image (a character that is neither a bit nor a space)")
        bits = text[(text == ord("0")) | (text == ord("1"))][:count] - ord("0")
        if len(bits) < count:
            raise MapError(what, "image", f"truncated plain PBM image ({len(bits)} of {count} pixels)")
        return b"P4\n%d %d\n" % (width, height) + np.packbits(bits.reshape(height, width), axis=1).tobytes()
    values = _numbers(data, pos, count, numbers[2], what)
    raster = values.astype(">u1" if numbers[2] < 256 else ">u2").tobytes()
    return RAW[magic] + b"\n%d %d\n%d\n" % (width, height, numbers[2]) + raster


def _numbers(data: bytes, pos: int, count: int, maxval: int, what: str) -> np.ndarray:
    """The first ``count`` whitespace-separated numbers from ``pos`` on, each at most ``maxval``."""
    out = np.empty(count, dtype=np.uint16)
    filled = 0
    while filled < count and pos < len(data):
        check("pixels", 0)
        end = min(pos + CHUNK, len(data))
        if end < len(data):  # end the chunk after a space, not inside a number
            cut = max(data.rfind(space, pos, end) for space in (b" ", b"\n", b"\r", b"\t"))
            if cut < 0:
                raise MapError(what, "image", f"corrupt plain Netpbm image ({CHUNK:,} bytes without a space)")
            end = cut + 1
        text = data[pos:end]
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("error")  # numpy warns, and stops, where a number is broken
                chunk = np.fromstring(text, dtype=np.int64, sep=" ") if text.strip() else np.zeros(0, np.int64)
        except (ValueError, DeprecationWarning):
            raise MapError(what, "image", "corrupt plain Netpbm image (something other than numbers in its pixels)") from None
        if len(chunk) and (chunk.min() < 0 or chunk.max() > maxval):
            raise MapError(what, "image", f"corrupt plain Netpbm image (a value outside 0 … {maxval})")
        take = min(len(chunk), count - filled)
        out[filled : filled + take] = chunk[:take]
        filled += take
        pos = end
    if filled < count:
        raise MapError(what, "image", f"truncated plain Netpbm image ({filled} of {count} values)")
    return out
