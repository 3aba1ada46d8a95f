"""Benchmark of sketch matching: the exact BMP, the report's table, leuvenmapmatching.

Run: ``.venv/bin/python bench/sketch.py``. Prints markdown tables; ``docs/sketch.md`` keeps them.
leuvenmapmatching (an HMM map matcher) is a peer for speed only: it answers a different
question (the most likely road sequence for a GPS trace, not a walk of one node per sample), so
its row gives points per second and how many samples it matched. Install it into the venv by
hand for this script (``pip install leuvenmapmatching``); it is not a project dependency.

The last table counts strokes drawn exactly along a roadmap walk that are matched to exactly
that walk (no out-and-back at the end), with and without ``frame``'s rule for p^0.

Roadmaps: the bundled lab (the report's 6 nodes), and jittered square grids of 100 and 10,000
nodes (the largest has 49,600 DP states). Strokes: a random walk on the roadmap, sampled evenly
along its polyline with Gaussian noise of 0.15 edge lengths. Times: the best of repeated runs
(``best_matching_path`` on a prebuilt TransitionSystem), the incremental ones medians.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from planner.roadmap import Roadmap
from planner.sketch import SketchMatcher, best_matching_path, match_sketch, nearest_node, resample
from planner.planning.ts import TransitionSystem

ROOT = Path(__file__).resolve().parent.parent
LAB = ROOT / "maps" / "lab" / "lab.roadmap.json"


def grid_roadmap(side: int, rng: np.random.Generator, spacing: float = 1.0) -> Roadmap:
    """A side×side grid, 4-neighbour edges, nodes jittered by up to 0.2 spacing."""
    nodes, edges = [], []
    for r in range(side):
        for c in range(side):
            x, y = (c + rng.uniform(-0.2, 0.2)) * spacing, (r + rng.uniform(-0.2, 0.2)) * spacing
            nodes.append({"id": f"n{r}_{c}", "x": x, "y": y})
            if c:
                edges.append({"u": f"n{r}_{c - 1}", "v": f"n{r}_{c}"})
            if r:
                edges.append({"u": f"n{r - 1}_{c}", "v": f"n{r}_{c}"})
    return Roadmap.model_validate({"nodes": nodes, "edges": edges})


def random_walk(ts: TransitionSystem, rng: np.random.Generator, moves: int) -> list[int]:
    walk = [int(rng.integers(ts.num_states))]
    for _ in range(moves):
        nbrs = ts.neighbors(walk[-1])
        walk.append(int(rng.choice(nbrs)))
    return walk


def along(ts: TransitionSystem, walk: list[int], count: int, noise: float, rng: np.random.Generator) -> np.ndarray:
    """``count`` points evenly spaced along the walk's polyline, plus Gaussian noise."""
    line = ts.pos[walk]
    lengths = np.r_[0, np.cumsum(np.hypot(*np.diff(line, axis=0).T))]
    at = np.linspace(0, lengths[-1], count)
    points = np.c_[np.interp(at, lengths, line[:, 0]), np.interp(at, lengths, line[:, 1])]
    return points + rng.normal(0, noise, points.shape)


def instance(ts: TransitionSystem, n: int, rng: np.random.Generator) -> tuple[np.ndarray, str, str]:
    """p^0 of ``n`` samples for a random walk of about n/4 moves (feasible by construction)."""
    walk = random_walk(ts, rng, max(1, (n - 2) // 4))
    edge = float(np.median(ts.edge_w))
    inner = along(ts, walk, n - 2, 0.15 * edge, rng)
    samples = np.vstack([ts.pos[walk[0]], inner, ts.pos[walk[-1]]])
    return samples, ts.ids[walk[0]], ts.ids[walk[-1]]


def best_time(work, budget: float = 2.0, most: int = 500) -> float:
    """The fastest of repeated runs (the machine is shared: the minimum is the code's own time)."""
    times: list[float] = []
    while len(times) < most and (len(times) < 3 or sum(times) < budget):
        began = time.perf_counter()
        work()
        times.append(time.perf_counter() - began)
    return min(times)


def leuven_matcher(ts: TransitionSystem):
    """A leuvenmapmatching DistanceMatcher on the same graph, or None if it is not installed."""
    try:
        from leuvenmapmatching.map.inmem import InMemMap
        from leuvenmapmatching.matcher.distance import DistanceMatcher
    except ImportError:
        return None
    graph = {i: (tuple(ts.pos[i][::-1]), ts.neighbors(i).tolist()) for i in range(ts.num_states)}
    try:
        import rtree  # noqa: F401  (leuvenmapmatching's optional spatial index)
        indexed = True
    except ImportError:
        indexed = False
    edge = float(np.median(ts.edge_w))
    world = InMemMap("bench", graph=graph, use_latlon=False, index_edges=True, use_rtree=indexed)
    return DistanceMatcher(world, max_dist=1.5 * edge, obs_noise=0.3 * edge, min_prob_norm=0.001,
                           max_lattice_width=10, non_emitting_states=False)


def leuven_row(matcher, samples: np.ndarray) -> str:
    if matcher is None:
        return "not installed (pip install leuvenmapmatching)"
    path = [tuple(p[::-1]) for p in samples.tolist()]
    began = time.perf_counter()
    _, matched = matcher.match(path)
    seconds = time.perf_counter() - began
    return f"{seconds * 1e3:,.1f} ms, {len(path) / seconds:,.0f} pts/s, matched {matched + 1}/{len(path)}"


def speed_table(rng: np.random.Generator) -> None:
    roadmaps = [("lab", Roadmap.load(LAB)), ("grid 10×10", grid_roadmap(10, rng)), ("grid 100×100", grid_roadmap(100, rng))]
    print("| roadmap | M | states | N | exact (ms) | paper (ms) | paper CWPD / exact | leuvenmapmatching |")
    print("|---|---|---|---|---|---|---|---|")
    for name, rm in roadmaps:
        ts = TransitionSystem.from_roadmap(rm)
        peer = leuven_matcher(ts)
        for n in (11, 29, 300, 1000) if name == "lab" else (29, 300, 1000):
            samples, start, end = instance(ts, n, rng)
            exact = best_matching_path(ts, samples, start, end)
            paper = best_matching_path(ts, samples, start, end, method="paper")
            t_exact = best_time(lambda: best_matching_path(ts, samples, start, end))
            t_paper = best_time(lambda: best_matching_path(ts, samples, start, end, method="paper"))
            states = 2 * len(ts.edge_u) + ts.num_states
            print(f"| {name} | {ts.num_states:,} | {states:,} | {n:,} | {t_exact * 1e3:,.3f} | {t_paper * 1e3:,.3f} | "
                  f"{paper.cwpd / exact.cwpd:.4f} | {leuven_row(peer, samples)} |")
    print("\nreport (2016 phone, Alg. 1–2): 1.7 ms at M = 6, N ≈ 11; 4 ms at M = 6, N = 29.")
    print("goals: M = 6, N = 29 under 0.2 ms; M = 10,000, N = 1,000 under 0.5 s.\n")


def incremental_table(rng: np.random.Generator) -> None:
    rm = grid_roadmap(100, rng)
    ts = TransitionSystem.from_roadmap(rm)
    walk = random_walk(ts, rng, 120)
    raw = along(ts, walk, 1200, 0.05, rng)
    matcher = SketchMatcher(ts, distance=0.5)
    extend, both = [], []
    for point in raw:
        began = time.perf_counter()
        matcher.extend(point)
        middle = time.perf_counter()
        matcher.current
        done = time.perf_counter()
        extend.append(middle - began)
        both.append(done - began)
    last = matcher.best()
    batch = match_sketch(ts, raw, distance=0.5)
    states = 2 * len(ts.edge_u) + ts.num_states
    print("| states | raw points | samples at the end | extend (ms, median / p95) | extend + current match (ms, median / p95 / max) | equals batch |")
    print("|---|---|---|---|---|---|")
    q = lambda xs, f: float(np.quantile(xs, f)) * 1e3  # noqa: E731
    print(f"| {states:,} | {len(raw):,} | {len(last.samples):,} | {q(extend, 0.5):.3f} / {q(extend, 0.95):.3f} | "
          f"{q(both, 0.5):.3f} / {q(both, 0.95):.3f} / {max(both) * 1e3:.3f} | {last == batch} |")
    print("\ngoal: one incremental point under 1 ms at 50,000 edge states.\n")


def quality_table(rng: np.random.Generator) -> None:
    """How often the report's table misses the optimum, on random 6-node roadmaps."""
    rows = []
    for extra in (0, 3, 6):
        worse, excess, total = 0, 0.0, 2000
        for _ in range(total):
            pos = rng.uniform(0, 4, size=(6, 2))
            edges = {(int(rng.integers(0, v)), v) for v in range(1, 6)}
            while len(edges) < 5 + extra:
                u, v = sorted(rng.choice(6, 2, replace=False).tolist())
                edges.add((u, v))
            rm = Roadmap.model_validate({
                "nodes": [{"id": f"q{i}", "x": x, "y": y} for i, (x, y) in enumerate(pos.tolist())],
                "edges": [{"u": f"q{u}", "v": f"q{v}"} for u, v in sorted(edges)],
            })
            ts = TransitionSystem.from_roadmap(rm)
            samples, start, end = instance(ts, 12, rng)
            exact = best_matching_path(ts, samples, start, end).cwpd
            paper = best_matching_path(ts, samples, start, end, method="paper").cwpd
            if paper > exact * (1 + 1e-9):
                worse += 1
                excess = max(excess, paper / exact - 1)
        rows.append((5 + extra, worse / total, excess))
    print("| 6-node roadmaps, edges | instances | paper worse than exact | worst excess CWPD |")
    print("|---|---|---|---|")
    for edges, share, excess in rows:
        print(f"| {edges} | 2,000 | {share:.1%} | {excess:.1%} |")
    print("\nalgorithms.md §5 (other random instances): worse in about 3.5 % of cases, up to 11 % more CWPD.\n")


def stroke_along(ts: TransitionSystem, walk: list[int], per: int = 15) -> np.ndarray:
    """Raw points exactly along the walk's polyline, ``per`` of them on each edge."""
    a, b = ts.pos[walk[:-1]], ts.pos[walk[1:]]
    t = np.linspace(0, 1, per, endpoint=False)[None, :, None]
    return np.vstack([(a[:, None] + (b - a)[:, None] * t).reshape(-1, 2), ts.pos[walk[-1:]]])


def artefact_table(rng: np.random.Generator) -> None:
    """How often a stroke drawn exactly along a walk (then past its end node by up to d_m/2, in
    a random direction) is matched to exactly that walk, with p^0 framed as match_sketch does
    and with the kept points near the end nodes left in (docs/design/algorithms.md §4 as written)."""
    print("| roadmap | strokes | overshoot | matched to the walk | same, end points left in p^0 |")
    print("|---|---|---|---|---|")
    for name, rm in (("lab", Roadmap.load(LAB)), ("grid 10×10", grid_roadmap(10, rng))):
        ts = TransitionSystem.from_roadmap(rm)
        distance = float(np.median(ts.edge_w)) / 2
        for overshoot in (0.0, 0.5):
            framed = unframed = total = 0
            while total < 500:
                walk = random_walk(ts, rng, int(rng.integers(1, 8)))
                if any(walk[i] == walk[i + 2] and walk[i + 1] == walk[i + 3] for i in range(len(walk) - 3)):
                    continue  # a b a b: every sample lies on a-b, so a b is the better match
                raw = stroke_along(ts, walk)
                angle = rng.uniform(0, 2 * np.pi)
                tail = raw[-1] + np.outer(np.linspace(0, 1, 5)[1:], [np.cos(angle), np.sin(angle)]) * overshoot * distance / 2
                raw = np.vstack([raw, tail])
                nodes = [ts.ids[q] for q in walk]
                total += 1
                framed += list(match_sketch(ts, raw, distance=distance).nodes) == nodes
                start, end = nearest_node(ts, raw[0]), nearest_node(ts, raw[-1])
                samples = np.vstack([ts.pos[start], resample(raw, distance), ts.pos[end]])
                unframed += list(best_matching_path(ts, samples, ts.ids[start], ts.ids[end]).nodes) == nodes
            print(f"| {name} | {total} | {overshoot:.1f} d_m/2 | {framed / total:.1%} | {unframed / total:.1%} |")
    print("\nwalks of 1–7 moves (no a b a b); d_m = half the median edge length.\n")


def main() -> None:
    rng = np.random.default_rng(2026)
    print(f"## Sketch matching, {time.strftime('%Y-%m-%d')}\n")
    speed_table(rng)
    incremental_table(rng)
    quality_table(rng)
    artefact_table(rng)


if __name__ == "__main__":
    main()
