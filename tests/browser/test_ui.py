"""The interface in a real headless Chromium: what only a browser can show.

The map renders (pixels), a click lands on the clicked map position, a mouse drag sketches a
stroke with its best matching path, Plan plans and the robot moves, a clearance breach shows its
reason beside the red item. Screenshots of each mode go
to ``out/screenshots/`` (see ``browser_harness.py``).
"""

from __future__ import annotations

import math
from typing import Iterator

import numpy as np
import pytest

from browser_harness import Ui, need_a_browser, open_ui, wait_for
from eltlvis_web import scene as S
from eltlvis_web.labels import breach_text
from planner.maps.clearance import Breach

need_a_browser()
pytestmark = pytest.mark.browser


@pytest.fixture(scope="module")
def ui(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Ui]:
    with open_ui(tmp_path_factory.mktemp("browser")) as out:
        yield out


def test_the_map_renders_north_up_with_the_roadmap_on_it(ui: Ui) -> None:
    s = ui.session
    ui.settle()
    px = ui.pixels()
    x0, y0, x1, y1 = s.bounds
    for q in s.state.roadmap.nodes:  # every node's disc is drawn where the node is
        u, v = ui.screen(q.x, q.y)
        r, g, b = px[int(v), int(u)]
        assert max(r, g, b) < 60, f"node {q.id} not drawn at its place (pixel {r, g, b})"
    free = ui.screen(0.9, 2.2)  # open floor of the lab: light
    assert px[int(free[1]), int(free[0])].mean() > 200
    outside = ui.screen(x1 + 0.3, (y0 + y1) / 2)  # beside the map: the page background
    assert px[int(outside[1]), int(outside[0])].mean() > 200
    q0, q2 = (s.state.roadmap.node(q) for q in ("q0", "q2"))
    assert ui.screen(q0.x, q0.y)[1] > ui.screen(q2.x, q2.y)[1]  # south (q0) is below north (q2)
    ui.shot("sketch-mode-start.png")


def test_a_click_in_roadmap_mode_adds_a_node_at_the_clicked_position(ui: Ui) -> None:
    s = ui.session
    s.set_mode("roadmap")
    ui.settle()
    n = len(s.state.roadmap.nodes)
    ui.page.mouse.click(*ui.screen(1.25, 1.4))
    wait_for(lambda: len(s.state.roadmap.nodes) == n + 1)
    new = s.state.roadmap.nodes[-1]
    assert math.hypot(new.x - 1.25, new.y - 1.4) < 0.03
    ui.page.mouse.click(*ui.screen(new.x, new.y))
    wait_for(lambda: s.state.selected == new.id)
    q4 = s.state.roadmap.node("q4")
    ui.page.mouse.click(*ui.screen(q4.x, q4.y))
    wait_for(lambda: any({e.u, e.v} == {new.id, "q4"} for e in s.state.roadmap.edges))
    ui.settle()
    ui.shot("roadmap-mode.png")


def test_a_mouse_drag_in_sketch_mode_makes_a_stroke_and_its_bmp(ui: Ui) -> None:
    s = ui.session
    s.set_mode("sketch")
    ui.settle()
    q0, q1, q3, q2 = (s.state.roadmap.node(q) for q in ("q0", "q1", "q3", "q2"))
    route = [(q0.x, q0.y), (q1.x + 0.05, q1.y), (q3.x + 0.05, q3.y), (q2.x, q2.y)]
    points = [(a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t) for a, b in zip(route, route[1:]) for t in np.linspace(0, 1, 5)[:-1]]
    points.append(route[-1])
    ui.page.mouse.move(*ui.screen(*points[0]))
    ui.page.mouse.down()
    for p in points[1:]:
        ui.page.mouse.move(*ui.screen(*p), steps=2)
    ui.page.mouse.up()
    wait_for(lambda: len(s.state.sketches) == 1)
    sketch = s.state.sketches[0]
    assert sketch.match is not None and sketch.match.nodes[0] == "q0" and sketch.match.nodes[-1] == "q2"
    ui.settle()
    px = ui.pixels()
    mid = ui.screen((q1.x + q3.x) / 2, (q1.y + q3.y) / 2)
    r, g, b = px[int(mid[1]), int(mid[0])]
    if "q3" in sketch.match.nodes:
        assert r > 200 and 100 < g < 210 and b < 120, f"no orange BMP between q1 and q3 (pixel {r, g, b})"
    ui.shot("sketch-mode.png")


def test_ltl_mode_shows_the_default_specification(ui: Ui) -> None:
    s = ui.session
    s.set_mode("ltl")
    ui.settle()
    assert s.formula.startswith("q0 & F (")
    assert ui.page.get_by_text(s.formula, exact=False).count() >= 1
    ui.shot("ltl-mode.png")


def test_plan_button_plans_and_the_robot_moves(ui: Ui) -> None:
    s = ui.session
    ui.page.get_by_role("tab", name="Plan & run").click()
    ui.page.get_by_role("button", name="Plan", exact=True).click()
    wait_for(lambda: s.state.plan is not None)
    ui.page.get_by_role("button", name="Run robot").click()
    wait_for(lambda: s.state.run is not None)
    wait_for(lambda: ui.app.player.t > 1.5)
    ui.page.get_by_role("button", name="Pause").click()
    wait_for(lambda: not ui.app.player.playing)
    ui.app.player.draw()
    ui.settle()
    start = s.state.roadmap.node(s.state.plan.start)
    pose = np.asarray(ui.app.view.meshes["/robot/body"].handle.batched_positions)[0, :2]
    assert math.hypot(pose[0] - start.x, pose[1] - start.y) > 0.1
    k = int(np.searchsorted(s.state.run.trajectory[:, 0], ui.app.player.t, side="right")) - 1
    theta = float(s.state.run.trajectory[k, 3])
    behind = (pose[0] - 0.08 * math.cos(theta), pose[1] - 0.08 * math.sin(theta))  # off the white heading tick
    u, v = ui.screen(float(behind[0]), float(behind[1]))
    assert ui.pixels()[int(v), int(u)].mean() < 160  # the dark robot body is drawn where it is
    ui.shot("plan-and-robot.png")


def test_a_breach_shows_its_reason_beside_the_red_item(ui: Ui) -> None:
    s = ui.session
    s.set_mode("roadmap")
    ui.settle()
    before = ui.pixels()
    s.set_clearance(0.4)  # the lab's roadmap was laid out for 0.25 m: some of it breaks 0.4 m
    found = s.breaches
    assert found
    shown = ui.app.view.labels["breaches"]
    wait_for(lambda: len(shown) == len(found))

    def reason_drawn(after: np.ndarray, breach: Breach) -> tuple[bool, str, float, float]:
        (_, text, (x, y)) = next(v for v in shown.values() if v[1] == breach_text(breach.describe()))
        w, h = S.measure(text)
        u, v = ui.screen(x, y)
        box = (slice(int(v - h / 2), int(v + h / 2)), slice(int(u - w / 2), int(u + w / 2)))
        ink = (after[box].max(axis=2) < 90).sum()  # the letters (walls are lightened to 100 and more)
        changed = (np.abs(after[box] - before[box]).max(axis=2) > 60).sum()
        return ink > 40 and changed > 40, text, x, y

    def all_drawn() -> list[np.ndarray] | None:
        """The screen, once every reason is on it (the browser draws a label a frame or more after it arrives)."""
        img = ui.pixels()
        return [img] if all(reason_drawn(img, b)[0] for b in found) else None

    after = wait_for(all_drawn)[0]
    ui.shot("breach-reasons.png")
    for breach in found:
        drawn, text, x, y = reason_drawn(after, breach)
        assert breach.why.split(";")[0] in text
        assert drawn, f"{breach.where}: its reason is not drawn at {x:.2f}, {y:.2f}"
        au, av = ui.screen(*breach.at)
        near = after[int(av) - 3:int(av) + 4, int(au) - 3:int(au) + 4]
        assert ((near[..., 0] > 170) & (near[..., 1] < 90) & (near[..., 2] < 90)).any(), f"{breach.where} is not red at {au:.0f}, {av:.0f}: {near.tolist()}"
    s.set_clearance(0.25)
    wait_for(lambda: not ui.app.view.labels["breaches"])
