"""Draw the bundled maps in ``maps/`` and their roadmaps, deterministically.

Run ``python scripts/draw_maps.py`` from the repository root; it rewrites ``maps/lab/`` and
``maps/office/`` (a binary PGM, a map_server YAML and a roadmap file each) and checks that every
roadmap node and edge keeps ``CLEARANCE`` from anything not free. The same seed gives the same
bytes, so the checked-in files only change when this script does. ``docs/maps.md`` explains the
layouts.

Each map starts as a plan in metres (rooms are free rectangles, walls and furniture are what is
left); ``scan`` then makes it look like a SLAM scan: the free space's border is roughened, the
surfaces a laser sees become a thick noisy dark band, everything behind them stays unknown grey,
with a few specks.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from scipy import ndimage

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from planner.io.atomic import write_bytes_atomic, write_text_atomic  # noqa: E402
from planner.maps import load_map, save_roadmap  # noqa: E402
from planner.roadmap import Roadmap  # noqa: E402

CLEARANCE = 0.25
"""Metres every node and edge keeps from anything not free (the TurtleBot is 0.34 m across)."""

FREE, UNKNOWN, OCCUPIED = 254, 205, 0


class Plan:
    """A floor plan on a pixel grid: ``free`` is True where the robot could be."""

    def __init__(self, width_m: float, height_m: float, resolution: float, margin_m: float) -> None:
        self.resolution = resolution
        self.margin = margin_m
        self.origin = (-margin_m, -margin_m)
        self.width = int(round((width_m + 2 * margin_m) / resolution))
        self.height = int(round((height_m + 2 * margin_m) / resolution))
        self.free = np.zeros((self.height, self.width), dtype=bool)

    def _slices(self, x0: float, y0: float, x1: float, y1: float) -> tuple[slice, slice]:
        res = self.resolution
        u0 = int(round((x0 - self.origin[0]) / res))
        u1 = int(round((x1 - self.origin[0]) / res))
        v0 = self.height - int(round((y1 - self.origin[1]) / res))
        v1 = self.height - int(round((y0 - self.origin[1]) / res))
        return slice(max(v0, 0), max(v1, 0)), slice(max(u0, 0), max(u1, 0))

    def room(self, x0: float, y0: float, x1: float, y1: float) -> None:
        """Make the rectangle [x0, x1] × [y0, y1] (metres) free."""
        self.free[self._slices(x0, y0, x1, y1)] = True

    def block(self, x0: float, y0: float, x1: float, y1: float) -> None:
        """Put furniture (or a wall) on the rectangle [x0, x1] × [y0, y1]."""
        self.free[self._slices(x0, y0, x1, y1)] = False

    def disc(self, x: float, y: float, r: float) -> None:
        """Put a round object (a bin, a pillar, a chair) of radius r at (x, y)."""
        v, u = np.mgrid[0 : self.height, 0 : self.width]
        cx = self.origin[0] + (u + 0.5) * self.resolution
        cy = self.origin[1] + (self.height - v - 0.5) * self.resolution
        self.free[np.hypot(cx - x, cy - y) <= r] = False


def _smooth_noise(rng: np.random.Generator, shape: tuple[int, ...], sigma: float) -> np.ndarray:
    """Gaussian-smoothed noise scaled to standard deviation 1."""
    noise = ndimage.gaussian_filter(rng.standard_normal(shape), sigma=sigma)
    return noise / noise.std()


def scan(free: np.ndarray, resolution: float, rng: np.random.Generator, band_m: float, rough_m: float) -> np.ndarray:
    """A SLAM-scan-like picture of a plan: rough free space, a dark band where a laser hits, grey beyond."""
    noise = _smooth_noise(rng, free.shape, max(1.0, 0.04 / resolution)) * rough_m
    inside = ndimage.distance_transform_edt(free) * resolution
    outside = ndimage.distance_transform_edt(~free) * resolution
    signed = np.where(free, inside, -outside)
    seen = signed + noise > 0
    seen = ndimage.binary_opening(seen, iterations=1)
    thickness = band_m / resolution
    reach = ndimage.distance_transform_edt(~seen)
    wobble = _smooth_noise(rng, free.shape, 3.0) * thickness / 3
    band = ~seen & (reach <= np.maximum(1.5, thickness + wobble))
    gaps = _smooth_noise(rng, free.shape, 4.0) > 1.5
    band &= ~(gaps & (reach > 1.5))
    pixels = np.full(free.shape, UNKNOWN, dtype=np.uint8)
    pixels[seen] = FREE
    pixels[band] = OCCUPIED
    near_wall = seen & (ndimage.distance_transform_edt(seen) * resolution < 0.06)
    specks = near_wall & (rng.random(free.shape) < 0.01)
    pixels[specks] = OCCUPIED
    grey_specks = seen & (rng.random(free.shape) < 0.0005) & (ndimage.distance_transform_edt(seen) * resolution < 0.1)
    pixels[grey_specks] = UNKNOWN
    return pixels


def pgm(pixels: np.ndarray) -> bytes:
    """Binary 8-bit PGM (P5) bytes: the same bytes on every machine."""
    height, width = pixels.shape
    return f"P5\n{width} {height}\n255\n".encode("ascii") + np.ascontiguousarray(pixels, dtype=np.uint8).tobytes()


def map_yaml(image: str, resolution: float, origin: tuple[float, float]) -> str:
    return (
        f"image: {image}\n"
        "mode: trinary\n"
        f"resolution: {resolution}\n"
        f"origin: [{origin[0]}, {origin[1]}, 0.0]\n"
        "negate: 0\n"
        "occupied_thresh: 0.65\n"
        "free_thresh: 0.196\n"
    )


def lab() -> tuple[Plan, dict]:
    """The report's experiment room: 1.85 m × 4.30 m at 1 cm/px, interior from (0, 0) to (1.85, 4.30)."""
    plan = Plan(1.85, 4.30, 0.01, margin_m=0.20)
    plan.room(0.0, 0.0, 1.85, 4.30)
    plan.block(1.20, 0.0, 1.85, 0.55)  # desk in the lower right corner
    plan.disc(1.45, 0.75, 0.12)  # its chair
    plan.block(0.0, 3.80, 0.55, 4.30)  # cabinet in the upper left corner
    plan.block(1.55, 2.95, 1.85, 3.55)  # shelf on the right wall
    plan.block(0.72, 1.85, 0.95, 2.20)  # a box in the middle: the q1–q2 loop goes round it
    plan.disc(0.08, 1.05, 0.08)  # bin against the left wall
    roadmap = {
        "nodes": [
            {"id": "q0", "x": 0.55, "y": 0.40},
            {"id": "q1", "x": 0.75, "y": 0.95},
            {"id": "q2", "x": 0.75, "y": 3.10},
            {"id": "q3", "x": 0.30, "y": 2.02},
            {"id": "q4", "x": 1.42, "y": 2.02},
            {"id": "q5", "x": 1.25, "y": 3.90},
        ],
        "edges": [
            {"u": "q0", "v": "q1"},
            {"u": "q1", "v": "q3"},
            {"u": "q3", "v": "q2"},
            {"u": "q1", "v": "q4"},
            {"u": "q4", "v": "q2"},
            {"u": "q2", "v": "q5"},
        ],
        "start": "q0",
    }
    return plan, roadmap


def office() -> tuple[Plan, dict]:
    """An office floor, 28 m × 18 m at 5 cm/px: a corridor with rooms on both sides."""
    plan = Plan(28.0, 18.0, 0.05, margin_m=1.0)
    wall = 0.15
    north = [("office1", 0.0, 6.0), ("office2", 6.0, 12.0), ("meeting", 12.0, 19.0), ("lab", 19.0, 28.0)]
    south = [("kitchen", 0.0, 7.0), ("office3", 7.0, 13.0), ("storage", 13.0, 17.0), ("office4", 17.0, 28.0)]
    plan.room(0.0, 8.0, 28.0, 10.0)  # the corridor, 2 m wide
    doors = {}
    for name, x0, x1 in north:
        plan.room(x0 + wall, 10.0 + wall, x1 - wall, 18.0)
        door = x0 + (2.0 if name == "meeting" else 1.4)
        plan.room(door - 0.55, 9.9, door + 0.55, 10.3)  # a 1.1 m door
        doors[name] = door
    for name, x0, x1 in south:
        plan.room(x0 + wall, 0.0, x1 - wall, 8.0 - wall)
        door = x1 - 1.4
        plan.room(door - 0.55, 7.7, door + 0.55, 8.1)
        doors[name] = door
    # furniture
    plan.block(0.4, 16.6, 2.0, 17.4)  # office1 desks
    plan.block(3.6, 16.6, 5.2, 17.4)
    plan.disc(1.2, 16.0, 0.25)
    plan.block(6.5, 16.6, 8.1, 17.4)  # office2 desk and cabinet
    plan.block(10.9, 13.0, 11.85, 15.5)
    plan.block(13.7, 13.0, 17.3, 14.4)  # meeting table with chairs
    for cx in (14.2, 15.5, 16.8):
        plan.disc(cx, 12.6, 0.22)
        plan.disc(cx, 14.8, 0.22)
    plan.block(21.0, 15.6, 26.0, 16.4)  # lab benches
    plan.block(21.0, 12.6, 26.0, 13.4)
    plan.block(27.0, 10.2, 27.85, 17.8)  # lab shelves on the east wall
    plan.block(0.15, 0.0, 0.8, 5.0)  # kitchen counter along the west wall
    plan.block(2.6, 2.4, 3.8, 3.6)  # kitchen table
    plan.disc(2.3, 3.0, 0.2)
    plan.disc(4.1, 3.0, 0.2)
    plan.block(7.6, 0.5, 9.2, 1.3)  # office3 desk
    plan.block(13.4, 0.2, 16.6, 1.5)  # storage shelves
    plan.block(13.4, 3.0, 14.2, 6.5)
    plan.block(18.5, 0.5, 20.1, 1.3)  # office4 desks
    plan.block(23.0, 0.5, 24.6, 1.3)
    plan.block(27.2, 2.5, 27.85, 5.5)
    plan.room(8.8, 7.6, 10.0, 8.0)  # a niche in the corridor's south wall…
    plan.block(9.0, 7.6, 9.8, 8.3)  # …with the printer in it
    plan.disc(25.0, 8.4, 0.15)  # a plant in the corridor

    nodes = [
        {"id": "c1", "x": doors["office1"], "y": 9.0, "props": ["c1", "corridor"]},
        {"id": "c2", "x": doors["office2"], "y": 9.0, "props": ["c2", "corridor"]},
        {"id": "c3", "x": doors["office3"], "y": 9.0, "props": ["c3", "corridor"]},
        {"id": "printer", "x": 9.4, "y": 9.0, "props": ["printer", "corridor"]},
        {"id": "c4", "x": doors["meeting"], "y": 9.0, "props": ["c4", "corridor"]},
        {"id": "c5", "x": doors["storage"], "y": 9.0, "props": ["c5", "corridor"]},
        {"id": "c6", "x": doors["lab"], "y": 9.0, "props": ["c6", "corridor"]},
        {"id": "c7", "x": doors["office4"], "y": 9.0, "props": ["c7", "corridor"]},
        {"id": "c9", "x": doors["kitchen"], "y": 9.0, "props": ["c9", "corridor"]},
        {"id": "office1", "x": doors["office1"], "y": 13.5, "props": ["office1"]},
        {"id": "office2", "x": doors["office2"], "y": 13.5, "props": ["office2"]},
        {"id": "meeting", "x": doors["meeting"], "y": 11.4, "props": ["meeting"]},
        {"id": "lab", "x": doors["lab"], "y": 11.6, "props": ["lab"]},
        {"id": "lab_bench", "x": doors["lab"], "y": 14.5, "props": ["lab", "bench"]},
        {"id": "kitchen", "x": doors["kitchen"], "y": 5.0, "props": ["kitchen"]},
        {"id": "kitchen_table", "x": 3.2, "y": 5.0, "props": ["kitchen"]},
        {"id": "office3", "x": doors["office3"], "y": 4.0, "props": ["office3"]},
        {"id": "storage", "x": doors["storage"], "y": 4.5, "props": ["storage"]},
        {"id": "office4", "x": doors["office4"], "y": 4.0, "props": ["office4"]},
        {"id": "office4_desk", "x": 23.8, "y": 2.4, "props": ["office4", "desk"]},
    ]
    corridor = sorted((n for n in nodes if "corridor" in n["props"]), key=lambda n: n["x"])
    edges = [{"u": a["id"], "v": b["id"]} for a, b in zip(corridor, corridor[1:])]
    door_of = {"office1": "c1", "office2": "c2", "meeting": "c4", "lab": "c6",
               "kitchen": "c9", "office3": "c3", "storage": "c5", "office4": "c7"}
    edges += [{"u": corridor_node, "v": room} for room, corridor_node in door_of.items()]
    edges += [{"u": "lab", "v": "lab_bench"}, {"u": "kitchen", "v": "kitchen_table"},
              {"u": "office4", "v": "office4_desk"}]
    return plan, {"nodes": nodes, "edges": edges, "start": "c1"}


def check_clearance(name: str, m, roadmap: Roadmap) -> None:
    """Refuse to write a roadmap whose nodes or edges come closer than CLEARANCE to anything not free."""
    problems = []
    for node in roadmap.nodes:
        c = float(m.clearance(node.x, node.y))
        if c < CLEARANCE + m.resolution:
            problems.append(f"node {node.id} at ({node.x}, {node.y}) has clearance {c:.3f} m")
    for edge in roadmap.edges:
        a, b = roadmap.node(edge.u), roadmap.node(edge.v)
        c = m.segment_clearance((a.x, a.y), (b.x, b.y))
        if c < CLEARANCE + m.resolution:
            problems.append(f"edge {edge.u}-{edge.v} has clearance {c:.3f} m")
    if problems:
        raise SystemExit(f"{name}: " + "; ".join(problems))


MAPS = {
    # name: (floor plan, seed, wall band thickness m, roughness m)
    "lab": (lab, 20161, 0.06, 0.012),
    "office": (office, 20162, 0.15, 0.04),
}


def draw(name: str) -> tuple[Plan, np.ndarray, dict]:
    """The plan, the scanned picture and the roadmap data of bundled map ``name``."""
    make, seed, band_m, rough_m = MAPS[name]
    plan, roadmap_data = make()
    pixels = scan(plan.free, plan.resolution, np.random.default_rng(seed), band_m=band_m, rough_m=rough_m)
    return plan, pixels, roadmap_data


def write(name: str) -> None:
    plan, pixels, roadmap_data = draw(name)
    folder = ROOT / "maps" / name
    folder.mkdir(parents=True, exist_ok=True)
    write_bytes_atomic(folder / f"{name}.pgm", pgm(pixels))
    write_text_atomic(folder / f"{name}.yaml", map_yaml(f"{name}.pgm", plan.resolution, plan.origin))
    m = load_map(folder / f"{name}.yaml")
    roadmap = Roadmap.model_validate(roadmap_data)
    check_clearance(name, m, roadmap)
    save_roadmap(roadmap, m)
    print(f"{name}: {m.width} x {m.height} px, {len(roadmap.nodes)} nodes, {len(roadmap.edges)} edges")


def main() -> None:
    for name in MAPS:
        write(name)


if __name__ == "__main__":
    main()
