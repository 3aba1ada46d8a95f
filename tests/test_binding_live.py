"""The live run through the binding (viser's websocket protocol, no browser): Run live, a click
on an edge closes its door, a click elsewhere drops a box, a drag of the robot pushes it."""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Iterator

import numpy as np
import pytest

from eltlvis_web.app import App
from eltlvis_web.session import Session
from planner.geometry import point_segment_distance
from test_binding import LAB, Browserless, positions, serving, wait_for


@pytest.fixture()
def served(tmp_path: Path) -> Iterator[tuple[App, Browserless]]:
    shutil.copytree(LAB, tmp_path / "lab")
    session = Session(tmp_path / "lab" / "lab.yaml", workdir=tmp_path / "work")
    session.set_formula("G F q2 & G F q0")
    with serving(session, {"lab": tmp_path / "lab" / "lab.yaml"}) as served_app:
        yield served_app


def drawn_route(app: App) -> set[frozenset[str]]:
    """The roadmap edges the drawn plan runs along: the plan's arrows sit at the middle of each step."""
    roadmap = app.session.state.roadmap
    middles = {frozenset((e.u, e.v)): ((roadmap.node(e.u).x + roadmap.node(e.v).x) / 2,
                                      (roadmap.node(e.u).y + roadmap.node(e.v).y) / 2) for e in roadmap.edges}
    out = set()
    for name in ("/plan/prefix_arrows", "/plan/suffix_arrows"):
        handle = app.view.lines.get(name)
        for a, b in np.asarray(handle.points)[:, :, :2] if handle is not None else []:
            m = (a + b) / 2
            out.add(min(middles, key=lambda e: np.hypot(middles[e][0] - m[0], middles[e][1] - m[1])))
    return out


def test_live_run_doors_boxes_and_push(served: tuple[App, Browserless]) -> None:
    app, client = served
    s = app.session
    client.gui(app.panel.live, "Run live")
    live = wait_for(lambda: s.live)
    wait_for(lambda: live.leg is not None and live.time > 0.5)
    u, v = live.leg
    a, b = s.state.roadmap.node(u), s.state.roadmap.node(v)
    assert frozenset((u, v)) in drawn_route(app)
    client.click((a.x + b.x) / 2, (a.y + b.y) / 2)
    wait_for(lambda: (min(u, v), max(u, v)) in live.closed)
    wait_for(lambda: frozenset((u, v)) not in drawn_route(app))
    wait_for(lambda: "/live/doors" in app.view.bands and app.view.bands["/live/doors"].handle.visible)
    assert f"{u}–{v} closed" in wait_for(lambda: app.panel.live_text.content)
    client.click(0.3, 1.0)
    wait_for(lambda: len(live.boxes) == 1 and "/live/boxes" in app.view.meshes
             and len(positions(app, "/live/boxes")) == 1)
    assert positions(app, "/live/boxes") == pytest.approx(np.array([[0.3, 1.0]]))
    x, y, _ = live.pose
    client.drag("/map/image", [(x, y), (x + 0.1, y + 0.2), (1.2, 2.5)])
    wait_for(lambda: any(r.reason.startswith("pushed to (1.20, 2.50)") for r in live.replans))
    assert live.stopped is not None and live.off_roadmap  # the door still cuts q0 off: it waits where it is
    client.click((a.x + b.x) / 2, (a.y + b.y) / 2)
    wait_for(lambda: (min(u, v), max(u, v)) not in live.closed)

    def way_drawn() -> bool:  # the way back through free space is the start of the drawn route
        arrows = app.view.lines.get("/plan/prefix_arrows")
        if arrows is None or len(live.way) < 2 or not len(arrows.points):
            return False
        a, b = np.asarray(arrows.points)[0, :, :2]
        return point_segment_distance(tuple((a + b) / 2), live.way[0], live.way[1]) < 0.1
    wait_for(way_drawn)
    client.gui(app.panel.live, "End live")
    wait_for(lambda: s.live is None and s.state.execution is not None)
    assert s.script().actions[-1]["do"] == "execute"
    assert [e for e in s.script().actions[-1]["events"] if "block" in e] == [{"t": live.events[0].t, "block": [u, v]}]
