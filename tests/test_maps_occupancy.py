"""Occupancy maps: map_server rules, frames, distance field, bad files, roadmap files beside maps."""

from __future__ import annotations

import io
import struct
import zlib
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st
from PIL import Image

from conftest import examples
from planner.errors import MapError, RoadmapError
from planner.maps import (
    OccupancyMap,
    is_map_yaml,
    load_map,
    load_map_bytes,
    map_from_array,
    open_roadmap,
    read_map_yaml,
    roadmap_path,
    save_roadmap,
)
from planner.roadmap import Roadmap

REAL = {
    # name: (width, height, resolution, origin)
    "turtlebot3_world": (384, 384, 0.05, (-10.0, -10.0)),
    "depot": (604, 307, 0.05, (0.0, 0.0)),
    "warehouse": (1006, 1674, 0.03, (-15.1, -25.0)),
}


def read_pgm(path: Path) -> np.ndarray:
    """A binary 8-bit PGM (P5) read by hand, without Pillow: the oracle for the loader."""
    data = path.read_bytes()
    fields: list[bytes] = []
    pos = 0
    while len(fields) < 4:
        while data[pos : pos + 1].isspace():
            pos += 1
        if data[pos : pos + 1] == b"#":
            pos = data.index(b"\n", pos) + 1
            continue
        end = pos
        while not data[end : end + 1].isspace():
            end += 1
        fields.append(data[pos:end])
        pos = end
    assert fields[0] == b"P5" and int(fields[3]) == 255
    width, height = int(fields[1]), int(fields[2])
    return np.frombuffer(data[pos + 1 : pos + 1 + width * height], dtype=np.uint8).reshape(height, width)


@pytest.mark.parametrize("name", sorted(REAL))
def test_real_maps_load_with_the_readme_rule(real_maps: Path, name: str) -> None:
    width, height, resolution, origin = REAL[name]
    m = load_map(real_maps / f"{name}.yaml")
    assert (m.width, m.height, m.resolution, m.origin) == (width, height, resolution, origin)
    assert m.image.shape == (height, width) and m.image.dtype == np.uint8
    meta = yaml.safe_load((real_maps / f"{name}.yaml").read_text())
    pixels = read_pgm(real_maps / meta["image"])
    assert np.array_equal(m.image, pixels)
    p = (255 - pixels.astype(float)) / 255
    occupied = p > meta["occupied_thresh"]
    free = p < meta["free_thresh"]
    assert np.array_equal(m.occupied, occupied)
    assert np.array_equal(m.free, free)
    assert np.array_equal(m.unknown, ~occupied & ~free)
    assert m.occupied.sum() > 0 and m.free.sum() > 0
    assert m.size_m == pytest.approx((width * resolution, height * resolution))
    assert m.source == real_maps / f"{name}.yaml" and m.image_name == meta["image"]


def test_turtlebot3_world_counts(real_maps: Path) -> None:
    """205 is unknown there (p = 50/255 > free_thresh 0.196), 254 free, 0 occupied."""
    m = load_map(real_maps / "turtlebot3_world.yaml")
    values = read_pgm(real_maps / "turtlebot3_world.pgm")
    assert m.unknown.sum() == (values == 205).sum()
    assert m.free.sum() == (values == 254).sum()
    assert m.occupied.sum() == (values == 0).sum()


def test_pixel_centre_formula() -> None:
    m = map_from_array(np.full((4, 6), 254, np.uint8), resolution=0.5, origin=(-1.0, 2.0))
    assert m.pixel_to_world(0, 3) == (-0.75, 2.25)  # the lower-left pixel's centre
    assert m.pixel_to_world(5, 0) == (1.75, 3.75)  # the upper-right one
    x, y = m.pixel_to_world(np.array([0, 5]), np.array([3, 0]))
    assert x.tolist() == [-0.75, 1.75] and y.tolist() == [2.25, 3.75]
    assert m.bounds == (-1.0, 2.0, 2.0, 4.0)


@settings(max_examples=examples(200), deadline=None)
@given(
    width=st.integers(1, 2000),
    height=st.integers(1, 2000),
    resolution=st.floats(1e-3, 1.0),
    ox=st.floats(-1e3, 1e3),
    oy=st.floats(-1e3, 1e3),
    u=st.floats(-10, 2010),
    v=st.floats(-10, 2010),
)
def test_pixel_world_round_trip(width, height, resolution, ox, oy, u, v) -> None:
    m = OccupancyMap(
        image=np.zeros((1, 1), np.uint8),
        resolution=resolution,
        origin=(ox, oy),
        occupied=np.zeros((height, width), bool),
        free=np.zeros((height, width), bool),
        unknown=np.ones((height, width), bool),
    )
    x, y = m.pixel_to_world(u, v)
    assert x == pytest.approx(ox + (u + 0.5) * resolution, abs=1e-9)
    assert y == pytest.approx(oy + (height - v - 0.5) * resolution, abs=1e-9)
    back = m.world_to_pixel(x, y)
    assert back == pytest.approx((u, v), abs=1e-6)
    iu, iv = m.pixel_of(x, y)
    if abs(u - round(u)) < 0.49 and abs(v - round(v)) < 0.49:
        assert (int(iu), int(iv)) == (round(u), round(v))


@settings(max_examples=examples(40), deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_distance_field_matches_brute_force(seed: int) -> None:
    rng = np.random.default_rng(seed)
    h, w = rng.integers(1, 12, size=2)
    pixels = rng.choice(np.array([0, 205, 254], np.uint8), size=(h, w), p=[0.15, 0.1, 0.75])
    m = map_from_array(pixels, resolution=0.1)
    vs, us = np.nonzero(~m.free)
    # the outside of the image is not free: add the ring of pixels around it
    ring = [(-1, v) for v in range(-1, h + 1)] + [(w, v) for v in range(-1, h + 1)]
    ring += [(u, -1) for u in range(w)] + [(u, h) for u in range(w)]
    blocked = np.array(list(zip(us, vs)) + ring, dtype=float)
    for v in range(h):
        for u in range(w):
            expected = 0.0 if not m.free[v, u] else 0.1 * np.min(np.hypot(*(blocked - (u, v)).T))
            assert m.distance_to_obstacle[v, u] == pytest.approx(expected)
    x, y = m.pixel_to_world(np.arange(w), np.zeros(w, int))
    assert np.allclose(m.clearance(x, y), m.distance_to_obstacle[0])
    assert m.clearance(-5.0, -5.0) == 0.0 and m.is_free(-5.0, -5.0) is False


def test_map_server_rules_negate_scale_raw_colour(tmp_path: Path) -> None:
    def yaml_map(pixels: np.ndarray, **settings: object) -> OccupancyMap:
        Image.fromarray(pixels).save(tmp_path / "m.png")
        meta = {"image": "m.png", "resolution": 0.1, "origin": [0, 0, 0], "negate": 0,
                "occupied_thresh": 0.65, "free_thresh": 0.196, **settings}
        (tmp_path / "m.yaml").write_text(yaml.safe_dump(meta))
        return load_map(tmp_path / "m.yaml")

    grey = np.array([[0, 40, 205, 254, 255]], np.uint8)
    m = yaml_map(grey)
    assert m.occupied[0].tolist() == [True, True, False, False, False]
    assert m.free[0].tolist() == [False, False, False, True, True]
    m = yaml_map(grey, negate=1)  # dark is free
    assert m.free[0].tolist() == [True, True, False, False, False]
    assert m.occupied[0].tolist() == [False, False, True, True, True]
    # RGB: the mean of the channels; (0, 0, 255) has mean 85 → p = 0.667 > 0.65 → occupied
    rgb = np.array([[[0, 0, 255], [255, 255, 240], [10, 200, 250]]], np.uint8)
    m = yaml_map(rgb)
    assert m.occupied[0].tolist() == [True, False, False]
    assert m.free[0].tolist() == [False, True, False]
    assert m.image.shape == (1, 3, 3)
    # alpha: averaged in by trinary, a transparent pixel is unknown in scale mode
    rgba = np.array([[[255, 255, 255, 255], [255, 255, 255, 0], [0, 0, 0, 128]]], np.uint8)
    m = yaml_map(rgba)
    assert m.free[0].tolist() == [True, False, False]
    assert m.occupied[0].tolist() == [False, False, True]
    m = yaml_map(rgba, mode="scale")
    assert m.free[0].tolist() == [True, False, False] and m.unknown[0].tolist() == [False, True, True]
    # raw: the value is the occupancy percentage; above 100 is unknown
    raw = np.array([[0, 10, 50, 100, 101, 255]], np.uint8)
    m = yaml_map(raw, mode="raw")
    assert m.free[0].tolist() == [True, True, False, False, False, False]
    assert m.occupied[0].tolist() == [False, False, False, True, False, False]
    assert m.unknown[0].tolist() == [False, False, True, False, True, True]


def _png(pixels: np.ndarray) -> bytes:
    out = io.BytesIO()
    Image.fromarray(pixels).save(out, format="PNG")
    return out.getvalue()


def _png_claiming(width: int, height: int) -> bytes:
    """A PNG whose header claims width × height (a decompression bomb's first bytes)."""
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    chunk = lambda kind, body: struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(b"\0" * 64)) + chunk(b"IEND", b"")


GOOD_YAML = {"image": "m.png", "resolution": 0.05, "origin": [0.0, 0.0, 0.0], "negate": 0,
             "occupied_thresh": 0.65, "free_thresh": 0.196}


@pytest.mark.parametrize(
    "change, where, why",
    [
        ({"resolution": -0.05}, "resolution", "must be positive"),
        ({"resolution": "fine"}, "resolution", "finite number"),
        ({"origin": [0, 0, "turned"]}, "origin[2]", "finite number"),
        ({"origin": "0 0"}, "origin", "[x, y, yaw]"),
        ({"negate": 2}, "negate", "0 or 1"),
        ({"occupied_thresh": 1.5}, "occupied_thresh", "between 0 and 1"),
        ({"free_thresh": 0.9}, "free_thresh", "must not exceed occupied_thresh"),
        ({"mode": "fancy"}, "mode", "trinary, scale or raw"),
        ({"image": 3}, "image", "image file's name"),
        ({"resolution": None}, "resolution", "finite number"),
    ],
)
def test_bad_yaml_values(tmp_path: Path, change: dict, where: str, why: str) -> None:
    (tmp_path / "m.png").write_bytes(_png(np.full((3, 3), 254, np.uint8)))
    (tmp_path / "m.yaml").write_text(yaml.safe_dump({**GOOD_YAML, **change}))
    with pytest.raises(MapError) as info:
        load_map(tmp_path / "m.yaml")
    assert info.value.where == where and why in info.value.why


@pytest.mark.parametrize("key", ["image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh"])
def test_missing_yaml_key(tmp_path: Path, key: str) -> None:
    meta = dict(GOOD_YAML)
    del meta[key]
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(meta))
    with pytest.raises(MapError) as info:
        load_map(tmp_path / "m.yaml")
    assert info.value.where == key and info.value.why == "required key is missing"


def test_bad_files_each_get_their_own_message(tmp_path: Path) -> None:
    def error(path: Path) -> MapError:
        with pytest.raises(MapError) as info:
            load_map(path)
        return info.value

    (tmp_path / "broken.yaml").write_text("image: m.png\nresolution: [0.05\n")
    e = error(tmp_path / "broken.yaml")
    assert e.where.startswith("line ") and "not valid YAML" in e.why
    (tmp_path / "list.yaml").write_text("- 1\n- 2\n")
    assert "mapping" in error(tmp_path / "list.yaml").why
    (tmp_path / "lonely.yaml").write_text(yaml.safe_dump({**GOOD_YAML, "image": "gone.png"}))
    e = error(tmp_path / "lonely.yaml")
    assert "gone.png" in e.what and e.why == "no such file"
    assert error(tmp_path / "absent.png").why == "no such file"
    (tmp_path / "notes.png").write_text("these are my notes, not a picture")
    assert error(tmp_path / "notes.png").why == "not a PNG, JPEG or PGM image"
    good = _png(np.full((40, 40), 254, np.uint8))
    (tmp_path / "cut.png").write_bytes(good[: len(good) // 2])
    assert "corrupt or truncated" in error(tmp_path / "cut.png").why
    (tmp_path / "bomb.png").write_bytes(_png_claiming(60_000, 60_000))
    assert "too large" in error(tmp_path / "bomb.png").why  # Pillow's own bomb check
    (tmp_path / "bomb.png").write_bytes(_png_claiming(10_000, 6_000))
    assert "too large: 10000 x 6000 pixels" in error(tmp_path / "bomb.png").why  # ours
    gif = io.BytesIO()
    Image.new("L", (4, 4)).save(gif, format="GIF")
    (tmp_path / "m.gif").write_bytes(gif.getvalue())
    assert error(tmp_path / "m.gif").why == "not a PNG, JPEG or PGM image"
    assert error(tmp_path).why == "is a folder, not a file"
    with pytest.raises(MapError, match="too large: 8000 x 7000"):
        load_map_bytes(_png_claiming(8_000, 7_000), name="bomb.png")


def test_upload_bytes_never_read_the_named_path(tmp_path: Path) -> None:
    pixels = np.full((10, 20), 254, np.uint8)
    pixels[:, 0] = 0
    data = _png(pixels)
    text = yaml.safe_dump({**GOOD_YAML, "image": "/etc/passwd", "origin": [1.0, 2.0, 0.0]})
    m = load_map_bytes(data, name="up.png", yaml_text=text)
    assert m.source is None and m.image_name == "passwd" and m.origin == (1.0, 2.0)
    assert m.occupied[:, 0].all() and m.free[:, 1:].all()
    bare = load_map_bytes(data, name="up.png")
    assert bare.resolution == 0.01 and bare.image_name == "up.png"
    with pytest.raises(MapError, match="must be positive"):
        load_map_bytes(data, resolution=0.0)


def test_jpeg_and_pgm_load(tmp_path: Path) -> None:
    pixels = np.full((30, 30), 254, np.uint8)
    pixels[10:20, 10:20] = 0
    Image.fromarray(pixels).save(tmp_path / "m.pgm")
    Image.fromarray(pixels).save(tmp_path / "m.jpg", quality=95)
    for name in ("m.pgm", "m.jpg"):
        m = load_map(tmp_path / name)
        assert m.occupied[12:18, 12:18].all() and m.free[:5].all()


def test_sixteen_bit_images_are_scaled(tmp_path: Path) -> None:
    pixels = np.array([[0, 65535, 205 * 257]], np.uint16)
    for name in ("m16.png", "m16.pgm"):
        Image.fromarray(pixels).save(tmp_path / name)
        m = load_map(tmp_path / name)
        assert m.occupied[0].tolist() == [True, False, False]
        assert m.free[0].tolist() == [False, True, False]
        assert m.image[0].tolist() == [0, 255, 205]


def test_bare_image_takes_its_placement_from_the_roadmap_file(tmp_path: Path) -> None:
    (tmp_path / "room.png").write_bytes(_png(np.full((10, 10), 254, np.uint8)))
    m = load_map(tmp_path / "room.png")
    assert m.resolution == 0.01 and m.origin == (0.0, 0.0)
    placed = load_map(tmp_path / "room.png", resolution=0.05)
    save_roadmap(Roadmap(), placed)
    again = load_map(tmp_path / "room.png")
    assert again.resolution == 0.05
    assert load_map(tmp_path / "room.png", resolution=0.02).resolution == 0.02


def test_open_roadmap_missing_changed_and_saved(tmp_path: Path) -> None:
    pixels = np.full((10, 10), 254, np.uint8)
    (tmp_path / "m.png").write_bytes(_png(pixels))
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(GOOD_YAML))
    m = load_map(tmp_path / "m.yaml")
    assert roadmap_path(m.source) == tmp_path / "m.roadmap.json"
    empty, warnings = open_roadmap(m)
    assert warnings == [] and empty.nodes == ()
    assert empty.map is not None and empty.map.sha256 == m.sha256 and len(m.sha256) == 64
    assert empty.map.image == "m.png" and empty.map.resolution == 0.05
    rm = Roadmap.model_validate({"nodes": [{"id": "q0", "x": 0.2, "y": 0.2}]})
    target = save_roadmap(rm, m)
    assert target == tmp_path / "m.roadmap.json"
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []
    loaded, warnings = open_roadmap(m)
    assert warnings == [] and loaded.ids == ("q0",) and loaded.map.sha256 == m.sha256
    pixels[0, 0] = 0
    (tmp_path / "m.png").write_bytes(_png(pixels))
    changed = load_map(tmp_path / "m.yaml")
    loaded, warnings = open_roadmap(changed)
    assert loaded.ids == ("q0",)
    assert len(warnings) == 1 and "map image changed" in warnings[0]
    (tmp_path / "m.roadmap.json").write_text("{not json")
    with pytest.raises(RoadmapError, match="not valid JSON"):
        open_roadmap(changed)
    upload = load_map_bytes(_png(pixels))
    with pytest.raises(MapError, match="give the roadmap file's path"):
        open_roadmap(upload)
    assert open_roadmap(upload, tmp_path / "elsewhere.json")[0].nodes == ()


def test_one_reader_tells_a_map_yaml_from_an_image(tmp_path: Path) -> None:
    """By suffix, in any case; the YAML's image is found beside it (or where an absolute name says)."""
    Image.fromarray(np.full((4, 6), 254, dtype=np.uint8)).save(tmp_path / "room.png")
    fields = "resolution: 0.5\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
    (tmp_path / "room.YML").write_text("image: room.png\n" + fields)
    (tmp_path / "far.yaml").write_text(f"image: {tmp_path / 'room.png'}\n" + fields)
    assert [is_map_yaml(n) for n in ("a.yaml", "a.YML", "a.png", "yaml", "a.yaml.png")] == [True, True, False, False, False]
    for name in ("room.YML", "far.yaml"):
        meta, image = read_map_yaml(tmp_path / name)
        assert image == tmp_path / "room.png" and meta.resolution == 0.5
        assert load_map(tmp_path / name).bounds == (0.0, 0.0, 3.0, 2.0)
    with pytest.raises(MapError, match="no such file"):
        read_map_yaml(tmp_path / "none.yaml")
