"""Interface latency in headless Chromium: click → node visible, stroke release → BMP visible.

For each case the mouse acts on the page (Playwright, Debian's /usr/bin/chromium, software
WebGL, ``?fixedDpr=0.5``); the clock stops when the session has the result and the browser has
then drawn two animation frames (so the scene update that the server sent with the result has
been rendered). Goal (issue 10): under 100 ms on the lab map, under 300 ms on 1,000 nodes.

    .venv/bin/python bench/ui.py            # prints a markdown table
"""

from __future__ import annotations

import io
import json
import math
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import viser
from PIL import Image
from playwright.sync_api import sync_playwright

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from eltlvis_web.app import App  # noqa: E402
from eltlvis_web.session import Session  # noqa: E402

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync", "--disable-dev-shm-usage"]
REPEATS = 8
FRAMES = "() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))"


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


def measure(map_path: Path, click_at: tuple[float, float], stroke: list[tuple[float, float]]) -> dict[str, list[float]]:
    session = Session(map_path, autosave=False)
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    app = App(session, server)
    out: dict[str, list[float]] = {"click": [], "stroke": []}
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path="/usr/bin/chromium", args=FLAGS)
        page = browser.new_page(viewport={"width": 1280, "height": 800})
        page.goto(f"http://127.0.0.1:{server.get_port()}/?fixedDpr=0.5")
        notice = page.locator(".mantine-Notification-root").filter(has_text="Software WebGL")
        notice.wait_for(timeout=30000)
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

        for k in range(REPEATS):
            session.set_mode("roadmap")
            page.evaluate(FRAMES)
            n = len(session.state.roadmap.nodes)
            target = screen(*click_at)
            start = time.perf_counter()
            page.mouse.click(*target)
            while len(session.state.roadmap.nodes) == n:
                if time.perf_counter() - start > 10:
                    raise SystemExit(f"{map_path.name}: the click at {click_at} added no node")
                time.sleep(0.001)
            page.evaluate(FRAMES)
            out["click"].append((time.perf_counter() - start) * 1000)
            session.undo()

            session.set_mode("sketch")
            page.evaluate(FRAMES)
            page.mouse.move(*screen(*stroke[0]))
            page.mouse.down()
            for point in stroke[1:]:
                page.mouse.move(*screen(*point))
            count = len(session.state.sketches)
            start = time.perf_counter()
            page.mouse.up()
            while len(session.state.sketches) == count:
                if time.perf_counter() - start > 10:
                    raise SystemExit(f"{map_path.name}: the stroke made no sketch")
                time.sleep(0.001)
            page.evaluate(FRAMES)
            out["stroke"].append((time.perf_counter() - start) * 1000)
            session.clear_sketches()
        browser.close()
    app.close()
    server.stop()
    return out


def main() -> None:
    folder = Path(tempfile.mkdtemp())
    shutil.copytree(ROOT / "maps" / "lab", folder / "lab")
    cases = [
        ("lab (6 nodes)", folder / "lab" / "lab.yaml", (0.9, 2.2), [(0.55, 0.4), (0.7, 0.7), (0.75, 0.95), (0.5, 1.6), (0.3, 2.0)], 100),
        ("grid (1,024 nodes)", grid_map(folder), (3.3, 3.3), [(0.6 + 0.3 * i, 0.6 + 0.05 * i) for i in range(30)], 300),
    ]
    print("| case | click → node visible, ms (median / max) | stroke release → BMP visible, ms (median / max) | goal |")
    print("|---|---|---|---|")
    for name, path, click, stroke, goal in cases:
        r = measure(path, click, stroke)
        c, s = r["click"], r["stroke"]
        print(f"| {name} | {statistics.median(c):.0f} / {max(c):.0f} | {statistics.median(s):.0f} / {max(s):.0f} | < {goal} |")


if __name__ == "__main__":
    main()
