"""The maps the project ships: the report's lab and an office floor."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import networkx as nx
import numpy as np
import pytest
from scipy import ndimage

from planner.maps import load_map, open_roadmap
from test_maps_autoroadmap import check_clearance, check_connected

ROOT = Path(__file__).resolve().parent.parent
LAB = ROOT / "maps" / "lab" / "lab.yaml"
OFFICE = ROOT / "maps" / "office" / "office.yaml"


def draw_maps():
    spec = importlib.util.spec_from_file_location("draw_maps", ROOT / "scripts" / "draw_maps.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_lab_room_and_scan_look() -> None:
    m = load_map(LAB)
    assert m.resolution == 0.01
    vs, us = np.nonzero(m.free)
    x, y = m.pixel_to_world(us, vs)
    # the room: 1.85 m × 4.30 m from (0, 0), give or take the scan's rough walls
    assert x.min() == pytest.approx(0.0, abs=0.05) and x.max() == pytest.approx(1.85, abs=0.05)
    assert y.min() == pytest.approx(0.0, abs=0.05) and y.max() == pytest.approx(4.30, abs=0.05)
    # a scan, not an empty box: unknown outside, furniture inside, walls several pixels thick
    assert m.unknown[0].all() and m.unknown[:, 0].all()
    inside = np.zeros_like(m.free)
    inside[vs.min() : vs.max() + 1, us.min() : us.max() + 1] = True
    assert (m.unknown & inside).sum() > 500
    assert (m.occupied & inside).sum() > 1000
    assert 0.7 < m.free.sum() * m.resolution**2 / (1.85 * 4.30) < 0.95


def test_lab_roadmap_serves_both_experiments() -> None:
    m = load_map(LAB)
    rm, warnings = open_roadmap(m)
    assert warnings == []
    assert rm.ids == ("q0", "q1", "q2", "q3", "q4", "q5") and rm.start == "q0"
    assert all(rm.node(q).props == (q,) for q in rm.ids)
    g = rm.graph()
    assert g.has_edge("q0", "q1")  # experiment 1: (q0 -> X q1) && (q0 && F q2)
    assert rm.node("q0").y < 0.6  # near one end of the room
    # experiment 2 loops between q1 and q2: two routes of different length, so a sketch can matter
    routes = sorted(nx.path_weight(g, p, "weight") for p in nx.all_simple_paths(g, "q1", "q2"))
    assert len(routes) >= 2 and routes[1] - routes[0] > 0.1
    check_clearance(m, rm, 0.25)
    check_connected(rm)


def test_office_floor() -> None:
    m = load_map(OFFICE)
    width, height = m.size_m
    assert 20 <= max(width, height) <= 40 and m.resolution == 0.05
    rm, warnings = open_roadmap(m)
    assert warnings == []
    props = {p for n in rm.nodes for p in n.props}
    assert {"kitchen", "lab", "office1", "printer", "meeting", "corridor"} <= props
    assert any(len(n.props) > 1 for n in rm.nodes)
    check_clearance(m, rm, 0.25)
    check_connected(rm)
    # doors at least 0.9 m wide: a robot centre keeping 0.42 m (+ noise) from walls reaches every room
    distance = ndimage.distance_transform_edt(np.pad(m.free, 1))[1:-1, 1:-1] * m.resolution
    labels, _ = ndimage.label(distance >= 0.42, structure=np.ones((3, 3)))
    rooms = [n for n in rm.nodes if "corridor" not in n.props]
    reached = {int(labels[v, u]) for n in rooms for u, v in [map(int, m.pixel_of(n.x, n.y))]}
    assert len(reached) == 1 and 0 not in reached


def test_checked_in_maps_are_what_the_script_draws() -> None:
    module = draw_maps()
    for name in module.MAPS:
        _, pixels, roadmap_data = module.draw(name)
        assert module.pgm(pixels) == (ROOT / "maps" / name / f"{name}.pgm").read_bytes(), (
            f"maps/{name} is stale: run python scripts/draw_maps.py"
        )
        rm, _ = open_roadmap(load_map(ROOT / "maps" / name / f"{name}.yaml"))
        assert [n.id for n in rm.nodes] == [n["id"] for n in roadmap_data["nodes"]]
