"""Occupancy maps: a map image plus its ROS map_server YAML, in the map frame of docs/design/contracts.md.

A map is a grid of pixels, each *occupied*, *free* or *unknown*, read with map_server's rules
(ROS ``map_server`` / Nav2 ``nav2_map_server``): the pixel's shade is the mean of its colour
channels (in ``trinary`` mode an alpha channel is averaged in too), ``occ = (255 - shade) / 255``
(``shade / 255`` with ``negate``); ``occ > occupied_thresh`` is occupied, ``occ < free_thresh`` is
free, anything else unknown. ``scale`` mode makes a not fully opaque pixel unknown; ``raw`` mode
takes the pixel value as the occupancy percentage (0 … 100; above 100 is unknown) and applies the
same two thresholds to it. Arrays have row 0 at the top, as the image.

Coordinates (docs/design/contracts.md, "Coordinates"): metres, x right, y up; ``origin`` is the world
position of the image's lower-left corner; pixel (u, v) has its centre at
``x = origin_x + (u + 0.5)·res``, ``y = origin_y + (H - v - 0.5)·res``.

>>> m = map_from_array(np.array([[0, 254], [254, 254]], dtype=np.uint8), resolution=0.5)
>>> m.occupied.tolist(), m.size_m
([[True, False], [False, False]], (1.0, 1.0))
>>> m.pixel_to_world(0, 0)
(0.25, 0.75)
"""

from __future__ import annotations

import hashlib
import io
import math
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any, Literal

import numpy as np
import yaml
from PIL import Image, UnidentifiedImageError
from scipy import ndimage

from planner.errors import MapError, PlannerError
from planner.maps import netpbm
from planner.maps.files import roadmap_path
from planner.roadmap import MAX_COORDINATE, Roadmap
from planner.io.reading import read_bounded

BYTES_PER_PIXEL = 25
"""Memory that a map and its distance field cost per image pixel (measured on 2026-12-25: a
20 MP greyscale PNG peaked at 537 MB resident with its distance field, 242 MB without)."""
MAX_PIXELS = 20_000_000
"""Larger images are refused before they are decoded: 20 MP cost about 500 MB
(:data:`BYTES_PER_PIXEL`); the largest real map we know is ~2 MP. It also stops decompression
bombs (a 48 KB PNG of 7071 x 7071 pixels)."""

ROWS_AT_ONCE = 256
"""Rows of the distance field computed at a time (bounds its temporary arrays)."""

MAX_FILE_BYTES = 256 * 1024 * 1024
MAX_YAML_BYTES = 64 * 1024
"""A map_server YAML is a few lines (the bundled ones about 150 bytes); a larger one is refused
before it is parsed (an 18 MB one kept a job busy for minutes)."""
MAX_RESOLUTION = 1000.0
"""The largest resolution, metres per pixel (a kilometre: ``1e308`` would overflow the areas
and distances computed from it)."""
MAX_NAME = 255
"""The longest image name a map YAML may give (a file name's limit on Linux)."""
DEFAULT_RESOLUTION = 0.01
"""Metres per pixel of a bare image without a roadmap file (docs/design/contracts.md, "Map")."""

IMAGE_FORMATS = ("PNG", "JPEG", "PPM")
"""Pillow's names for PNG, JPEG and the Netpbm family (PGM/PPM/PBM)."""

SIXTEEN_BIT = ("I;16", "I;16B", "I;16L", "I")
"""Pillow's modes for 16-bit greyscale PNG and PGM; their values are scaled to 0 … 255."""

Mode = Literal["trinary", "scale", "raw"]


@dataclass(frozen=True, eq=False)
class OccupancyMap:
    """A map image classified into occupied / free / unknown pixels, with its place in the world.

    ``image`` is the picture to show (uint8, ``L`` greyscale (H, W) or RGB (H, W, 3), row 0 at
    the top); ``occupied``, ``free`` and ``unknown`` are (H, W) boolean arrays that partition the
    pixels. ``source`` is the file that was opened (the YAML, or the bare image; ``None`` for
    uploaded bytes; its roadmap file is ``roadmap_path(source)``), ``image_name`` the image
    file's name and ``sha256`` the hash of the image file's bytes.
    """

    image: np.ndarray
    resolution: float
    origin: tuple[float, float]
    occupied: np.ndarray
    free: np.ndarray
    unknown: np.ndarray
    source: Path | None = None
    image_name: str = ""
    sha256: str = ""
    yaw: float = 0.0
    """The YAML origin's yaw: the plan's coordinates are this image frame; the ROS ``map`` frame
    is it turned by ``yaw`` about ``origin`` (:mod:`robot_link.frame`)."""

    @property
    def width(self) -> int:
        """Image width W in pixels (columns u = 0 … W-1)."""
        return int(self.occupied.shape[1])

    @property
    def height(self) -> int:
        """Image height H in pixels (rows v = 0 … H-1, row 0 at the top)."""
        return int(self.occupied.shape[0])

    @property
    def size_m(self) -> tuple[float, float]:
        """(width, height) of the map in metres."""
        return (self.width * self.resolution, self.height * self.resolution)

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """(x_min, y_min, x_max, y_max) of the image's area in the world, metres."""
        ox, oy = self.origin
        w, h = self.size_m
        return (ox, oy, ox + w, oy + h)

    def pixel_to_world(self, u: Any, v: Any) -> tuple[Any, Any]:
        """World position (x, y) of pixel (u, v)'s centre; works on numbers and numpy arrays."""
        x = self.origin[0] + (np.asarray(u, dtype=float) + 0.5) * self.resolution
        y = self.origin[1] + (self.height - np.asarray(v, dtype=float) - 0.5) * self.resolution
        return (_plain(x), _plain(y))

    def world_to_pixel(self, x: Any, y: Any) -> tuple[Any, Any]:
        """Continuous pixel coordinates (u, v) of a world point: the inverse of ``pixel_to_world``.

        Pixel (u, v) covers ``[u - 0.5, u + 0.5) × [v - 0.5, v + 0.5)`` in these coordinates;
        ``pixel_of`` gives the whole pixel that contains the point.
        """
        u = (np.asarray(x, dtype=float) - self.origin[0]) / self.resolution - 0.5
        v = self.height - (np.asarray(y, dtype=float) - self.origin[1]) / self.resolution - 0.5
        return (_plain(u), _plain(v))

    def pixel_of(self, x: Any, y: Any) -> tuple[np.ndarray, np.ndarray]:
        """Integer (u, v) of the pixel containing each world point (may lie outside the image)."""
        u, v = self.world_to_pixel(x, y)
        return (np.floor(np.asarray(u) + 0.5).astype(np.int64), np.floor(np.asarray(v) + 0.5).astype(np.int64))

    @cached_property
    def distance_to_obstacle(self) -> np.ndarray:
        """(H, W) float array: metres from each pixel's centre to the nearest not-free pixel's centre.

        Not-free pixels (occupied or unknown) have 0; the outside of the image counts as not
        free, so a free pixel on the border has one pixel's width. Computed once, on first use
        (exact Euclidean distance transform).
        """
        padded = np.pad(self.free, 1, constant_values=False)
        nearest = ndimage.distance_transform_edt(padded, return_distances=False, return_indices=True)
        del padded
        height, width = self.free.shape
        distance = np.empty((height, width))
        columns = np.arange(1, width + 1)
        for top in range(0, height, ROWS_AT_ONCE):
            rows = np.arange(top + 1, min(top + ROWS_AT_ONCE, height) + 1)
            dv = nearest[0, rows, 1:-1] - rows[:, None]
            du = nearest[1, rows, 1:-1] - columns
            distance[rows - 1] = np.sqrt((dv * dv + du * du).astype(float)) * self.resolution
        distance.setflags(write=False)
        return distance

    def clearance(self, x: Any, y: Any) -> Any:
        """``distance_to_obstacle`` at world points (the value of the pixel containing each point).

        Points outside the image have clearance 0.
        """
        u, v = self.pixel_of(x, y)
        inside = (u >= 0) & (u < self.width) & (v >= 0) & (v < self.height)
        out = np.zeros(np.shape(u), dtype=float)
        out[inside] = self.distance_to_obstacle[v[inside], u[inside]]
        return _plain(out)

    def segment_clearance(self, a: Any, b: Any) -> Any:
        """Least ``clearance`` along each straight segment a→b, sampled every half pixel.

        ``a`` and ``b`` are (x, y) points or (K, 2) arrays of them; the answer is a number or a
        (K,) array. With sample step h = res/2, every point of the segment is within
        ``res/√2 + h/2 < res`` of the centre of a sampled pixel, so a segment whose answer is at
        least ``c + res`` keeps ``c`` from every not-free pixel centre everywhere.

        >>> m = map_from_array(np.full((5, 9), 254, np.uint8), resolution=0.1)
        >>> round(m.segment_clearance((0.15, 0.25), (0.75, 0.25)), 3)
        0.2
        """
        a2 = np.asarray(a, dtype=float).reshape(-1, 2)
        b2 = np.asarray(b, dtype=float).reshape(-1, 2)
        step = self.resolution / 2
        counts = np.ceil(np.hypot(*(b2 - a2).T) / step).astype(np.int64) + 1
        owner = np.repeat(np.arange(len(a2)), counts)
        starts = np.cumsum(counts) - counts
        t = (np.arange(counts.sum()) - starts[owner]) / np.maximum(counts[owner] - 1, 1)
        points = a2[owner] + (b2 - a2)[owner] * t[:, None]
        values = np.asarray(self.clearance(points[:, 0], points[:, 1]), dtype=float).reshape(-1)
        least = np.minimum.reduceat(values, starts) if len(a2) else np.zeros(0)
        return float(least[0]) if np.ndim(a) == 1 else least

    def is_free(self, x: Any, y: Any) -> Any:
        """Whether each world point lies on a free pixel (outside the image: not free)."""
        return _plain(np.asarray(self.clearance(x, y)) > 0)


def _plain(a: np.ndarray) -> Any:
    """A 0-d array as a Python scalar; other arrays unchanged."""
    a = np.asarray(a)
    return a.item() if a.ndim == 0 else a


def classify(
    image: Image.Image,
    *,
    negate: bool = False,
    occupied_thresh: float = 0.65,
    free_thresh: float = 0.196,
    mode: Mode = "trinary",
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(occupied, free, unknown) boolean arrays of a Pillow image by map_server's rules.

    The shade is a pixel's channel sum over its channel count (over 257 for 16-bit greyscale),
    so each possible sum is classified once, in a table, and the pixels are looked up in it:
    a few bytes per pixel, not the float arrays of the formulas (docs/security.md).

    >>> img = Image.fromarray(np.array([[0, 205, 254]], dtype=np.uint8))
    >>> [a.tolist() for a in classify(img)]
    [[[True, False, False]], [[False, False, True]], [[False, True, False]]]
    """
    total, divisor, alpha = _channel_sums(image)
    if mode == "trinary" and alpha is not None:
        total = total.astype(np.uint16) + alpha
        divisor += 1
    shade = np.arange(int(total.max()) + 1) / divisor
    if mode == "raw":
        value = np.rint(255.0 - shade if negate else shade)
        occ = value / 100.0
        valid = value <= 100
    else:
        occ = shade / 255.0 if negate else (255.0 - shade) / 255.0
        valid = np.ones(shade.shape, dtype=bool)
    occupied = (valid & (occ > occupied_thresh))[total]
    free = (valid & (occ < free_thresh))[total]
    if mode == "scale" and alpha is not None:
        opaque = alpha >= 255
        occupied &= opaque
        free &= opaque
    unknown = ~(occupied | free)
    return occupied, free, unknown


def _channel_sums(image: Image.Image) -> tuple[np.ndarray, int, np.ndarray | None]:
    """(H, W) sums of the colour channels, what to divide them by for the shade on a 0 … 255
    scale (the channel count; 257 for 16-bit greyscale), and the alpha channel (H, W) if any."""
    if image.mode in SIXTEEN_BIT:
        return np.clip(np.asarray(image), 0, 65535).astype(np.uint16), 257, None
    has_alpha = image.mode in ("RGBA", "LA", "PA") or "transparency" in image.info
    if image.mode in ("L", "1") and not has_alpha:
        return np.asarray(image.convert("L")), 1, None
    if image.mode in ("L", "LA") or (image.mode == "P" and _grey_palette(image)):
        la = np.asarray(image.convert("LA"))
        return la[..., 0], 1, (la[..., 1] if has_alpha else None)
    rgba = np.asarray(image.convert("RGBA"))
    return rgba[..., :3].sum(axis=-1, dtype=np.uint16), 3, (rgba[..., 3] if has_alpha else None)


def _grey_palette(image: Image.Image) -> bool:
    palette = image.getpalette() or []
    rgb = np.asarray(palette[: len(palette) // 3 * 3]).reshape(-1, 3)
    return bool(np.all(rgb == rgb[:, :1]))


def _display(image: Image.Image) -> np.ndarray:
    """The picture to show: greyscale stays ``L`` (H, W), anything else becomes RGB (H, W, 3)."""
    if image.mode in SIXTEEN_BIT:
        return np.clip(np.rint(np.asarray(image, dtype=float) / 257.0), 0, 255).astype(np.uint8)
    if image.mode in ("L", "LA", "1") or (image.mode == "P" and _grey_palette(image)):
        return np.asarray(image.convert("L"), dtype=np.uint8)
    return np.asarray(image.convert("RGB"), dtype=np.uint8)


def decode_image(data: bytes, what: str) -> Image.Image:
    """Decode PNG / JPEG / PGM bytes with Pillow, refusing bombs, other formats and broken files
    (a plain, ASCII, Netpbm file is rewritten raw first, :mod:`planner.maps.netpbm`)."""
    if netpbm.is_plain(data):
        _check_size(*netpbm.plain_size(data, what), what)
        data = netpbm.plain_to_raw(data, what)
    try:
        image = Image.open(io.BytesIO(data), formats=IMAGE_FORMATS)
    except UnidentifiedImageError:
        raise MapError(what, "image", "not a PNG, JPEG or PGM image") from None
    except Image.DecompressionBombError:
        raise MapError(what, "image", f"too large (more than {MAX_PIXELS:,} pixels)") from None
    except (OSError, SyntaxError, ValueError) as exc:
        raise MapError(what, "image", f"not a readable image ({exc})") from None
    _check_size(*image.size, what)
    try:
        image.load()
    except Image.DecompressionBombError:
        raise MapError(what, "image", f"too large (more than {MAX_PIXELS:,} pixels)") from None
    except (OSError, SyntaxError, ValueError, EOFError) as exc:
        raise MapError(what, "image", f"corrupt or truncated image ({exc})") from None
    return image


def _check_size(width: int, height: int, what: str) -> None:
    """Refuse an image of no pixels or of more than :data:`MAX_PIXELS`, before decoding it."""
    if width * height > MAX_PIXELS:
        raise MapError(
            what, "image", f"too large: {width} x {height} pixels would take about "
            f"{width * height * BYTES_PER_PIXEL / 2**30:.1f} GB to build; maps up to {MAX_PIXELS / 1e6:g} megapixels "
            f"(about {MAX_PIXELS * BYTES_PER_PIXEL // 2**20:,} MB) are accepted"
        )
    if width == 0 or height == 0:
        raise MapError(what, "image", "the image has no pixels")


@dataclass(frozen=True)
class MapMeta:
    """The fields of a map_server YAML file (defaults are those of a bare image)."""

    image: str
    resolution: float = DEFAULT_RESOLUTION
    origin: tuple[float, float] = (0.0, 0.0)
    yaw: float = 0.0
    """The map_server origin's third number: the image's turn in the ROS ``map`` frame, radians."""
    negate: bool = False
    occupied_thresh: float = 0.65
    free_thresh: float = 0.196
    mode: Mode = "trinary"


REQUIRED_KEYS = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh")
"""Keys ROS map_server requires in a map YAML (``mode`` is optional, default ``trinary``)."""


class _NoAliases(yaml.SafeLoader):
    """PyYAML's safe loader without aliases: ``*name`` repeats the value anchored as ``&name``,
    so nine nested lists of nine aliases each (a "billion laughs", 1 KB) would be 9^9 values."""

    def compose_node(self, parent: Any, index: Any) -> Any:
        if self.check_event(yaml.AliasEvent):
            raise yaml.composer.ComposerError(
                None, None, "aliases (*name) are not accepted in a map YAML", self.peek_event().start_mark
            )
        return super().compose_node(parent, index)


def parse_map_yaml(text: str | bytes, what: str = "map yaml") -> MapMeta:
    """Read and check a map_server YAML text: at most :data:`MAX_YAML_BYTES`, UTF-8, no aliases;
    no message formats more than a few dozen characters of a value.

    >>> parse_map_yaml("image: a.pgm\\nresolution: 0.05\\norigin: [-1, 2, 0]\\nnegate: 0\\n"
    ...                "occupied_thresh: 0.65\\nfree_thresh: 0.196\\n").origin
    (-1.0, 2.0)
    >>> parse_map_yaml("image: a.pgm\\nresolution: &r [1, 2]\\norigin: *r\\n")
    Traceback (most recent call last):
    ...
    planner.errors.MapError: map yaml: line 3 column 9: not valid YAML: aliases (*name) are not accepted in a map YAML
    """
    if len(text) > MAX_YAML_BYTES:
        raise MapError(what, "file", f"larger than {MAX_YAML_BYTES // 1024} KiB; a map_server YAML is a few lines")
    if isinstance(text, bytes):
        try:
            text = text.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise MapError(what, f"byte {exc.start + 1}", "not UTF-8 text") from None
    try:
        data = yaml.load(text, Loader=_NoAliases)  # a safe loader (_NoAliases extends SafeLoader)
    except yaml.reader.ReaderError as exc:
        raise MapError(what, f"character {exc.position + 1}", f"not valid YAML: the character U+{exc.character:04X} is not allowed") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1} column {mark.column + 1}" if mark is not None else "file"
        problem = " ".join(str(getattr(exc, "problem", None) or exc).split())
        raise MapError(what, where, f"not valid YAML: {_brief_text(problem, 120)}") from None
    except RecursionError:
        raise MapError(what, "file", "nested too deeply") from None
    except ValueError as exc:  # e.g. an integer of more digits than Python converts
        raise MapError(what, "file", f"not a map_server YAML: {_brief_text(str(exc), 120)}") from None
    if not isinstance(data, dict):
        raise MapError(what, "file", "expected a map_server YAML mapping (image, resolution, origin, …)")
    for key in REQUIRED_KEYS:
        if key not in data:
            raise MapError(what, key, "required key is missing")
    image = data["image"]
    if not isinstance(image, str) or not image.strip() or len(image) > MAX_NAME or not image.isprintable():
        raise MapError(what, "image", f"must be the image file's name (printable, at most {MAX_NAME} characters)")
    resolution = check_resolution(_number(data["resolution"], what, "resolution"), what)
    origin = data["origin"]
    if not isinstance(origin, list) or len(origin) not in (2, 3):
        raise MapError(what, "origin", "must be [x, y, yaw]")
    ox, oy, *yaw = (_number(c, what, f"origin[{i}]") for i, c in enumerate(origin))
    for i, value in enumerate((ox, oy)):
        if abs(value) > MAX_COORDINATE:
            raise MapError(what, f"origin[{i}]", f"must be within {MAX_COORDINATE:g} m of 0, got {value:g}")
    negate = data["negate"]
    if negate not in (0, 1) or isinstance(negate, float):
        raise MapError(what, "negate", f"must be 0 or 1, got {_brief(negate)}")
    occupied_thresh = _number(data["occupied_thresh"], what, "occupied_thresh")
    free_thresh = _number(data["free_thresh"], what, "free_thresh")
    for key, value in (("occupied_thresh", occupied_thresh), ("free_thresh", free_thresh)):
        if not 0 <= value <= 1:
            raise MapError(what, key, f"must be a probability between 0 and 1, got {value:g}")
    if free_thresh > occupied_thresh:
        raise MapError(what, "free_thresh", f"must not exceed occupied_thresh ({occupied_thresh:g})")
    mode = data.get("mode", "trinary")
    if mode not in ("trinary", "scale", "raw"):
        raise MapError(what, "mode", f"must be trinary, scale or raw, got {_brief(mode)}")
    return MapMeta(
        image=image,
        resolution=resolution,
        origin=(ox, oy),
        yaw=yaw[0] if yaw else 0.0,
        negate=bool(negate),
        occupied_thresh=occupied_thresh,
        free_thresh=free_thresh,
        mode=mode,
    )


def check_resolution(resolution: float, what: str) -> float:
    """``resolution`` when it is a positive number of metres per pixel up to :data:`MAX_RESOLUTION`.

    >>> check_resolution(1e308, "map")
    Traceback (most recent call last):
    ...
    planner.errors.MapError: map: resolution: must be positive metres per pixel, at most 1000, got 1e+308
    """
    if not math.isfinite(resolution) or not 0 < resolution <= MAX_RESOLUTION:
        raise MapError(what, "resolution", f"must be positive metres per pixel, at most {MAX_RESOLUTION:g}, got {resolution:g}")
    return float(resolution)


def _brief(value: Any) -> str:
    """A value of a YAML file for a message, in a few dozen characters whatever its size."""
    if isinstance(value, str):
        return repr(_brief_text(value, 40))
    if value is None or isinstance(value, (bool, float)):
        return repr(value)
    if isinstance(value, int):
        return _brief_text(repr(value), 40)
    if isinstance(value, (list, dict)):
        return f"a {'list' if isinstance(value, list) else 'mapping'} of {len(value)} items"
    return f"a value of type {type(value).__name__}"


def _brief_text(text: str, size: int) -> str:
    return text if len(text) <= size else text[: size - 1] + "…"


YAML_SUFFIXES = (".yaml", ".yml")
"""A map file with one of these suffixes is a map_server YAML; any other is an image."""


def is_map_yaml(name: str | Path) -> bool:
    """The map file ``name`` is a map_server YAML (by its suffix), not an image.

    >>> is_map_yaml("maps/lab/lab.YAML"), is_map_yaml("lab.png")
    (True, False)
    """
    return Path(name).suffix.lower() in YAML_SUFFIXES


def read_map_yaml(path: str | Path) -> tuple[MapMeta, Path]:
    """A map_server YAML file's fields and the path of the image it names (relative names are
    in the YAML's folder).

    >>> meta, image = read_map_yaml(Path(__file__).parents[2] / "maps" / "lab" / "lab.yaml")
    >>> image.name, meta.resolution
    ('lab.pgm', 0.01)
    """
    path = Path(path)
    what = f"map yaml {path}"
    meta = parse_map_yaml(read_bounded(path, MAX_YAML_BYTES, MapError, what), what=what)
    image = Path(meta.image)
    return meta, image if image.is_absolute() else path.parent / image


def _number(value: Any, what: str, where: str) -> float:
    """A finite number, read as map_server reads it: YAML 1.1 takes ``5e-2`` (no dot) for a
    string, map_server's parser for 0.05, so a string that is a decimal number is one."""
    if isinstance(value, str):
        try:
            value = float(value) if len(value) <= 64 else value
        except ValueError:
            pass
    try:
        number = float(value) if not isinstance(value, bool) and isinstance(value, (int, float)) else None
    except OverflowError:
        number = None
    if number is None or not math.isfinite(number):
        raise MapError(what, where, f"must be a finite number, got {_brief(value)}")
    return number


def map_from_image(
    image: Image.Image,
    meta: MapMeta,
    *,
    source: Path | None = None,
    sha256: str = "",
) -> OccupancyMap:
    """Classify a decoded image with the settings ``meta``."""
    occupied, free, unknown = classify(
        image,
        negate=meta.negate,
        occupied_thresh=meta.occupied_thresh,
        free_thresh=meta.free_thresh,
        mode=meta.mode,
    )
    for array in (occupied, free, unknown):
        array.setflags(write=False)
    display = _display(image)
    display.setflags(write=False)
    return OccupancyMap(
        image=display,
        resolution=meta.resolution,
        origin=meta.origin,
        occupied=occupied,
        free=free,
        unknown=unknown,
        source=source,
        image_name=Path(meta.image).name,
        sha256=sha256,
        yaw=meta.yaw,
    )


def map_from_array(
    pixels: np.ndarray,
    *,
    resolution: float = DEFAULT_RESOLUTION,
    origin: tuple[float, float] = (0.0, 0.0),
    name: str = "array.png",
) -> OccupancyMap:
    """A map from a uint8 greyscale or RGB array with map_server's default thresholds (tests, demos)."""
    meta = MapMeta(image=name, resolution=check_resolution(resolution, "map"), origin=(float(origin[0]), float(origin[1])))
    return map_from_image(Image.fromarray(np.asarray(pixels, dtype=np.uint8)), meta)


def load_map_bytes(
    image_data: bytes,
    *,
    name: str = "upload",
    yaml_text: str | bytes | None = None,
    resolution: float | None = None,
    origin: tuple[float, float] = (0.0, 0.0),
) -> OccupancyMap:
    """A map from uploaded bytes: the image and, optionally, its map_server YAML text.

    Nothing is read from disk: the YAML's ``image`` key only names the uploaded image. Without
    YAML, ``resolution`` (default 0.01 m/px) and ``origin`` place the image. ``name`` is the
    upload's file name, used in messages.
    """
    what = f"map {name}"
    if len(image_data) > MAX_FILE_BYTES:
        raise MapError(what, "image", f"larger than {MAX_FILE_BYTES // 2**20} MiB")
    if yaml_text is not None:
        meta = parse_map_yaml(yaml_text, what=f"map yaml {name}")
    else:
        if resolution is None:
            resolution = DEFAULT_RESOLUTION
        meta = MapMeta(image=Path(name).name, resolution=check_resolution(resolution, what), origin=origin)
    image = decode_image(image_data, what)
    return map_from_image(image, meta, sha256=hashlib.sha256(image_data).hexdigest())


def _read(path: Path, what: str) -> bytes:
    return read_bounded(path, MAX_FILE_BYTES, MapError, what)


def load_map(path: str | Path, resolution: float | None = None) -> OccupancyMap:
    """Load a map_server YAML (and the image it names) or a bare PNG / JPEG / PGM image.

    A bare image is placed by ``resolution`` if given, else by the ``map`` record of the roadmap
    file beside it (``<stem>.roadmap.json``), else at 0.01 m/px with origin (0, 0).
    """
    path = Path(path)
    if is_map_yaml(path):
        meta, image_path = read_map_yaml(path)
        if resolution is not None:
            raise MapError(f"map {path}", "resolution", "a map YAML sets its own resolution")
        what = f"map image {image_path} (named by {path.name})"
        data = _read(image_path, what)
        return map_from_image(
            decode_image(data, what), meta, source=path, sha256=hashlib.sha256(data).hexdigest()
        )
    what = f"map {path}"
    data = _read(path, what)
    origin = (0.0, 0.0)
    if resolution is None:
        resolution, origin = _placement_from_roadmap(path)
    meta = MapMeta(image=path.name, resolution=check_resolution(resolution, what), origin=origin)
    return map_from_image(decode_image(data, what), meta, source=path, sha256=hashlib.sha256(data).hexdigest())


def roadmap_map(roadmap: Roadmap, roadmap_file: str | Path) -> OccupancyMap | None:
    """The map the roadmap was drawn on, found where the roadmap file records it, relative to
    that file (an absolute path is not followed: a roadmap may come from someone else); None
    for a bare graph. The image's map_server YAML ``<stem>.yaml`` beside it places it if there is
    one, else the roadmap's resolution and origin.

    >>> roadmap_map(Roadmap.load("maps/lab/lab.roadmap.json"), "maps/lab/lab.roadmap.json").resolution
    0.01
    """
    roadmap_file = Path(roadmap_file)
    if roadmap.map is None:
        return None
    recorded = Path(roadmap.map.image.replace("\\", "/"))
    if recorded.is_absolute():
        raise MapError(f"roadmap {roadmap_file}", "map.image", f"{str(recorded)[:80]!r} is an absolute path, "
                       "which is not followed (give --map)")
    image = roadmap_file.parent / recorded
    yaml_file = image.with_suffix(".yaml")
    if yaml_file.is_file():
        return load_map(yaml_file)
    if not image.is_file():
        raise MapError(f"roadmap {roadmap_file}", "map.image", f"no map image {image} (give --map)")
    data = _read(image, f"map image {image}")
    return load_map_bytes(data, name=image.name, resolution=roadmap.map.resolution, origin=roadmap.map.origin)


def _placement_from_roadmap(image_path: Path) -> tuple[float, tuple[float, float]]:
    """Resolution and origin recorded in the roadmap file beside a bare image, else the defaults.

    A roadmap file that cannot be read is left for ``open_roadmap`` to report.
    """
    candidate = roadmap_path(image_path)
    if not candidate.is_file():
        return DEFAULT_RESOLUTION, (0.0, 0.0)
    try:
        ref = Roadmap.load(candidate).map
    except PlannerError:
        return DEFAULT_RESOLUTION, (0.0, 0.0)
    if ref is None:
        return DEFAULT_RESOLUTION, (0.0, 0.0)
    return ref.resolution, ref.origin
