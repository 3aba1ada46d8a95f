"""The session picture: colours where the map, roadmap, sketches, graph, plan and robot are."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import examples
from eltlvis_web.picture import (
    BMP, GREEN, MIN_WIDTH, NODE, PREFIX, RED, SAMPLE, STROKE, SUFFIX, TARGET, TRAIL, caption_lines, draw_picture,
    picture_frame, png_bytes, session_picture,
)
from eltlvis_web.session import Session
from planner import ltlvis
from planner.maps import map_from_array
from planner.planning.plan import Cost, Plan, SketchReport
from planner.roadmap import Roadmap
from planner.sketch import match_sketch
from robot_sim import simulate

RES = 0.02
ROOM = np.full((150, 100), 254, dtype=np.uint8)  # 2 m x 3 m, walls one pixel thick
ROOM[0, :] = ROOM[-1, :] = ROOM[:, 0] = ROOM[:, -1] = 0
ROOM[70:80, 60:100] = 0  # a wall stub on the right at y = 1.4 .. 1.6 m
MAP = map_from_array(ROOM, resolution=RES)
ROADMAP = Roadmap.model_validate({
    "nodes": [{"id": "a", "x": 0.5, "y": 0.5}, {"id": "b", "x": 1.5, "y": 0.5},
              {"id": "c", "x": 0.5, "y": 2.5}, {"id": "d", "x": 1.5, "y": 2.5}],
    "edges": [{"u": "a", "v": "b"}, {"u": "a", "v": "c"}, {"u": "c", "v": "d"}],
})
PLAN = Plan(formula="F d", start="b", prefix=["b", "a"], suffix=["c", "d"],
            cost=Cost(prefix=1.0, suffix=2.0, total=3.0))


def pixels(image) -> np.ndarray:
    return np.asarray(image, dtype=np.int16)


def near(image: np.ndarray, point: tuple[float, float], colour, radius: int = 4, tol: int = 12) -> bool:
    """Some pixel within ``radius`` of ``point`` has ``colour`` (within ``tol`` per channel)."""
    u, v = round(point[0]), round(point[1])
    window = image[max(v - radius, 0):v + radius + 1, max(u - radius, 0):u + radius + 1]
    return bool((np.abs(window - np.asarray(colour)).max(axis=2) <= tol).any())


def along(frame, roadmap: Roadmap, u: str, v: str, t: float) -> tuple[float, float]:
    a, b = roadmap.node(u), roadmap.node(v)
    return frame(a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t)


def test_nodes_are_black_and_the_plan_runs_in_two_colours_where_its_moves_are() -> None:
    frame = picture_frame(occupancy_map=MAP, roadmap=ROADMAP)
    image = pixels(draw_picture(occupancy_map=MAP, roadmap=ROADMAP, plan=PLAN, formula="F d"))
    bare = pixels(draw_picture(occupancy_map=MAP, roadmap=ROADMAP, formula="F d"))
    for n in ROADMAP.nodes:
        u, v = frame(n.x, n.y)
        assert np.abs(image[round(v), round(u)] - NODE).max() <= 10, n.id
    for (u, v), colour in [(("b", "a"), PREFIX), (("a", "c"), PREFIX), (("c", "d"), SUFFIX), (("d", "c"), SUFFIX)]:
        for t in (0.3, 0.45):
            assert near(image, along(frame, ROADMAP, u, v, t), colour), (u, v, t)
            assert not near(bare, along(frame, ROADMAP, u, v, t), colour)
    # the move a-b is only in the prefix (b to a), and c-d only in the suffix
    assert not near(image, along(frame, ROADMAP, "a", "b", 0.5), SUFFIX, radius=6)
    assert not near(image, along(frame, ROADMAP, "c", "d", 0.5), PREFIX, radius=6)


def test_the_two_directions_of_a_move_lie_in_different_lanes() -> None:
    """The suffix goes c → d and back: the two lanes lie on either side of the edge, and each
    move's arrow sits 60 % along its own direction."""
    frame = picture_frame(occupancy_map=MAP, roadmap=ROADMAP)
    image = pixels(draw_picture(occupancy_map=MAP, roadmap=ROADMAP, plan=PLAN))
    u, v = along(frame, ROADMAP, "c", "d", 0.3)
    column = image[round(v) - 8:round(v) + 9, round(u)]
    rows = np.flatnonzero(np.abs(column - SUFFIX).max(axis=1) <= 12)
    assert rows.min() < 8 < rows.max()  # suffix pixels above and below the edge's centre line


def test_the_map_is_north_up_and_small_maps_are_scaled_up() -> None:
    frame = picture_frame(occupancy_map=MAP, roadmap=ROADMAP)
    x0, y0, x1, y1 = MAP.bounds
    (ul, vt), (ur, vb) = frame(x0, y1), frame(x1, y0)
    zoom = round(TARGET / 150)  # a 150 px tall map, enlarged by a whole factor to about TARGET
    assert zoom > 1 and vt == 0 and vb == pytest.approx(150 * zoom)
    assert ur - ul == pytest.approx(100 * zoom)
    image = pixels(draw_picture(occupancy_map=MAP, roadmap=Roadmap()))
    wall = frame(1.9, 1.5)  # inside the wall stub at the right
    free = frame(1.0, 1.0)
    assert image[round(wall[1]), round(wall[0])].max() < 120  # walls stay dark
    assert image[round(free[1]), round(free[0])].min() > 240  # free space is white
    assert image.shape[1] >= MIN_WIDTH


def test_a_large_map_is_scaled_down_to_the_target() -> None:
    big = map_from_array(np.full((2200, 1000), 254, dtype=np.uint8), resolution=0.05)
    frame = picture_frame(occupancy_map=big)
    assert abs(frame(0.0, 0.0)[1] - TARGET) < 1.5


def test_sketch_layers_samples_bmp_and_stroke() -> None:
    stroke = [(0.55, 0.55), (1.0, 0.6), (1.45, 0.58)]
    match = match_sketch(ROADMAP, stroke, distance=0.2)
    frame = picture_frame(occupancy_map=MAP, roadmap=ROADMAP)
    image = pixels(draw_picture(occupancy_map=MAP, roadmap=ROADMAP, sketches=[(stroke, match)]))
    for x, y in match.samples:
        u, v = frame(x, y)
        assert np.abs(image[round(v), round(u)] - SAMPLE).max() <= 12
    # the BMP band (translucent gold over white) covers the edge a-b away from the stroke
    u, v = frame(1.0, 0.475)
    band = np.asarray(BMP) * 150 / 255 + 255 * (1 - 150 / 255)
    assert np.abs(image[round(v), round(u)] - band).max() <= 12
    assert near(image, frame(0.8, 0.583), STROKE, radius=2)


def test_ltlvis_discs_are_green_and_red_with_roadmap_nodes_on_top() -> None:
    graph = ltlvis.add_node(ltlvis.SpecGraph(), "a", 0.5, 0.5)
    graph = ltlvis.add_node(graph, "c", 0.5, 2.5, "red")
    graph = ltlvis.add_edge(graph, "n0", "n1")
    frame = picture_frame(occupancy_map=MAP, roadmap=ROADMAP)
    image = pixels(draw_picture(occupancy_map=MAP, roadmap=ROADMAP, spec=graph))
    radius = 0.012 * 3.0  # the roadmap node's radius in metres (1.2 % of the map's extent)
    for node, colour in ((graph.nodes[0], GREEN), (graph.nodes[1], RED)):
        u, v = frame(node.x + 1.1 * radius, node.y - 1.1 * radius)  # inside the disc, outside node and edges
        pixel = image[round(v), round(u)]
        tinted = np.asarray(colour) * 150 / 255 + 255 * (1 - 150 / 255)
        assert np.abs(pixel - tinted).max() <= 12
        u, v = frame(node.x, node.y)
        assert np.abs(image[round(v), round(u)] - NODE).max() <= 10


def test_the_robot_trail_ends_at_the_final_pose() -> None:
    run = simulate(ROADMAP, PLAN, occupancy_map=MAP)
    frame = picture_frame(occupancy_map=MAP, roadmap=ROADMAP)
    image = pixels(draw_picture(occupancy_map=MAP, roadmap=ROADMAP, run=run))
    x, y = run.trajectory[-1, 1:3]
    r = 0.17
    hits = sum(near(image, frame(x + r * math.cos(a), y + r * math.sin(a)), TRAIL, radius=2)
               for a in np.linspace(0, 2 * math.pi, 12, endpoint=False))
    assert hits >= 10  # the robot's outline, a circle of its radius round the last position


@pytest.mark.slow
@settings(max_examples=examples(20), deadline=None)
@given(st.lists(st.tuples(st.integers(1, 9), st.integers(1, 14)), min_size=1, max_size=12, unique=True))
def test_every_roadmap_node_is_drawn_black_where_it_is(cells) -> None:
    """Nodes on a 0.2 m lattice of the room (far enough apart not to overlap), edges in a chain."""
    nodes = [{"id": f"q{i}", "x": 0.2 * cx, "y": 0.2 * cy} for i, (cx, cy) in enumerate(cells)]
    edges = [{"u": f"q{i}", "v": f"q{i + 1}"} for i in range(len(cells) - 1)]
    roadmap = Roadmap.model_validate({"nodes": nodes, "edges": edges})
    frame = picture_frame(occupancy_map=MAP, roadmap=roadmap)
    image = pixels(draw_picture(occupancy_map=MAP, roadmap=roadmap))
    for n in roadmap.nodes:
        u, v = frame(n.x, n.y)
        assert np.abs(image[round(v), round(u)] - NODE).max() <= 10


def test_a_bare_roadmap_without_a_map_is_framed_by_its_nodes() -> None:
    frame = picture_frame(roadmap=ROADMAP)
    image = pixels(draw_picture(roadmap=ROADMAP))
    for n in ROADMAP.nodes:
        u, v = frame(n.x, n.y)
        assert 0 < u < image.shape[1] and 0 < v < image.shape[0]
        assert np.abs(image[round(v), round(u)] - NODE).max() <= 10
    assert draw_picture().size[0] >= MIN_WIDTH  # nothing at all still makes a picture


def test_the_caption_says_formula_cost_route_sketch_status_and_robot() -> None:
    match = match_sketch(ROADMAP, [(1.5, 0.5), (0.5, 0.5), (0.5, 2.5)], distance=0.3)
    plan = PLAN.model_copy(update={"sketches": [SketchReport(index=0, status="followed", bmp=list(match.nodes))]})
    run = simulate(ROADMAP, plan, occupancy_map=MAP)
    lines = caption_lines("F d", plan, run, [([(1.5, 0.5)], match)])
    assert lines[0] == "formula: F d"
    assert lines[1] == "plan: cost 3.00 m = prefix 1.00 + suffix 2.00; prefix b a, then repeat c d"
    assert lines[2].startswith("sketch 1: best matching path b a c (CWPD ") and lines[2].endswith("; followed by the plan")
    assert lines[3].startswith("robot: finished, reached b a c d c; 0 collision(s)")


def test_session_picture_draws_the_graph_only_when_it_is_the_specification() -> None:
    s = Session(None, autosave=False)
    for node in ROADMAP.nodes:
        s.add_node(node.x, node.y, id=node.id)
    s.add_edge("a", "b")
    s.set_mode("ltl")
    s.add_spec_node(1.0, 1.5, label="b")
    with_graph = pixels(session_picture(s))
    s.set_formula("F b")
    typed = pixels(session_picture(s))
    tinted = np.asarray(GREEN) * 150 / 255 + 255 * (1 - 150 / 255)
    assert (np.abs(with_graph - tinted).max(axis=2) <= 12).sum() > 500
    assert (np.abs(typed - tinted).max(axis=2) <= 12).sum() == 0
    assert png_bytes(session_picture(s))[:8] == b"\x89PNG\r\n\x1a\n"
