"""Map labels: placed apart (no two boxes overlap, none covers a node disc) on every bundled
example and on random LTLvis graphs, in the browser's sizes and in the picture's; each clearance
breach carries its reason beside its red item."""

from __future__ import annotations

import itertools
import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import examples
from eltlvis_web import scene as S
from eltlvis_web.labels import Disc, MapLabels, Placed, Wanted, breach_text, covers, leaders, map_labels, overlap, place
from eltlvis_web.picture import RED, draw_picture, picture_frame, placed_labels
from eltlvis_web.session import Session
from eltlvis_web.session.intents import SessionScript, perform
from planner.ltlvis import SLOTS, SpecGraph, allowed_labels
from planner.maps import map_from_array
from planner.maps.clearance import breaches
from planner.roadmap import Roadmap

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "examples").glob("*.json"))
SLOW_INTENTS = {"plan", "simulate", "plan_team", "simulate_team", "save_roadmap", "execute"}
"""What an example does that does not change what is labelled (left out: it takes seconds)."""


def assert_apart(labels: MapLabels, placed: dict[str, Placed]) -> None:
    """Every label is placed, no two boxes overlap and none covers a disc."""
    assert set(placed) == set(labels.texts)
    spots = list(placed.items())
    for (ka, a), (kb, b) in itertools.combinations(spots, 2):
        assert not overlap(a, b), f"{ka} {a.box} overlaps {kb} {b.box}"
    for key, p in spots:
        for disc in labels.discs:
            assert not covers(p, disc), f"{key} {p.box} covers the disc {disc}"


def example_session(path: Path, tmp_path: Path) -> Session:
    """The example's session after every action that changes what is drawn (no planning, no run)."""
    script = SessionScript.model_validate(json.loads(path.read_text()))
    session = Session(script.map, roadmap=script.roadmap, sha256=script.sha256, workdir=tmp_path, autosave=False)
    perform(session, [a for a in script.actions if a["do"] not in SLOW_INTENTS])
    return session


def fitted_px_per_m(bounds: tuple[float, float, float, float]) -> float:
    """Screen pixels per metre of the map fitted into the browser's canvas at 1280×800."""
    x0, y0, x1, y1 = bounds
    return min(800 / (y1 - y0), 1000 / (x1 - x0)) / 1.03


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_the_labels_of_every_bundled_example_are_apart_in_the_browser_and_the_picture(path: Path, tmp_path: Path) -> None:
    session = example_session(path, tmp_path)
    st_ = session.state
    for spec in (st_.spec, None):  # LTL mode shows the graph; the other modes do not
        labels = S.scene_labels(st_.roadmap, spec, session.breaches, node_r=session.node_radius,
                                spec_r=2 * session.node_radius, within=session.bounds)
        for zoom in (0.5, 1.0, 2.0):
            assert_apart(labels, labels.place(zoom * fitted_px_per_m(session.bounds)))
    labels, placed = placed_labels(occupancy_map=session.map, roadmap=st_.roadmap, spec=st_.spec,
                                   sketches=[(s.points, s.match) for s in st_.sketches], breaches=session.breaches)
    assert_apart(labels, placed)
    if st_.spec is not None:
        assert {f"op:{e.u}-{e.v}" for e in st_.spec.edges} <= set(placed)


@st.composite
def drawings(draw: st.DrawFn) -> tuple[Roadmap, SpecGraph]:
    """A roadmap and an LTLvis graph on a small grid of spots, so that nodes crowd, coincide and
    sit on each other's edges; any allowed edge labels, self-loops and pairs both ways."""
    spot = st.tuples(st.integers(0, 6), st.integers(0, 6)).map(lambda p: (0.4 * p[0], 0.4 * p[1]))
    n = draw(st.integers(1, 8))
    ids = [f"n{i}" for i in range(n)]
    nodes = []
    for i in ids:
        x, y = draw(spot)
        nodes.append({"id": i, "label": draw(st.sampled_from(["p", "office1", "a | b", "kitchen_table"])),
                      "color": draw(st.sampled_from(["green", "red"])), "x": x, "y": y})
    pairs = draw(st.lists(st.tuples(st.sampled_from(ids), st.sampled_from(ids)), max_size=14, unique=True))
    ops = allowed_labels()
    edges = [dict(zip(("u", "v", *SLOTS), (u, v, *draw(st.sampled_from(ops))))) for u, v in pairs]
    spec = SpecGraph.model_validate({"nodes": nodes, "start": ids[0], "edges": edges})
    where = draw(st.lists(spot, min_size=1, max_size=10, unique=True))
    roadmap = Roadmap.model_validate({"nodes": [{"id": f"q{i}", "x": x, "y": y} for i, (x, y) in enumerate(where)],
                                      "edges": [], "start": "q0"})
    return roadmap, spec


@settings(max_examples=examples(150), deadline=None)
@given(drawings(), st.floats(20, 400), st.integers(0, 3))
def test_labels_of_random_graphs_are_apart_at_any_zoom(drawing: tuple[Roadmap, SpecGraph], px_per_m: float,
                                                       robots: int) -> None:
    roadmap, spec = drawing
    labels = S.scene_labels(roadmap, spec, (), node_r=0.06, spec_r=0.12, within=(-0.2, -0.2, 2.6, 2.6))
    assert_apart(labels, labels.place(px_per_m))
    labels, placed = placed_labels(roadmap=roadmap, spec=spec)
    assert_apart(labels, placed)
    starts = {f"r{k}": (n.x, n.y) for k, n in enumerate(roadmap.nodes[:robots])}  # a team's names, as the picture has
    labels = map_labels(roadmap, spec, (), S.measure, node_r=0.06, spec_r=0.12, robots=starts)
    assert_apart(labels, labels.place(px_per_m))


def test_a_label_that_fits_nowhere_near_goes_farther_out() -> None:
    crowd = [Disc(x * 0.1, y * 0.1, 0.06) for x in range(-5, 6) for y in range(-5, 6)]
    wanted = [Wanted(f"l{i}", (60.0, 16.0), "node", ((0.0, 0.0),), 0.06) for i in range(12)]
    placed = place(wanted, crowd, px_per_m=100.0)
    assert_apart(MapLabels({w.key: w.key for w in wanted}, wanted, crowd, {w.key: "nodes" for w in wanted}), placed)
    assert max(math.hypot(*p.centre) for p in placed.values()) > 0.5  # beyond the crowd


def test_placement_does_not_depend_on_anything_but_its_input() -> None:
    roadmap = Roadmap.model_validate({"nodes": [{"id": f"q{i}", "x": i % 3 * 0.3, "y": i // 3 * 0.3} for i in range(9)],
                                      "edges": []})
    first = S.scene_labels(roadmap, None, (), node_r=0.05, spec_r=0.1).place(150.0)
    again = S.scene_labels(roadmap, None, (), node_r=0.05, spec_r=0.1).place(150.0)
    assert first == again


# ---------------------------------------------------------------------- breach reasons

RES = 0.05
ROOM = np.full((60, 60), 254, dtype=np.uint8)  # 3 m x 3 m
ROOM[0, :] = ROOM[-1, :] = ROOM[:, 0] = ROOM[:, -1] = 0
ROOM[28:32, 20:40] = 0  # a block in the middle, y = 1.4 .. 1.6 m
MAP = map_from_array(ROOM, resolution=RES)
ROADMAP = Roadmap.model_validate({
    "nodes": [{"id": "a", "x": 0.6, "y": 0.6}, {"id": "b", "x": 2.4, "y": 0.6}, {"id": "c", "x": 0.6, "y": 1.7},
              {"id": "d", "x": 2.4, "y": 1.7}, {"id": "e", "x": 1.5, "y": 1.78}],
    "edges": [{"u": "a", "v": "b"}, {"u": "c", "v": "d"}, {"u": "a", "v": "c"}],
    "clearance": 0.25,
})


def test_each_breached_item_carries_its_reason_beside_it() -> None:
    found = breaches(ROADMAP, MAP)
    assert {b.where for b in found} == {"node e", "edge c–d"}
    labels = S.scene_labels(ROADMAP, None, found, node_r=0.04, spec_r=0.08, within=MAP.bounds)
    for px_per_m in (240.0, 480.0):  # the room (3 m) 720 and 1,440 pixels wide, as in the browser
        placed = labels.place(px_per_m)
        assert_apart(labels, placed)
        for b in found:
            key = f"breach:{b.where}"
            assert labels.texts[key] == breach_text(b.describe())
            assert b.why.split(";")[0] in labels.texts[key] and "the robot needs 0.25 m" in labels.texts[key]
            x0, y0, x1, y1 = placed[key].box
            gap = math.hypot(max(x0 - b.at[0], 0, b.at[0] - x1), max(y0 - b.at[1], 0, b.at[1] - y1))
            height = y1 - y0
            assert gap < 2 * height, f"{b.where}'s reason is {gap:.2f} m from it"  # beside it, on screen


def test_the_picture_draws_breaches_red_with_their_reasons_in_red() -> None:
    found = breaches(ROADMAP, MAP)
    image = np.asarray(draw_picture(occupancy_map=MAP, roadmap=ROADMAP, breaches=found), dtype=np.int16)
    bare = np.asarray(draw_picture(occupancy_map=MAP, roadmap=ROADMAP), dtype=np.int16)
    frame = picture_frame(occupancy_map=MAP, roadmap=ROADMAP)
    labels, placed = placed_labels(occupancy_map=MAP, roadmap=ROADMAP, breaches=found)
    assert_apart(labels, placed)

    def red_in(img: np.ndarray, box: tuple[float, float, float, float]) -> int:
        (u0, v1), (u1, v0) = frame(box[0], box[1]), frame(box[2], box[3])
        window = img[round(v0):round(v1), round(u0):round(u1)]
        return int((np.abs(window - np.asarray(RED)).max(axis=2) <= 40).sum())

    for b in found:
        box = placed[f"breach:{b.where}"].box
        assert red_in(image, box) > 50 and red_in(bare, box) == 0
        u, v = frame(*b.at)
        assert (np.abs(image[round(v) - 2:round(v) + 3, round(u) - 2:round(u) + 3] - RED).max(axis=2) <= 40).any()


def test_a_click_on_an_operator_label_where_it_was_placed_selects_its_edge(tmp_path: Path) -> None:
    s = example_session(ROOT / "examples" / "office-ordered-patrol.json", tmp_path)
    s.set_mode("ltl")
    spec = s.state.spec
    labels = S.scene_labels(s.state.roadmap, spec, (), node_r=s.node_radius, spec_r=2 * s.node_radius, within=s.bounds)
    placed = labels.place(fitted_px_per_m(s.bounds))
    s.edge_labels = {(e.u, e.v): placed[f"op:{e.u}-{e.v}"].centre for e in spec.edges}  # as the binding does
    for e in spec.edges:
        s.click(*placed[f"op:{e.u}-{e.v}"].centre)
        assert s.state.spec_selected == ("edge", (e.u, e.v))


def test_a_label_placed_far_from_its_item_has_a_line_to_it() -> None:
    crowd = [Disc(x * 0.1, y * 0.1, 0.04) for x in range(-5, 6) for y in range(-5, 6)]
    wanted = [Wanted(f"l{i}", (60.0, 16.0), "node", ((0.0, 0.0),), 0.04) for i in range(6)]
    labels = MapLabels({w.key: w.key for w in wanted}, wanted, np.array(crowd), {w.key: "nodes" for w in wanted})
    placed = labels.place(100.0)
    lines = leaders(labels, placed, 100.0)
    far = {k for k, p in placed.items() if math.hypot(*p.centre) > 0.04 + 2 * 0.16 + math.hypot(*p.half)}
    assert far and len(lines) >= len(far)
    for _, start, end in lines:
        assert math.isclose(math.hypot(*start), 0.04)  # from the rim of the item's disc
        assert any(math.isclose(end[0], min(max(0.0, p.box[0]), p.box[2])) and
                   math.isclose(end[1], min(max(0.0, p.box[1]), p.box[3])) for p in placed.values())  # to a box
