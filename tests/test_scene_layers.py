"""The 3D view's layers as plain data: what each scene node shows for a session's state.

The layer functions (:mod:`eltlvis_web.layers`) are called on a session's state, without a
server, and what they return is checked against the state: where the nodes and edges are and
their colours, the labels and where the LTLvis operators went, the sketches, the graph, the
plan's lanes, the live run's doors and boxes, the team, and a run's robot at a time.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import examples
from eltlvis_web import layers as L
from eltlvis_web import scene as S
from eltlvis_web.labels import Placed, overlap
from eltlvis_web.palette import BOX, DOOR, EDGE, GREEN, NEIGHBOUR, NODE, RED, SELECTED, SUFFIX, TEAM
from eltlvis_web.session import Session, State
from eltlvis_web.session.gestures import Drag
from planner.maps.clearance import Breach
from planner.planning.plan import Cost, Plan
from planner.roadmap import Roadmap

R = 0.1


def square() -> Session:
    """Four nodes round a 2 m square, edges all round."""
    s = Session()
    for x, y in ((0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)):
        s.add_node(x, y)
    for u, v in (("q0", "q1"), ("q1", "q2"), ("q2", "q3"), ("q3", "q0")):
        s.add_edge(u, v)
    return s


def ends(segs: np.ndarray) -> set[frozenset[tuple[float, float]]]:
    """Each segment as the set of its two end points (x, y), rounded."""
    return {frozenset((round(float(a[0]), 4), round(float(a[1]), 4)) for a in seg) for seg in segs}


roadmaps = st.integers(1, 12).flatmap(lambda n: st.tuples(
    st.lists(st.tuples(st.floats(-5, 5), st.floats(-5, 5)), min_size=n, max_size=n, unique=True),
    st.sets(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)).filter(lambda p: p[0] < p[1]))))


@settings(max_examples=examples(200), deadline=None)
@given(roadmaps, st.data())
def test_the_roadmap_layer_draws_each_node_where_it_is_and_each_edge_between_its_ends(made, data) -> None:
    points, pairs = made
    rm = Roadmap.model_validate({"nodes": [{"id": f"q{i}", "x": x, "y": y} for i, (x, y) in enumerate(points)],
                                 "edges": [{"u": f"q{u}", "v": f"q{v}"} for u, v in pairs]})
    selected = data.draw(st.sampled_from([None, *rm.ids]))
    layer = L.roadmap_layer(State(roadmap=rm, selected=selected), (), disc=R, radius=R)
    nodes = layer["/roadmap/nodes"]
    np.testing.assert_allclose(nodes.xy, np.array(points, dtype=np.float32))
    assert ends(layer["/roadmap/edges"].segs) == ends(np.array([[points[u], points[v]] for u, v in pairs], dtype=np.float32))
    neighbours = {f"q{v}" if f"q{u}" == selected else f"q{u}" for u, v in pairs if selected in (f"q{u}", f"q{v}")}
    expected = [SELECTED if q == selected else NEIGHBOUR if q in neighbours else NODE for q in rm.ids]
    assert [tuple(c) for c in nodes.colours] == expected
    assert layer["/roadmap/breaches"].empty and layer["/roadmap/obstacles"].empty


def test_a_dragged_node_is_previewed_where_the_pointer_is_with_its_edges_and_labels() -> None:
    s = square()
    layer = L.roadmap_layer(s.state, (), disc=R, radius=R, moving=("q2", 3.0, 3.0))
    assert tuple(layer["/roadmap/nodes"].xy[2]) == (3.0, 3.0)
    assert frozenset({(2.0, 0.0), (3.0, 3.0)}) in ends(layer["/roadmap/edges"].segs)
    labels, _ = L.label_layer(s.state, (), disc=R, radius=R, mpp=0.01, within=(-1, -1, 4, 4), moving=("q2", 3.0, 3.0))
    text, (x, y) = labels["/roadmap/labels"].items["q2"]
    assert text == "q2" and abs(x - 3.0) < 0.5 and abs(y - 3.0) < 0.5


def test_breaches_are_red_with_a_line_to_their_obstacle_and_a_reason_beside_them() -> None:
    s = square()
    breaches = (Breach("node", ("q1",), 0.1, (2.3, 0.0), (2.0, 0.0), 0.25),
                Breach("edge", ("q2", "q3"), 0.2, (1.0, 2.4), (1.0, 2.0), 0.25))
    layer = L.roadmap_layer(s.state, breaches, disc=R, radius=R)
    assert [tuple(c) for c in layer["/roadmap/nodes"].colours] == [NODE, RED, NODE, NODE]
    assert ends(layer["/roadmap/breaches"].segs) == {frozenset({(2.0, 2.0), (0.0, 2.0)})}
    assert layer["/roadmap/breaches"].colour == RED
    np.testing.assert_allclose(layer["/roadmap/obstacles"].xy, [[2.3, 0.0], [1.0, 2.4]])
    labels, _ = L.label_layer(s.state, breaches, disc=R, radius=R, mpp=0.01, within=(-1, -1, 4, 4))
    assert len(labels["/roadmap/breach_labels"].items) == 2


def test_labels_name_every_node_are_placed_apart_and_say_where_the_operators_went() -> None:
    s = square()
    s.set_mode("ltl")
    a, b = s.add_spec_node(0.0, 1.0, "q0"), s.add_spec_node(2.0, 1.0, "q2")
    s.add_spec_edge(a, b)
    mpp = 0.01
    layer, ops = L.label_layer(s.state, (), disc=R, radius=R, mpp=mpp, within=(-1, -1, 4, 4))
    nodes = layer["/roadmap/labels"].items
    assert sorted(nodes) == ["q0", "q1", "q2", "q3"] and nodes["q0"][0].endswith("▸")  # the start is marked
    assert list(ops) == [(a, b)] and len(layer["/spec/ops"].items) == 1
    placed = [xy for texts in (t for t in layer.values() if isinstance(t, L.Texts)) for _, xy in texts.items.values()]
    assert len(placed) == 4 + 2 + 1
    s.set_mode("roadmap")
    layer, ops = L.label_layer(s.state, (), disc=R, radius=R, mpp=mpp, within=(-1, -1, 4, 4))
    assert ops == {} and not layer["/spec/labels"].items  # the graph is drawn only in LTL mode


def test_labels_do_not_overlap_at_the_zoom_they_were_placed_for() -> None:
    s = square()
    for mpp in (0.005, 0.02):
        layer, _ = L.label_layer(s.state, (), disc=R, radius=R, mpp=mpp, within=(-1, -1, 4, 4))
        placed = [Placed(xy, (S.measure(text)[0] * mpp / 2, S.measure(text)[1] * mpp / 2))
                  for t in layer.values() if isinstance(t, L.Texts) for text, xy in t.items.values()]
        assert not any(overlap(p, q) for i, p in enumerate(placed) for q in placed[i + 1:])


def test_sketches_their_samples_and_best_matching_paths_and_a_team_robots_strokes_in_its_colour() -> None:
    s = square()
    s.sketch([[0.0, 0.1], [1.0, 0.1], [2.0, 0.1]])
    s.add_robot("q3")
    s.sketch([[0.1, 2.0], [0.1, 1.0], [0.1, 0.0]])
    s.assign_sketch(1, "r1")
    layer = L.sketch_layer(s.state, radius=R)
    assert len(layer["/sketch/strokes"].segs) == 2 and len(layer["/sketch/robot/r1"].segs) == 2
    assert layer["/sketch/robot/r1"].colour == TEAM[0]
    assert len(layer["/bmp/paths"].segs) == 2  # q0 → q1 and q3 → q0
    assert len(layer["/sketch/samples"].xy) == sum(len(sk.match.samples) for sk in s.state.sketches)


def test_the_stroke_being_drawn_and_its_live_path() -> None:
    s = square()
    s.set_mode("sketch")
    s.press(1, 0.0, 0.0)
    assert L.stroke_layer(s.stroke, s.stroke_match, s.state.roadmap, radius=R)["/sketch/live"].empty  # one point
    for x in (0.5, 1.0, 1.5, 2.0):
        s.drag_to(1, x, 0.05)
    layer = L.stroke_layer(s.stroke, s.stroke_match, s.state.roadmap, radius=R)
    assert len(layer["/sketch/live"].segs) == 4 and len(layer["/bmp/live"].segs) == 1


def test_the_ltlvis_graph_is_drawn_in_ltl_mode_with_its_start_selection_arrows_and_loops() -> None:
    s = square()
    a = s.add_spec_node(0.0, 1.0, "q0")
    b = s.add_spec_node(2.0, 1.0, "q2", color="red")
    s.add_spec_edge(a, b)
    s.add_spec_edge(b, b)
    s.set_spec_node(a, start=True)
    assert L.spec_layer(s.state, radius=R)["/spec/nodes"].empty  # Roadmap mode: not shown
    s.set_mode("ltl")
    s.select_spec_node(b)
    layer = L.spec_layer(s.state, radius=R)
    assert [tuple(c) for c in layer["/spec/nodes"].colours] == [GREEN, RED]
    np.testing.assert_allclose(layer["/spec/rings"].xy, [[0.0, 1.0], [2.0, 1.0]])  # start, then selected
    assert len(layer["/spec/arrows"].segs) == 1 and len(layer["/spec/loops"].segs) > 0


def test_an_ltlvis_edge_dragged_out_is_a_rubber_band_to_the_pointer() -> None:
    drags = [Drag("spec", (0.0, 1.0), "v0", (1.5, 1.0)), Drag("node", (0.0, 0.0), "q0", (3.0, 3.0)),
             Drag("spec", (2.0, 1.0), "v1")]
    segs = L.drag_layer(drags, radius=R)["/spec/rubber"].segs
    assert segs[:, :, :2].tolist() == [[[0.0, 1.0], [1.5, 1.0]]]


def test_the_plan_runs_in_lanes_left_of_each_move_with_an_arrow_each_and_a_wait_is_a_ring() -> None:
    s = square()
    plan = Plan(formula="F q2", start="q0", prefix=["q0", "q1"], suffix=["q2"], cost=Cost(prefix=2, suffix=0, total=2))
    layer = L.plan_layer(s.state.roadmap, plan, radius=R)
    prefix = layer["/plan/prefix"].segs[:, :, :2]
    np.testing.assert_allclose(prefix, [[[0.0, L.PLAN_LANE * R], [2.0, L.PLAN_LANE * R]],
                                        [[2.0 - L.PLAN_LANE * R, 0.0], [2.0 - L.PLAN_LANE * R, 2.0]]], atol=1e-6)
    assert len(layer["/plan/prefix_arrows"].segs) == 2
    np.testing.assert_allclose(layer["/plan/wait"].xy, [[2.0, 2.0]])
    assert [tuple(c) for c in layer["/plan/wait"].colours] == [SUFFIX] and layer["/plan/suffix"].empty
    nothing = L.plan_layer(s.state.roadmap, None, radius=R)
    assert all(shape.empty for shape in nothing.values())
    back = L.plan_layer(s.state.roadmap, plan, radius=R, way=[(1.0, -1.0), (0.0, 0.0)])  # a pushed robot's way back
    assert len(back["/plan/prefix"].segs) == 3


def test_a_live_runs_closed_doors_and_boxes() -> None:
    s = square()
    s.set_formula("G F q2")
    live = s.start_live()
    s.toggle_door("q1", "q2")
    s.drop_box(1.0, 1.0)
    layer = L.live_layer(live, radius=R)
    door = layer["/live/doors"].segs[:, :, :2]
    assert layer["/live/doors"].colour == DOOR and door.mean(axis=(0, 1)).tolist() == pytest.approx([2.0, 1.0])
    np.testing.assert_allclose(layer["/live/boxes"].xy, [[1.0, 1.0]])
    assert [tuple(c) for c in layer["/live/boxes"].colours] == [BOX]
    assert all(shape.empty for shape in L.live_layer(None, radius=R).values())
    robot = L.live_robot_layer(live, radius=R)
    assert robot["/robot/body"].xy.tolist() == [list(live.pose[:2])]


def test_the_team_starts_plans_and_robots_at_a_time_in_their_colours() -> None:
    s = square()
    s.add_robot("q0")
    s.add_robot("q2")
    layer = L.team_layer(s.state, radius=R)
    np.testing.assert_allclose(layer["/team/starts"].xy, [[0.0, 0.0], [2.0, 2.0]])
    assert [tuple(c) for c in layer["/team/starts"].colours] == [TEAM[0], TEAM[1]]
    assert layer["/team/plan/r1"].empty  # no plan yet
    s.set_formula("G F q1 & G F q3")
    s.plan_team()
    s.simulate_team(1)
    layer = L.team_layer(s.state, radius=R)
    assert not layer["/team/plan/r1"].empty and layer["/team/plan/r2"].colour == TEAM[1]
    run = s.state.team_run
    at = L.team_run_layer(s.state, run.duration, robot=0.2)
    ends_at = [run.runs[name].trajectory[-1, 1:3] for name in ("r1", "r2")]
    np.testing.assert_allclose(at["/team/robots"].xy, np.array(ends_at, dtype=np.float32))


def test_a_recorded_run_shows_the_robot_where_it_was_at_a_time_and_its_trail_so_far() -> None:
    traj = np.array([[0.0, 0.0, 0.0, 0.0], [1.0, 1.0, 0.0, 0.0], [2.0, 2.0, 0.0, 1.57]])
    layer = L.run_layer(traj, 1.5, robot=0.2, radius=R)
    assert layer["/robot/body"].xy.tolist() == [[1.0, 0.0]] and layer["/robot/body"].radius == 0.2
    assert layer["/trail/line"].segs[:, :, :2].tolist() == [[[0.0, 0.0], [1.0, 0.0]]]
    assert L.run_layer(traj, 0.0, robot=0.2, radius=R)["/trail/line"].empty
    none = L.run_layer(None, 0.0, robot=0.2, radius=R)
    assert none["/robot/body"].empty and none["/trail/line"].empty


def test_edges_are_grey_and_node_discs_follow_the_size_given() -> None:
    layer = L.roadmap_layer(square().state, (), disc=0.05, radius=R)
    assert layer["/roadmap/edges"].colour == EDGE and layer["/roadmap/nodes"].size == 0.05
    assert layer["/roadmap/edges"].width == pytest.approx(min(0.05 * 0.5, R * 0.3))
