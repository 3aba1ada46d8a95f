"""The report's experiments redone: BMP time, plan time, and whether the TurtleBot
completes each mission, beside the report's figures (report §"Experiments").

Run: ``.venv/bin/python bench/experiments.py``. Prints three markdown tables; ``docs/experiments.md``
keeps them. The sessions are the ones in ``examples/``, replayed through the session model.

The report measured each experiment 10 times on a 2016 Android phone, with M = 6 roadmap nodes
and on average N = 11.3 and 29 samples: 1.7 ms and 4 ms to compute the BMP. Here the 10 trials
of an experiment are the example's stroke and 9 copies of it with smooth hand-like noise (about
1 cm, averaged over 9 neighbouring points) added, matched with the example's d_m, so N varies
a little as it did for the report.
"""

from __future__ import annotations

import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from eltlvis_web.commands.replay import PROJECT_ROOT, perform, resolve_path
from eltlvis_web.session import Session, SessionScript
from planner.buchi.translate import clear_caches
from planner.planning.extended import plan_with_sketches
from planner.planning.plan import optimal_plan
from planner.sketch import best_matching_path, match_sketch
from robot_sim import simulate

EXAMPLES = PROJECT_ROOT / "examples"
LAB = {"lab-experiment1": ("experiment 1", 11.3, 1.7), "lab-experiment2": ("experiment 2", 29, 4.0)}
"""Example → (the report's name, its average N, its BMP time in ms)."""
TRIALS = 10
REPEATS = 200


def session_of(name: str, out: Path) -> Session:
    """The example session replayed (its own ``plan`` and ``simulate`` included)."""
    script = SessionScript.load(EXAMPLES / f"{name}.json")
    start = resolve_path(script.map, EXAMPLES, "map") if script.map is not None else None
    session = Session(start, autosave=False)
    perform(session, script, EXAMPLES, out)
    return session


def median_ms(work, repeats: int = REPEATS) -> float:
    times = []
    for _ in range(repeats):
        began = time.perf_counter()
        work()
        times.append(time.perf_counter() - began)
    return statistics.median(times) * 1e3


def strokes(points: tuple, seed: int) -> list[np.ndarray]:
    """The stroke itself, then TRIALS - 1 noisy copies (deterministic)."""
    rng = np.random.default_rng(seed)
    base = np.asarray(points, dtype=float)
    window = np.ones(9) / 9

    def wobble() -> np.ndarray:
        noise = rng.normal(0.0, 0.045, base.shape)
        return np.stack([np.convolve(noise[:, k], window, mode="same") for k in range(2)], axis=1)

    return [base] + [base + wobble() for _ in range(TRIALS - 1)]


def bmp_table(sessions: dict[str, Session]) -> None:
    print("| experiment | M | N (mean of 10) | BMP exact (ms) | BMP paper's table (ms) | match: resample + BMP (ms) "
          "| report: N | report: BMP (ms, 2016 phone) |")
    print("|---|---|---|---|---|---|---|---|")
    for name, (title, report_n, report_ms) in LAB.items():
        session = sessions[name]
        st = session.state
        sketch = st.sketches[0]
        ns, exact, paper, whole = [], [], [], []
        for i, points in enumerate(strokes(sketch.points, seed=len(name))):
            m = match_sketch(st.roadmap, points, distance=st.distance, angle_deg=st.angle_deg)
            ns.append(len(m.samples))
            exact.append(median_ms(lambda: best_matching_path(st.roadmap, m.samples, m.start, m.end)))
            paper.append(median_ms(lambda: best_matching_path(st.roadmap, m.samples, m.start, m.end, method="paper")))
            whole.append(median_ms(lambda: match_sketch(st.roadmap, points, distance=st.distance,
                                                        angle_deg=st.angle_deg)))
        print(f"| {title} | {len(st.roadmap.nodes)} | {statistics.mean(ns):.1f} | {statistics.mean(exact):.3f} "
              f"| {statistics.mean(paper):.3f} | {statistics.mean(whole):.3f} | {report_n} | {report_ms} |")


def plan_table(sessions: dict[str, Session]) -> None:
    print("| session | planner | BA states | product states | cold (ms) | warm (ms) | run | sketch |")
    print("|---|---|---|---|---|---|---|---|")
    for name, session in sessions.items():
        st = session.state
        matches = [s.match for s in st.sketches if s.match is not None]
        planners = [
            ("with the sketches (plan_with_sketches, the session's)",
             lambda: plan_with_sketches(st.roadmap, session.formula, matches)),
            ("sketches ignored (optimal_plan)", lambda: optimal_plan(st.roadmap, session.formula)),
        ]
        for label, work in planners:
            clear_caches()
            began = time.perf_counter()
            plan = work()
            cold = (time.perf_counter() - began) * 1e3
            warm = median_ms(work, repeats=20)
            run = " ".join(plan.prefix + ["(" + " ".join(plan.suffix) + ")ω"])
            status = ", ".join(r.status for r in plan.sketches) or "not used"
            print(f"| {name} | {label} | {plan.automaton.states} | {plan.product.states} | {cold:.1f} | {warm:.2f} "
                  f"| {run} | {status} |")


def mission_table(sessions: dict[str, Session]) -> None:
    print("| session | plan | runs | completed | collisions | mean distance (m) | mean sim time (s) "
          "| wall per run (s) | report |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name, session in sessions.items():
        st = session.state
        loops = next(a.get("loops", 1) for a in session.script().actions if a["do"] == "simulate")
        plans = [("the session's (with the sketches)", st.plan),
                 ("sketches ignored", optimal_plan(st.roadmap, session.formula))]
        seeds = range(TRIALS) if name in LAB else range(3)
        for label, plan in plans:
            runs, walls = [], []
            for seed in seeds:
                began = time.perf_counter()
                runs.append(simulate(st.roadmap, plan, occupancy_map=session.map, loops=loops, seed=seed))
                walls.append(time.perf_counter() - began)
            done = sum(r.reached == r.planned and r.collisions == 0 and r.monitor.satisfied for r in runs)
            report = "succeeded (real TurtleBot, 10 runs)" if name in LAB else "—"
            print(f"| {name} | {label} | {len(runs)} | {done}/{len(runs)} | {sum(r.collisions for r in runs)} "
                  f"| {statistics.mean(r.distance for r in runs):.1f} | {statistics.mean(r.duration for r in runs):.1f} "
                  f"| {statistics.mean(walls):.2f} | {report} |")


def main() -> None:
    with tempfile.TemporaryDirectory() as out:
        sessions = {p.stem: session_of(p.stem, Path(out)) for p in sorted(EXAMPLES.glob("*.json"))}
    print("## BMP time\n")
    bmp_table(sessions)
    print("\n## Plan time\n")
    plan_table(sessions)
    print("\n## Missions\n")
    mission_table(sessions)


if __name__ == "__main__":
    main()
