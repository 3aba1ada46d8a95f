"""Work bounds of map files: YAML bombs and oversized YAML, values that made tracebacks, plain
PGM, and 20-megapixel images through the distance field and the automatic roadmap
(docs/security.md, "Work bounds").

The memory figures come from child processes under an address-space cap (:mod:`capped`);
the classification, the distance field and the plain Netpbm reader are checked against
independent oracles (map_server's formulas, scipy's transform, Pillow's own plain decoder).
"""

from __future__ import annotations

import io
import threading
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from PIL import Image
from scipy import ndimage

from capped import GB, cli, one_error_line
from conftest import examples
from eltlvis_web.cli import main
from eltlvis_web.session import Session
from planner.budget import LIMITS, BudgetError, limits
from planner.maps.autoroadmap import MAX_POCKETS, auto_roadmap, robot_space
from planner.maps.clearance import DEFAULT_CLEARANCE
from planner.maps.netpbm import plain_to_raw
from planner.errors import MapError
from planner.maps.occupancy import classify, map_from_array, parse_map_yaml

YAML = "image: {image}\nresolution: {resolution}\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
LAUGHS = 'a: &a ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]\n' + "".join(
    f"{chr(98 + i)}: &{chr(98 + i)} [{', '.join([f'*{chr(97 + i)}'] * 9)}]\n" for i in range(8)
)
"""Nine levels of nine aliases: 9^9 strings once expanded (the server froze 33 s at 2.9 GB)."""


def write_map(folder: Path, image: bytes, name: str = "big.png", yaml: str | bytes | None = None) -> Path:
    (folder / name).write_bytes(image)
    path = folder / "map.yaml"
    text = YAML.format(image=name, resolution=0.05) if yaml is None else yaml
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    return path


def png(pixels: np.ndarray) -> bytes:
    buffer = io.BytesIO()
    Image.fromarray(pixels).save(buffer, format="PNG")
    return buffer.getvalue()


ROOM = png(np.pad(np.full((40, 60), 254, np.uint8), 1))


@pytest.mark.parametrize("yaml, why", [
    (LAUGHS + YAML.format(image="big.png", resolution="*i"), "not valid YAML: aliases (*name) are not accepted"),
    ("junk: [" + "1, " * 6_000_000 + "]\n" + YAML.format(image="big.png", resolution=0.05), "larger than 65536 bytes"),
    (("# caf\xe9\n" + YAML.format(image="big.png", resolution=0.05)).encode("latin-1"), "not UTF-8 text"),
    (YAML.format(image='"big\\0.png"', resolution=0.05), "image: must be the image file's name"),
    (YAML.format(image='"big\\udc80.png"', resolution=0.05), "image: must be the image file's name"),
    (YAML.format(image="big.png", resolution=0.05) + "x: \udc80\n", "byte 111: not UTF-8 text"),
    (YAML.format(image="big.png", resolution=0.05) + "x: \0\n", "not valid YAML: the character U+0000 is not allowed"),
    (YAML.format(image="big.png", resolution="1e308"), "resolution: must be positive metres per pixel, at most 1000"),
    (YAML.format(image="big.png", resolution=0.05) + "mode: [" + ", ".join(["x"] * 5000) + "]\n",
     "mode: must be trinary, scale or raw, got a list of 5000 items"),
    (YAML.format(image="big.png", resolution=[0.05] * 3000), "resolution: must be a finite number, got a list of 3000 items"),
])
def test_a_hostile_map_yaml_is_one_clear_error_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], yaml: str | bytes, why: str
) -> None:
    path = write_map(tmp_path, ROOM, yaml=yaml.encode("utf-8", "surrogatepass") if isinstance(yaml, str) else yaml)
    assert main(["roadmap", str(path)]) == 2
    err = capsys.readouterr().err
    assert one_error_line(err, "error: map yaml ") and why in err and len(err) < 300


def test_an_uploaded_billion_laughs_is_the_same_error_in_the_page(tmp_path: Path) -> None:
    session = Session(workdir=tmp_path)
    yaml = (LAUGHS + YAML.format(image="big.png", resolution="*i")).encode()
    with pytest.raises(MapError, match="map yaml lab.yaml: line 2 column 8: not valid YAML: aliases"):
        session.upload_map("big.png", ROOM, "lab.yaml", yaml)


def test_yaml_text_with_a_lone_surrogate_is_refused_in_one_line() -> None:
    with pytest.raises(MapError) as caught:
        parse_map_yaml(YAML.format(image="big.png", resolution=0.05) + "x: \udc80\n")
    assert str(caught.value) == "map yaml: character 111: not valid YAML: the character U+DC80 is not allowed"


@pytest.mark.slow
def test_the_billion_laughs_and_an_18_megabyte_yaml_take_no_memory(tmp_path: Path) -> None:
    for yaml in (LAUGHS + YAML.format(image="big.png", resolution="*i"),
                 "junk: [" + "1, " * 6_000_000 + "]\n" + YAML.format(image="big.png", resolution=0.05)):
        done = cli("roadmap", str(write_map(tmp_path, ROOM, yaml=yaml)), cap=GB // 2)
        assert done.code == 2 and one_error_line(done.err, "error: map yaml ")


@pytest.mark.slow
def test_a_20_megapixel_free_png_opens_and_its_automatic_roadmap_is_a_budget_error_under_a_gigabyte(tmp_path: Path) -> None:
    image = png(np.full((4470, 4470), 254, np.uint8))  # 30 KB; the CLI took 6.7 GB
    assert len(image) < 100_000
    done = cli("roadmap", str(write_map(tmp_path, image)), cap=GB)
    assert done.code == 2 and one_error_line(done.err, "error: budget: pixels: the robot fits on more than 1,500,000 pixels")
    assert done.peak < GB


@pytest.mark.slow
def test_an_automatic_roadmap_just_under_the_pixel_budget_is_built_under_a_gigabyte(tmp_path: Path) -> None:
    room = np.pad(np.full((1233, 1233), 254, np.uint8), 1)
    fits = int(robot_space(map_from_array(room, resolution=0.05), DEFAULT_CLEARANCE).sum())
    assert LIMITS["pixels"] - 10_000 < fits <= LIMITS["pixels"]
    done = cli("roadmap", str(write_map(tmp_path, png(room))), "--out", str(tmp_path / "room.roadmap.json"), cap=GB)
    assert done.code == 0, done.err


@pytest.mark.slow
def test_a_plain_pgm_of_4000_by_4000_pixels_is_read_and_its_roadmap_built_under_a_gigabyte(tmp_path: Path) -> None:
    wall, room = b"0 " * 4000 + b"\n", b"0 " * 50 + b"254 " * 100 + b"0 " * 3850 + b"\n"
    pgm = b"P2\n# a plain PGM\n4000 4000\n255\n" + wall * 50 + room * 100 + wall * 3850
    done = cli("roadmap", str(write_map(tmp_path, pgm, name="big.pgm")), "--out", str(tmp_path / "big.roadmap.json"), cap=GB)
    assert done.code == 0, done.err
    assert (tmp_path / "big.roadmap.json").exists()


def test_reading_a_plain_pgm_stops_on_cancel() -> None:
    cancel = threading.Event()
    cancel.set()
    with limits(cancel=cancel), pytest.raises(BudgetError, match="budget: pixels: cancelled"):
        plain_to_raw(b"P2 2 1 255 0 0", "map")


def test_the_automatic_roadmap_bounds_its_nodes(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    path = write_map(tmp_path, png(np.pad(np.full((180, 180), 254, np.uint8), 1)))  # 28,000 places to be
    for option in (["--spacing", "1e-9"], ["--prm", str(LIMITS["nodes"] + 1)]):
        assert main(["roadmap", str(path), *option]) == 2
        assert one_error_line(capsys.readouterr().err, "error: budget: nodes: the automatic roadmap would pass 20,000 nodes")


def test_a_noisy_map_reports_its_largest_pockets_and_counts_the_rest() -> None:
    pixels = np.zeros((201, 201), np.uint8)
    pixels[::2, ::2] = 254  # 10,201 single free pixels
    pixels[100:130, 100:140] = 254  # and one room, the main region
    result = auto_roadmap(map_from_array(pixels, resolution=0.05), clearance=0)
    _, regions = ndimage.label(pixels > 0, structure=np.ones((3, 3)))  # clearance 0: every free pixel
    assert len(result.pockets) == MAX_POCKETS and len(result.warnings) == MAX_POCKETS + 1
    assert len(result.pockets) + result.smaller_pockets == regions - 1
    assert result.warnings[-1].startswith(f"and {result.smaller_pockets:,} smaller free pockets")


def map_server(pixels: np.ndarray, negate: bool, occupied: float, free: float, mode: str) -> list[np.ndarray]:
    """map_server's rules as formulas on floats, pixel by pixel (the oracle)."""
    channels = pixels.astype(float).reshape(*pixels.shape[:2], -1)
    alpha = channels[..., 3] if channels.shape[-1] == 4 else None
    if channels.shape[-1] == 4 and mode != "trinary":
        channels = channels[..., :3]
    shade = channels.mean(axis=-1)
    if mode == "raw":
        value = np.rint(255.0 - shade if negate else shade)
        occ, valid = value / 100.0, value <= 100
    else:
        occ = shade / 255.0 if negate else (255.0 - shade) / 255.0
        valid = alpha >= 255 if mode == "scale" and alpha is not None else np.ones(shade.shape, bool)
    is_occupied, is_free = valid & (occ > occupied), valid & (occ < free)
    return [is_occupied, is_free, ~(is_occupied | is_free)]


@settings(max_examples=examples(150), deadline=None)
@given(
    hnp.arrays(np.uint8, st.tuples(st.integers(1, 6), st.integers(1, 6), st.sampled_from([1, 3, 4]))),
    st.booleans(), st.floats(0, 1), st.floats(0, 1), st.sampled_from(["trinary", "scale", "raw"]),
)
def test_classification_by_table_is_map_servers_rule(pixels: np.ndarray, negate: bool, a: float, b: float, mode: str) -> None:
    free, occupied = sorted((a, b))
    image = Image.fromarray(pixels[..., 0] if pixels.shape[-1] == 1 else pixels)
    got = classify(image, negate=negate, occupied_thresh=occupied, free_thresh=free, mode=mode)  # type: ignore[arg-type]
    want = map_server(pixels[..., 0] if pixels.shape[-1] == 1 else pixels, negate, occupied, free, mode)
    assert all(np.array_equal(g, w) for g, w in zip(got, want))


@settings(max_examples=examples(60), deadline=None)
@given(hnp.arrays(np.bool_, st.tuples(st.integers(1, 300), st.integers(1, 40))), st.floats(0.001, 10))
def test_the_banded_distance_field_is_scipys(free: np.ndarray, resolution: float) -> None:
    occupancy_map = map_from_array(np.where(free, 254, 0).astype(np.uint8), resolution=resolution)
    want = ndimage.distance_transform_edt(np.pad(occupancy_map.free, 1))[1:-1, 1:-1] * resolution
    assert np.array_equal(occupancy_map.distance_to_obstacle, want)


@settings(max_examples=examples(100), deadline=None)
@given(st.sampled_from([b"P1", b"P2", b"P3"]), st.integers(1, 65535), st.integers(1, 9), st.integers(1, 9), st.data())
def test_plain_netpbm_read_raw_is_what_pillow_reads_plain(magic: bytes, maxval: int, width: int, height: int, data) -> None:
    maxval = 1 if magic == b"P1" else maxval
    count = width * height * (3 if magic == b"P3" else 1)
    values = data.draw(st.lists(st.integers(0, maxval), min_size=count, max_size=count))
    spaces = data.draw(st.sampled_from([" ", "\n", " \t ", "\r\n"]))
    header = magic + b"\n# made by a test\n%d %d\n" % (width, height) + (b"" if magic == b"P1" else b"%d\n" % maxval)
    plain = header + spaces.join(map(str, values)).encode() + b"\n"
    want, got = Image.open(io.BytesIO(plain)), Image.open(io.BytesIO(plain_to_raw(plain, "map")))
    assert got.mode == want.mode and np.array_equal(np.asarray(got), np.asarray(want))
