"""Interface latency: click → node visible and stroke release → BMP visible.

Four roadmaps: the bundled lab (6 nodes) and office (20), an auto roadmap of the real warehouse
map (``warehouse.yaml`` in the folder ``ELTLVIS_REAL_MAPS`` names, about 180 nodes; skipped when that folder is
absent) and a 32 x 32 grid (1,024 nodes, 1,984 edges). Goal: under 100 ms on the lab map and
under 300 ms on 1,000 nodes.

Two tables. **Session model**: the intent alone (``Session``, no viser), then the intent with
the viser binding drawing the change (a server with no browser), median of 20, with two
sketches on the roadmap (every roadmap edit matches them again). **Browser**: headless
Chromium (Debian's /usr/bin/chromium, Playwright, software WebGL, ``?fixedDpr=0.5``); the
mouse acts on an idle page (0.6 s after the last update, so viser's 250 ms of follow-up frames
are over) and the clock stops when the session has the result, the binding has sent the
drawing, and the browser has then drawn two animation frames.

A third table, **panel views**: what the panel draws as HTML during a session, median of 20 (no
browser): the automaton view (translation of the formula and its SVG), the specification
progress list and the speed plot with its time cursor (one frame of playback), and the nodes'
spacing that sizes the discs (a k-d tree over the nodes, once per roadmap edit).

    .venv/bin/python bench/ui.py               # the three tables (about 4 minutes)
    .venv/bin/python bench/ui.py --no-browser  # the session-model and panel-view tables
    .venv/bin/python bench/ui.py --views       # the panel-view table only
    .venv/bin/python bench/ui.py --labels      # the label-placement table only
    .venv/bin/python bench/ui.py --team        # the Robots tab's Plan team with sketches only

A fourth table, **labels**: placing the map's labels apart (``eltlvis_web.labels``) on every
bundled example in LTL mode (its LTLvis graph shown), on the lab with its clearance raised to
0.4 m (ten breaches, each with its reason) and on the grid (only the start labelled), median ms
of 20: the browser's labels measured and placed at the fitted zoom (CPU time of the thread and
wall time), the same with the binding sending them to viser (every label moved, as after a
zoom; wall time), and the exported picture's labels (CPU). One frame is 16.7 ms.

A fifth table, **Plan team with sketches**: the session's ``plan_team`` intent on the office
with three robots (c1, c7, c5), 0, 3 or 6 sketches given to them in turn, a task each (each
robot's plan once) or a team mission of five patrols shared out (every share the allocation
tries is planned with that robot's sketches), median ms of 3, with the shares planned and the
sketch reports.
"""

from __future__ import annotations

import io
import json
import math
import shutil
import statistics
import sys
import tempfile
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import networkx as nx
import numpy as np
import viser
from PIL import Image

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from eltlvis_web.app import App  # noqa: E402
from eltlvis_web.commands.serve import bundled_maps  # noqa: E402
from eltlvis_web.session import Session  # noqa: E402
from planner.maps import load_map, save_roadmap  # noqa: E402
from planner.maps.autoroadmap import auto_roadmap  # noqa: E402
from real_maps import real_maps  # noqa: E402

REAL_MAPS = real_maps() or Path("ELTLVIS_REAL_MAPS-is-unset")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync", "--disable-dev-shm-usage"]
MODEL_REPEATS = 20
BROWSER_REPEATS = 8
STROKE_POINTS = 12
IDLE = 0.6
FRAMES = "() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))"


@dataclass
class Case:
    name: str
    map_path: Path
    goal: int


def grid_map(folder: Path, side: int = 32, spacing: float = 0.6) -> Path:
    """A free square map with a side × side grid roadmap (4-neighbour edges) beside it."""
    res = 0.02
    size = int(round((side + 1) * spacing / res))
    buffer = io.BytesIO()
    Image.fromarray(np.full((size, size), 254, dtype=np.uint8)).save(buffer, format="PNG")
    (folder / "grid.png").write_bytes(buffer.getvalue())
    (folder / "grid.yaml").write_text(
        f"image: grid.png\nresolution: {res}\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    nodes = [{"id": f"g{i}_{j}", "x": (i + 1) * spacing, "y": (j + 1) * spacing} for i in range(side) for j in range(side)]
    edges = [{"u": f"g{i}_{j}", "v": f"g{i + 1}_{j}"} for i in range(side - 1) for j in range(side)]
    edges += [{"u": f"g{i}_{j}", "v": f"g{i}_{j + 1}"} for i in range(side) for j in range(side - 1)]
    (folder / "grid.roadmap.json").write_text(json.dumps({"format": "eltlvis-roadmap", "version": 1, "nodes": nodes, "edges": edges}))
    return folder / "grid.yaml"


def warehouse_map(folder: Path) -> Path | None:
    """A copy of the real warehouse map with an auto roadmap saved beside it (None if absent)."""
    source = REAL_MAPS / "warehouse.yaml"
    if not source.exists():
        return None
    shutil.copy(source, folder / "warehouse.yaml")
    shutil.copy(REAL_MAPS / "warehouse.pgm", folder / "warehouse.pgm")
    occupancy = load_map(folder / "warehouse.yaml")
    save_roadmap(auto_roadmap(occupancy).roadmap, occupancy)
    return folder / "warehouse.yaml"


def cases(folder: Path) -> list[Case]:
    for name in ("lab", "office"):
        shutil.copytree(ROOT / "maps" / name, folder / name)
    out = [Case("lab (6 nodes)", folder / "lab" / "lab.yaml", 100), Case("office (20 nodes)", folder / "office" / "office.yaml", 100)]
    warehouse = warehouse_map(folder)
    if warehouse is not None:
        out.append(Case("warehouse, auto roadmap", warehouse, 300))
    else:
        print(f"(warehouse skipped: {REAL_MAPS} is absent)", file=sys.stderr)
    out.append(Case("grid (1,024 nodes)", grid_map(folder), 300))
    return out


def free_point(s: Session) -> tuple[float, float]:
    """A point on the map, nearest its centre, that is on no node (1.6 node radii from every node)."""
    x0, y0, x1, y1 = s.bounds
    xy = np.array([(n.x, n.y) for n in s.state.roadmap.nodes])
    best = None
    for fx in np.linspace(0.1, 0.9, 41):
        for fy in np.linspace(0.1, 0.9, 41):
            p = np.array([x0 + fx * (x1 - x0), y0 + fy * (y1 - y0)])
            if np.min(np.hypot(*(xy - p).T)) > 1.6 * s.node_radius:
                d = math.hypot(fx - 0.5, fy - 0.5)
                if best is None or d < best[0]:
                    best = (d, (float(p[0]), float(p[1])))
    assert best is not None, "no free point on the map"
    return best[1]


def stroke_for(s: Session, hops: int = 6) -> list[tuple[float, float]]:
    """STROKE_POINTS points along a shortest roadmap path of about ``hops`` edges from the start."""
    rm = s.state.roadmap
    graph = rm.graph()
    lengths = nx.single_source_shortest_path_length(graph, rm.start)
    target = max(lengths, key=lambda q: (min(lengths[q], hops), -lengths[q]) if lengths[q] <= hops else (-1, 0))
    path = [rm.node(q) for q in nx.shortest_path(graph, rm.start, target)]
    cumulative = np.concatenate([[0.0], np.cumsum([math.hypot(b.x - a.x, b.y - a.y) for a, b in zip(path, path[1:])])])
    out = []
    for t in np.linspace(0.0, cumulative[-1], STROKE_POINTS):
        k = min(int(np.searchsorted(cumulative, t, side="right")) - 1, len(path) - 2)
        a, b = path[k], path[k + 1]
        f = (t - cumulative[k]) / ((cumulative[k + 1] - cumulative[k]) or 1.0)
        out.append((a.x + (b.x - a.x) * f, a.y + (b.y - a.y) * f))
    return out


def median_ms(action: Callable[[], object], undo: Callable[[], object] | None, repeats: int = MODEL_REPEATS,
              clock: Callable[[], float] = time.perf_counter) -> float:
    """Median milliseconds of ``action`` on ``clock`` (wall time, or ``time.thread_time`` for CPU)."""
    times = []
    for _ in range(repeats):
        start = clock()
        action()
        times.append((clock() - start) * 1000)
        if undo is not None:
            undo()
    return statistics.median(times)


def model_row(case: Case, binding: bool) -> list[float]:
    """Median ms of: click (new node), move node, toggle edge, stroke point, stroke release."""
    s = Session(case.map_path, autosave=False)
    server = app = None
    if binding:
        server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
        app = App(s, server, bundled_maps())
    stroke = stroke_for(s)
    s.sketch([list(p) for p in stroke])
    s.sketch([list(p) for p in reversed(stroke)])
    s.set_mode("roadmap")
    rm = s.state.roadmap
    free = free_point(s)
    a = rm.node(rm.start)
    b = rm.node(next(iter(rm.graph()[a.id])))
    far = next(n for n in reversed(rm.nodes) if n.id not in (a.id, b.id))
    row = [median_ms(lambda: s.click(*free), s.undo)]
    row.append(median_ms(lambda: s.move_node(a.id, a.x + 0.01, a.y), s.undo))
    s.select(a.id)
    row.append(median_ms(lambda: s.click(far.x, far.y), s.undo))  # a is selected: the click toggles a-far
    s.set_mode("sketch")
    times = []
    for _ in range(MODEL_REPEATS // 4):
        s.begin_stroke(*stroke[0])
        for p in stroke[1:]:
            start = time.perf_counter()
            s.extend_stroke(*p)
            times.append((time.perf_counter() - start) * 1000)
        s.cancel_stroke()
    row.append(statistics.median(times))
    row.append(_release_ms(s, stroke))
    if app is not None and server is not None:
        app.close()
        server.stop()
    return row


def _release_ms(s: Session, stroke: list[tuple[float, float]]) -> float:
    times = []
    for _ in range(MODEL_REPEATS // 2):
        s.begin_stroke(*stroke[0])
        for p in stroke[1:]:
            s.extend_stroke(*p)
        start = time.perf_counter()
        s.end_stroke()
        times.append((time.perf_counter() - start) * 1000)
        s.undo()
    return statistics.median(times)


def browser_row(case: Case) -> dict[str, list[float]]:
    from playwright.sync_api import sync_playwright

    session = Session(case.map_path, autosave=False)
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    app = App(session, server, bundled_maps())
    drawn = threading.Event()
    session.subscribe(lambda changed: drawn.set())  # after the binding's listener: the drawing is sent
    click_at, stroke = free_point(session), stroke_for(session)
    out: dict[str, list[float]] = {"click": [], "stroke": []}
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path="/usr/bin/chromium", args=FLAGS)
        page = browser.new_page(viewport={"width": 1280, "height": 800})
        page.goto(f"http://127.0.0.1:{server.get_port()}/?fixedDpr=0.5")
        notice = page.locator(".mantine-Notification-root").filter(has_text="Software WebGL")
        notice.wait_for(timeout=60000)
        notice.locator("button").first.click()
        while not server.get_clients():
            time.sleep(0.05)
        camera = next(iter(server.get_clients().values())).camera
        while camera.image_width == 0:
            time.sleep(0.05)
        time.sleep(2.0)

        def screen(x: float, y: float) -> tuple[float, float]:
            box = page.locator("canvas").first.bounding_box()
            pos, look = np.asarray(camera.position), np.asarray(camera.look_at)
            t = math.tan(camera.fov / 2) * (pos[2] - look[2])
            return (box["x"] + ((x - look[0]) / (t * camera.aspect) + 1) / 2 * box["width"],
                    box["y"] + (1 - (y - look[1]) / t) / 2 * box["height"])

        def idle() -> None:
            page.evaluate(FRAMES)
            time.sleep(IDLE)

        def until(done: Callable[[], bool], what: str) -> None:
            start = time.perf_counter()
            while not (done() and drawn.is_set()):
                if time.perf_counter() - start > 20:
                    raise SystemExit(f"{case.name}: {what}")
                time.sleep(0.001)

        for _ in range(BROWSER_REPEATS):
            session.set_mode("roadmap")
            page.mouse.move(*screen(*click_at))
            idle()
            n = len(session.state.roadmap.nodes)
            drawn.clear()
            start = time.perf_counter()
            page.mouse.down()
            page.mouse.up()
            until(lambda: len(session.state.roadmap.nodes) == n + 1, f"the click at {click_at} added no node")
            page.evaluate(FRAMES)
            out["click"].append((time.perf_counter() - start) * 1000)
            session.undo()

            session.set_mode("sketch")
            page.mouse.move(*screen(*stroke[0]))
            page.mouse.down()
            for point in stroke[1:]:
                page.mouse.move(*screen(*point))
            idle()
            count = len(session.state.sketches)
            drawn.clear()
            start = time.perf_counter()
            page.mouse.up()
            until(lambda: len(session.state.sketches) == count + 1, "the stroke made no sketch")
            page.evaluate(FRAMES)
            out["stroke"].append((time.perf_counter() - start) * 1000)
            session.clear_sketches()
        browser.close()
    app.close()
    server.stop()
    return out


def views_row(case: Case) -> list[float]:
    """Milliseconds of the panel's views on this case: a plan and a run to the farthest node."""
    from eltlvis_web.geometry import node_spacing
    from eltlvis_web.automaton_view import automaton_svg, states_after
    from eltlvis_web.run_view import entry_times, progress_html, speed_svg
    from planner.buchi import translate
    from planner.ltl.monitor import conjunct_progress

    s = Session(case.map_path, autosave=False)
    rm = s.state.roadmap
    start = rm.node(rm.start)
    far = max(rm.nodes, key=lambda n: math.hypot(n.x - start.x, n.y - start.y))
    s.set_formula(f"{rm.start} & F {far.id} & G F {start.id}")
    s.plan()
    run = s.simulate(1)
    where = {n.id: (n.x, n.y) for n in rm.nodes}
    word = [rm.node(q).props for q in run.reached]
    times = entry_times(run.trajectory, [where[q] for q in run.reached], 0.12)
    xy = np.array([(n.x, n.y) for n in rm.nodes])
    return [
        median_ms(lambda: automaton_svg(translate(s.formula), states_after(translate(s.formula), word)), None),
        median_ms(lambda: progress_html(conjunct_progress(s.formula, word, times)), None),
        median_ms(lambda: speed_svg(run.trajectory, float(run.trajectory[-1, 0]) / 2), None),
        median_ms(lambda: node_spacing(xy), None),
    ]


SLOW_INTENTS = {"plan", "simulate", "plan_team", "simulate_team", "save_roadmap", "execute"}
"""What an example does that does not change its labels (left out of the labels table)."""


def example_session(path: Path, folder: Path) -> Session:
    """An example's session after every action that changes what is labelled, in LTL mode."""
    from eltlvis_web.session.intents import SessionScript, perform

    script = SessionScript.model_validate(json.loads(path.read_text()))
    s = Session(script.map, roadmap=script.roadmap, sha256=script.sha256, workdir=folder, autosave=False)
    perform(s, [a for a in script.actions if a["do"] not in SLOW_INTENTS])
    s.set_mode("ltl")
    return s


def labels_row(s: Session) -> list[float]:
    """Labels, then median ms of: placing the browser's labels, the binding drawing them all
    moved, placing the picture's labels."""
    from eltlvis_web import scene as S
    from eltlvis_web.picture import placed_labels

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    app = App(s, server, bundled_maps())
    try:
        st = s.state
        x0, y0, x1, y1 = s.bounds
        px_per_m = min(800 / (y1 - y0), 1000 / (x1 - x0)) / 1.03

        def browser() -> int:
            labels = S.scene_labels(st.roadmap, st.spec, s.breaches, node_r=app.node_disc(), spec_r=2 * s.node_radius,
                                    within=s.bounds)
            return len(labels.place(px_per_m))

        def binding() -> None:
            for shown in app.view.labels.values():  # moved: every label gets a new position
                for key, (handle, text, (x, y)) in shown.items():
                    shown[key] = (handle, text, (x + 1.0, y))
            app.draw_labels()

        def picture() -> None:
            placed_labels(occupancy_map=s.map, roadmap=st.roadmap, spec=st.spec,
                          sketches=[(k.points, k.match) for k in st.sketches], breaches=s.breaches)

        return [float(browser()), median_ms(browser, None, clock=time.thread_time), median_ms(browser, None),
                median_ms(binding, None), median_ms(picture, None, clock=time.thread_time)]
    finally:
        app.close()
        server.stop()


def labels_table(folder: Path) -> None:
    print("\nLabels placed apart, median ms of 20 (LTL mode; one frame is 16.7 ms):\n")
    print("| case | labels | browser: place, CPU | browser: place, wall | browser: place + send to viser, wall | picture: place, CPU |")
    print("|---|---|---|---|---|---|")
    rows: list[tuple[str, Session]] = [(p.stem, example_session(p, folder)) for p in sorted((ROOT / "examples").glob("*.json"))]
    shutil.copytree(ROOT / "maps" / "lab", folder / "breach-lab")
    lab = Session(folder / "breach-lab" / "lab.yaml", autosave=False)
    lab.set_clearance(0.4)
    rows.append((f"lab, clearance 0.4 m ({len(lab.breaches)} breaches)", lab))
    rows.append(("grid (1,024 nodes)", Session(grid_map(folder), autosave=False)))
    for name, s in rows:
        n, *times = labels_row(s)
        print(f"| {name} | {n:.0f} | " + " | ".join(f"{v:.1f}" for v in times) + " |", flush=True)


TEAM_WALKS = (("c1", "c9", "c2"), ("c7", "c6", "lab"), ("c5", "c4", "meeting"), ("c2", "office2"),
              ("c6", "c5", "storage"), ("c3", "office3"))
"""The office sketches of the team table, given to r1, r2, r3, r1, … in turn."""


def team_session(mode: str, sketches: int) -> Session:
    """The office with three robots, ``sketches`` of :data:`TEAM_WALKS` given to them, and tasks
    (``mode == "tasks"``) or a team mission."""
    s = Session(ROOT / "maps" / "office" / "office.yaml", autosave=False)
    for node in ("c1", "c7", "c5"):
        s.add_robot(node)
    rm = s.state.roadmap
    for k, walk in enumerate(TEAM_WALKS[:sketches]):
        points = [(rm.node(a).x + (rm.node(b).x - rm.node(a).x) * t / 6, rm.node(a).y + (rm.node(b).y - rm.node(a).y) * t / 6 + 0.1)
                  for a, b in zip(walk, walk[1:]) for t in range(6)]
        s.sketch([list(p) for p in points] + [[rm.node(walk[-1]).x, rm.node(walk[-1]).y + 0.1]])
        s.assign_sketch(k, f"r{k % 3 + 1}")
    if mode == "tasks":
        s.set_team_mode("tasks")
        for name, task in (("r1", "G F office2"), ("r2", "G F lab"), ("r3", "G F meeting")):
            s.set_robot_task(name, task)
    else:
        s.set_formula("G F office1 & G F office2 & G F lab & G F meeting & G F office4")
    return s


def team_table() -> None:
    print("\nPlan team with sketches (office, robots at c1, c7, c5), median ms of 3:\n")
    print("| specification | sketches | Plan team (ms) | shares planned | team cost max (m) | sketch reports |")
    print("|---|---|---|---|---|---|")
    for mode in ("tasks", "mission"):
        for sketches in (0, 3, 6):
            s = team_session(mode, sketches)
            ms = median_ms(s.plan_team, None, repeats=3)
            team = s.plan_team()
            reports = "; ".join(f"{robot}: " + ", ".join(f"{r.index + 1} {r.status}" for r in p.sketches)
                                for robot, p in team.plans.items() if p.sketches) or "-"
            name = "a task each" if mode == "tasks" else "five patrols shared out"
            print(f"| {name} | {sketches} | {ms:.0f} | {team.planned_shares} | {team.cost.max:.1f} | {reports} |",
                  flush=True)


def main() -> None:
    folder = Path(tempfile.mkdtemp())
    try:
        if "--team" in sys.argv[1:]:
            team_table()
            return
        if "--views" in sys.argv[1:]:
            views_table(cases(folder))
            return
        if "--labels" in sys.argv[1:]:
            labels_table(folder)
            return
        tables(cases(folder), browser="--no-browser" not in sys.argv[1:])
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def views_table(all_cases: list[Case]) -> None:
    print("\nPanel views, median ms (formula `start & F farthest & G F start`, one run):\n")
    print("| case | automaton view | progress list | speed plot + cursor | node spacing |")
    print("|---|---|---|---|---|")
    for case in all_cases:
        print(f"| {case.name} | " + " | ".join(f"{v:.1f}" for v in views_row(case)) + " |", flush=True)


def tables(all_cases: list[Case], browser: bool) -> None:
    print("Session model, median ms (two sketches on the roadmap):\n")
    print("| case | nodes / edges | | click → node | move node | toggle edge | stroke point | stroke release |")
    print("|---|---|---|---|---|---|---|---|")
    for case in all_cases:
        rm = Session(case.map_path, autosave=False).state.roadmap
        for binding in (False, True):
            row = model_row(case, binding)
            label = "session + binding" if binding else "session"
            size = f"{len(rm.nodes)} / {len(rm.edges)}" if not binding else ""
            print(f"| {case.name if not binding else ''} | {size} | {label} | " + " | ".join(f"{v:.1f}" for v in row) + " |", flush=True)
    views_table(all_cases)
    labels_table(all_cases[0].map_path.parent.parent)
    if not browser:
        return
    print(f"\nBrowser, ms (median / max of {BROWSER_REPEATS}):\n")
    print("| case | click → node visible | stroke release → BMP visible | goal |")
    print("|---|---|---|---|")
    for case in all_cases:
        r = browser_row(case)
        c, s = r["click"], r["stroke"]
        print(f"| {case.name} | {statistics.median(c):.0f} / {max(c):.0f} | {statistics.median(s):.0f} / {max(s):.0f} | < {case.goal} |", flush=True)


if __name__ == "__main__":
    main()
