"""The extended planner: the cheapest run that satisfies the specification and follows the
user's sketches wherever the specification allows (report §"Planning Using E-LTLvis", Alg. 3;
docs/design/algorithms.md §6; the objective and every case are in docs/extended.md).

It runs on the exact planner's core (:func:`planner.planning.exact.cheapest_run`, docs/design/exact-lasso.md):
the minimum over *every* robot lasso, where a sketch's walk is one more move of the search (a
*macro transition*, a :class:`~planner.planning.exact.Shortcut`) with its own lap relation. The automaton is
the formula's pruned TGBA read as in :mod:`planner.planning.walk_reader` (the state kept at a node is the one
before its label is read).

Each sketch is matched to its Best Matching Path π = q_u … q_v (:mod:`planner.sketch`). π is a
macro transition from q_u to q_v that the automaton reads from every state that can read it
(it ends where a run can still be accepted: *live*). From each state s at q_u that cannot, the
macro follows instead, for ``method="closest"``, the *constrained BMP*: the walk of the same
length from q_u of least CWPD among the walks the automaton can read from s and that end live
(a dynamic program over sample, node, last node left and automaton state); for
``method="paper"``, the report's fallback: the cheapest walk from (q_u, s) to a live state at
q_v. Such a macro reads its walk from s only.

A sketch drawn as "go there, then go round" (π returns at its end, round a cycle, to a node
it passed before, q_v … q_v) also gives its *closed loop* π[k:], from where π first leaves q_v,
as a macro transition from q_v (:func:`loop_start`; no constrained walk for it: where it
conflicts, it is not readable), so the run may drive π once and then the loop every round.

A macro transition costs α·(1 + c(walk)/w_min), α = 10⁻⁶·w_min with w_min the smallest edge
weight, and an adjusted one α·(1 + (c(π) + c(walk))/w_min): the search minimises the cost of
the run outside the sketches' walks first, then the cost of those walks, an adjusted walk
counting as π and itself, so that π wins where both are possible (docs/extended.md). Marks
collected inside a walk count (its relation is the whole walk's), so a loop drawn for ``G F``
counts as visiting what it passes. After the search, a closed sketch loop that the run passes
and that keeps the lasso accepted is driven there (:func:`insert_loops`). The plan reports its
real cost, and per sketch what it did with it and why.

>>> from planner.roadmap import Roadmap
>>> ring = Roadmap.model_validate({"nodes": [{"id": f"q{i}", "x": x, "y": y} for i, (x, y) in
...     enumerate([(0, 0), (1, 0), (2, 0), (2, 1), (1, 1), (0, 1)])],
...     "edges": [{"u": f"q{i}", "v": f"q{(i + 1) % 6}"} for i in range(6)] + [{"u": "q1", "v": "q4"}]})
>>> plan_with_sketches(ring, "F q4", []).prefix
['q0', 'q1']
>>> plan = plan_with_sketches(ring, "F q4", [[(0.1, -0.1), (1, -0.1), (2.1, -0.1), (2.1, 1.1), (1.1, 1.1)]], distance=0.5)
>>> plan.prefix, plan.sketches[0].status
(['q0', 'q1', 'q2', 'q3'], 'followed')
>>> plan = plan_with_sketches(ring, "F q4 & G !q3", [[(0.1, -0.1), (1, -0.1), (2.1, -0.1), (2.1, 1.1), (1.1, 1.1)]], distance=0.5)
>>> plan.sketches[0].status, plan.sketches[0].used, plan.sketches[0].reason
('adjusted', ['q0', 'q1', 'q2', 'q1', 'q4'], 'q3 must be avoided: G !q3')
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Literal, Sequence

import numpy as np
from scipy.sparse.csgraph import dijkstra
from scipy.spatial import cKDTree

from planner.errors import NoPlanError, PlannerError, SketchError
from planner.planning.exact import Shortcut, cheapest_run
from planner.planning.laps import Laps
from planner.ltl.formula import Formula, conjuncts
from planner.ltl.parser import parse
from planner.planning.plan import Plan, SketchReport, Size, check_suffix_weight, explain_no_plan, optimal_plan, plan_of_walk
from planner.planning.product import formula_for
from planner.roadmap import Roadmap
from planner.sketch import DEFAULT_ANGLE_DEG, Match, cwpd, match_sketch, segment_distance
from planner.planning.ts import TransitionSystem
from planner.planning.walk_reader import WalkReader

ALPHA = 1e-6
"""A macro transition's cost per unit of the smallest edge weight (the report's infinitesimal α)."""

Stroke = Sequence[Sequence[float]]


@dataclass(frozen=True)
class Macro:
    """One macro transition of sketch ``sketch``: ``walk`` (TS nodes, both ends included, waits
    as repeats), read from the automaton states ``states`` at ``walk[0]`` (``None``: from every
    state that can read it)."""

    sketch: int
    kind: Literal["drawn", "closest", "paper", "loop"]
    """``drawn``: the sketch's BMP; ``closest``: the constrained BMP; ``paper``: the report's
    fallback; ``loop``: the closed loop at the BMP's end (:func:`loop_start`)."""
    states: tuple[int, ...] | None
    walk: tuple[int, ...]
    weight: float
    cwpd: float


# ---------------------------------------------------------------------------------------------
# The constrained BMP: DP over (sample, node, last node left, automaton state), docs/design/algorithms.md §6


class Segments:
    """The walk states of a TS for CWPD dynamic programs, on the nodes ``nodes`` (default: all)
    and the edges between them. Nodes are numbered locally (local node k is ``nodes[k]``); state
    e < 2E is "at a node, came along directed edge e" (the E edges, then reversed), state 2E + k
    "resting at k" (not moved yet). A state's CWPD segment runs from the node left last to the
    current node."""

    def __init__(self, ts: TransitionSystem, nodes: np.ndarray | None = None) -> None:
        self.nodes = np.arange(ts.num_states) if nodes is None else np.asarray(nodes, dtype=np.int64)
        m = len(self.nodes)
        local = np.full(ts.num_states, -1)
        local[self.nodes] = np.arange(m)
        inside = (local[ts.edge_u] >= 0) & (local[ts.edge_v] >= 0)
        eu, ev = local[ts.edge_u[inside]], local[ts.edge_v[inside]]
        self.ts = ts
        self.local = local
        self.moves = 2 * len(eu)
        self.node = np.concatenate([ev, eu, np.arange(m)])
        self.left = np.concatenate([eu, ev, np.arange(m)])
        self.order = np.argsort(self.node, kind="stable")
        """The states sorted by current node; node k's are ``order[first[k]:first[k + 1]]``."""
        self.first = np.searchsorted(self.node[self.order], np.arange(m + 1))
        pos = ts.pos[self.nodes]
        self.a = pos[self.left]
        self.delta = pos[self.node] - self.a
        length2 = (self.delta**2).sum(axis=1)
        self.length2 = np.where(length2 > 0, length2, 1.0)

    def cost(self, sample: np.ndarray) -> np.ndarray:
        """dist(sample, segment) for every state."""
        a, delta = self.a, self.delta
        return segment_distance(sample[0], sample[1], a[:, 0], a[:, 1], delta[:, 0], delta[:, 1], self.length2)


def _min_plus(values: np.ndarray, penalty: Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """``min_b values[:, b] + penalty[b][:, b2]`` for every row and b2, and the first b that gives it."""
    best = values[:, :1] + penalty[0]
    arg = np.zeros(best.shape, dtype=np.int64)
    for b in range(1, len(penalty)):
        candidate = values[:, b : b + 1] + penalty[b]
        better = candidate < best
        np.copyto(best, candidate, where=better)
        arg[better] = b
    return best, arg


def closest_walk(
    segments: Segments, reader: WalkReader, samples: np.ndarray, start: int, end: int, state: int,
    *, relaxed: bool = False,
) -> tuple[float, list[int]] | None:
    """The walk of ``len(samples)`` nodes from ``start`` of least CWPD to ``samples`` among those
    on ``segments``' nodes that the automaton can read from state ``state`` (at ``start``) and
    that end live: (its CWPD, its node indices), or None when there is none. It may end
    anywhere; among walks of equal CWPD one that ends at ``end`` (the sketch's end) is preferred.
    ``relaxed``: among the walks that only pass nodes where some state is live (a superset, so
    its CWPD is a lower bound for every ``state``; ``state`` is then ignored).

    The DP state is (walk state of :class:`Segments`, automaton state), every pair on the walk
    live; a wait or a move reads the label of the node it leaves (:mod:`planner.planning.walk_reader`).
    Ties: a wait before a move, then the lowest state. O(N·E·|S|²) time, O(N·E·|S|)
    back-pointers."""
    ts, laps, size = segments.ts, reader.laps, reader.size
    if segments.local[start] < 0:
        return None
    live_at = reader.live
    if relaxed:
        size, state, live_at = 1, 0, live_at.any(axis=1)[:, None]
        letter_of_node, table = np.zeros(ts.num_states, dtype=np.int64), np.ones((1, 1, 1), dtype=bool)
    else:
        letter_ids: dict[int, int] = {}
        letter_of_node = np.array([letter_ids.setdefault(g, len(letter_ids)) for g in reader.gen])
        table = np.zeros((len(letter_ids), size, size), dtype=bool)
        for relation, k in letter_ids.items():
            for b, targets in enumerate(laps.successors(relation)):
                table[k, b, list(targets)] = True
    node, left, order, first, d = segments.node, segments.left, segments.order, segments.first[:-1], segments.moves
    where = segments.nodes[node]
    arrive = live_at[where][:, None, :]
    stay = table[letter_of_node[where]] & arrive
    go = table[letter_of_node[segments.nodes[left[:d]]]] & arrive[:d]
    wait_penalty = [np.where(stay[:, b, :], 0.0, np.inf) for b in range(size)]
    move_penalty = [np.where(go[:, b, :], 0.0, np.inf) for b in range(size)]
    """penalty[b][st, b2]: 0 when the label read on the way into walk state st (its node's for a
    wait, the node left's for a move) takes b to b2, live at st's node, else ∞."""
    num = len(node)
    values = np.full((num, size), np.inf)
    if live_at[start, state]:
        values[d + segments.local[start], state] = 0.0
    rows = []
    keep = np.arange(num)[:, None] * size
    for sample in samples[1:]:
        new, came_b = _min_plus(values, wait_penalty)
        back = keep + came_b
        ordered = values[order]
        low = np.minimum.reduceat(ordered, first, axis=0)
        pick = np.where(ordered == low[node[order]], np.arange(num)[:, None], num)
        best_state = order[np.minimum.reduceat(pick, first, axis=0)]
        move, move_b = _min_plus(low[left[:d]], move_penalty)
        better = move < new[:d]
        came = best_state[left[:d, None], move_b] * size + move_b
        new[:d] = np.where(better, move, new[:d])
        back[:d] = np.where(better, came, back[:d])
        new += segments.cost(sample)[:, None]
        rows.append(back)
        values = new
    value = float(values.min())
    if not math.isfinite(value):
        return None
    ties = np.flatnonzero(values.ravel() <= value)
    at_end = ties[where[ties // size] == end]
    flat = int(at_end[0] if len(at_end) else ties[0])
    states = [flat]
    for back in reversed(rows):
        states.append(int(back.flat[states[-1]]))
    return value, [int(where[k // size]) for k in reversed(states)]


def constrained_bmp(
    ts: TransitionSystem, reader: WalkReader, samples: np.ndarray, start: int, end: int, states: Sequence[int]
) -> dict[int, tuple[float, list[int]] | None]:
    """:func:`closest_walk` on the whole TS for each automaton state in ``states``, exactly, but
    computed on the nodes near the samples, and once for all states where possible.

    The relaxed walk (``relaxed=True``) is solved first: where the automaton can read it from a
    state and it ends live there, it is that state's optimum (its CWPD is a lower bound), so a
    safety constraint such as ``G !o`` costs one small DP instead of one per state.

    Nodes: on the optimal walk (CWPD V), each sample is within V of its segment, so each node is
    within V + L of a sample (L: the longest edge). Each DP runs on the nodes within r of a
    sample (r = 2L first, doubled while no walk fits); a walk of CWPD V found there is feasible,
    so the optimum lies within V + L; if r < V + L, it runs once more with r = V + L."""
    lengths = np.hypot(*(ts.pos[ts.edge_u] - ts.pos[ts.edge_v]).T)
    reach = float(lengths.max()) if len(lengths) else 0.0
    near = cKDTree(samples).query(ts.pos)[0]

    def solve(state: int, relaxed: bool) -> tuple[float, list[int]] | None:
        radius = 2 * reach if reach > 0 else np.inf
        while True:
            nodes = np.union1d(np.flatnonzero(near <= radius), [start])
            found = closest_walk(Segments(ts, nodes), reader, samples, start, end, state, relaxed=relaxed)
            whole = len(nodes) == ts.num_states
            if found is None:
                if whole:
                    return None
                radius *= 2
            elif whole or found[0] + reach <= radius:
                return found
            else:
                radius = found[0] + reach

    bound = solve(0, True)
    if bound is None:
        return {state: None for state in states}
    return {state: bound if reader.ends(state, bound[1])[0] else solve(state, False) for state in states}


def aligned_cwpd(ts: TransitionSystem, samples: np.ndarray, nodes: Sequence[int]) -> float:
    """The least CWPD of ``samples`` against a walk of any length that passes ``nodes`` in order:
    sample 0 at nodes[0], the last at nodes[-1], each sample at the same node as the one before
    or at a later one, its segment the last edge of ``nodes`` passed (for ``method="paper"``,
    whose fallback walk is not one node per sample).

    >>> from planner.roadmap import Roadmap
    >>> ts = TransitionSystem.from_roadmap(Roadmap.model_validate({"nodes": [{"id": "a", "x": 0, "y": 0},
    ...     {"id": "b", "x": 2, "y": 0}, {"id": "c", "x": 2, "y": 2}], "edges": [{"u": "a", "v": "b"}, {"u": "b", "v": "c"}]}))
    >>> aligned_cwpd(ts, np.array([(0, 0), (2, 2)]), [0, 1, 2])
    0.0
    """
    a = ts.pos[np.asarray([nodes[0]] + list(nodes[:-1]))]
    b = ts.pos[np.asarray(nodes)]
    delta = b - a
    length2 = (delta**2).sum(axis=1)
    dist = segment_distance(samples[:, 0:1], samples[:, 1:2], a[:, 0], a[:, 1], delta[:, 0], delta[:, 1],
                            np.where(length2 > 0, length2, 1.0))
    best = np.full(len(nodes), np.inf)
    best[0] = 0.0
    for row in dist[1:]:
        best = np.minimum.accumulate(best) + row
    return float(best[-1])


# ---------------------------------------------------------------------------------------------
# Macro transitions


def _as_match(ts: TransitionSystem, sketch: Match | Stroke, index: int, distance: float | None,
              angle_deg: float) -> Match:
    if isinstance(sketch, Match):
        for i, q in enumerate(sketch.path):
            if q not in ts.index:
                raise SketchError(f"sketch {index}", f"path[{i}]", f"no such node {q!r} in the roadmap")
        if len(sketch.path) != len(sketch.samples) or not sketch.path:
            raise SketchError(f"sketch {index}", "path", "needs one node per sample")
        return sketch
    try:
        return match_sketch(ts, sketch, distance=distance, angle_deg=angle_deg)
    except SketchError as error:
        raise SketchError(f"sketch {index}", ": ".join(p for p in (error.what, error.where) if p), error.why) from None


def loop_start(path: Sequence[object]) -> int | None:
    """Where the closed loop at the end of a walk (one node per sample) starts: the last sample
    of the walk's first visit to its end node, when the walk leaves that node and comes back to
    it going round (the loop's edges hold a cycle: not only there and back, like a stroke whose
    end overshoots a node and returns to it). None otherwise, and when the whole walk is a loop
    (it starts at its end node).

    >>> loop_start(["q0", "q1", "q1", "q4", "q2", "q3", "q1", "q1"])
    2
    >>> loop_start(["q0", "q1", "q2", "q3", "q1", "q4", "q5", "q1"])
    1
    >>> loop_start(["q0", "q1", "q2"]), loop_start(["q1", "q4", "q1"]), loop_start(["q0", "q1", "q2", "q1"])
    (None, None, None)
    """
    end = path[-1]
    if path[0] == end:
        return None
    k = path.index(end)
    while k + 1 < len(path) and path[k + 1] == end:
        k += 1
    closed = _collapse(path[k:])
    edges = {frozenset(e) for e in zip(closed, closed[1:])}
    return k if k < len(path) - 1 and len(edges) >= len(set(closed)) else None


def sketch_macros(reader: WalkReader, match: Match, index: int, method: Literal["closest", "paper"]) -> list[Macro]:
    """The macro transitions of one sketch: its BMP, a constrained (or fallback) walk per
    automaton state at its start that cannot read the BMP, and its closed loop
    (:func:`loop_start`). A walk no state can read, or one that does not move, is left out."""
    ts = reader.ts
    walk = [ts.index[q] for q in match.path]
    samples = np.asarray(match.samples, dtype=float)
    positive = ts.weights[ts.weights > 0]
    w_min = float(positive.min()) if len(positive) else 1.0
    starts = np.flatnonzero(reader.live[walk[0]]).tolist()
    blocked = [s for s in starts if not reader.ends(s, walk)[0]]
    macros = []
    if len(walk) > 1 and len(blocked) < len(starts):
        macros.append(Macro(index, "drawn", None, tuple(walk), ALPHA * (w_min + _length(ts, walk)), match.cwpd))
    found: dict[tuple[int, ...], tuple[float, list[int]]] = {}
    if method == "closest" and blocked:
        for s, got in constrained_bmp(ts, reader, samples, walk[0], walk[-1], blocked).items():
            if got is not None:
                found.setdefault(tuple(got[1]), (got[0], []))[1].append(s)
    elif blocked:
        for s in blocked:
            fallback = _cheapest_walk(reader, walk[0], s, walk[-1])
            if fallback is not None:
                found.setdefault(tuple(fallback), (aligned_cwpd(ts, samples, _collapse(fallback)), []))[1].append(s)
    penalty = _length(ts, walk)
    for used, (value, states) in sorted(found.items()):
        if len(used) > 1:  # a walk that does not move would be a cycle that reads nothing for free
            macros.append(Macro(index, method, tuple(states), used, ALPHA * (w_min + penalty + _length(ts, used)), value))
    k = loop_start(walk)
    if k is not None:
        loop = walk[k:]
        if any(reader.ends(s, loop)[0] for s in np.flatnonzero(reader.live[loop[0]]).tolist()):
            value = cwpd(ts, samples[k:], match.path[k:])
            macros.append(Macro(index, "loop", None, tuple(loop), ALPHA * (w_min + _length(ts, loop)), value))
    return macros


def _length(ts: TransitionSystem, walk: Sequence[int]) -> float:
    return sum(ts.weight(a, b) for a, b in zip(walk, walk[1:]))


def _cheapest_walk(reader: WalkReader, start: int, state: int, end: int) -> list[int] | None:
    """The report's fallback: the nodes of a cheapest walk from ``start`` with the automaton in
    ``state`` to a live pair at node ``end`` (ties: the lowest state), or None when there is none."""
    size = reader.size
    source = start * size + state
    dist, pred = dijkstra(reader.graph, indices=source, return_predecessors=True)
    targets = [end * size + t for t in range(size) if reader.live[end, t] and math.isfinite(dist[end * size + t])]
    if not targets:
        return None
    t = min(targets, key=lambda k: (dist[k], k))
    path = [t]
    while path[-1] != source:
        path.append(int(pred[path[-1]]))
    return [k // size for k in reversed(path)]


def _collapse(walk: Sequence[int]) -> list[int]:
    return [q for i, q in enumerate(walk) if i == 0 or q != walk[i - 1]]


# ---------------------------------------------------------------------------------------------
# Reasons


def _rejects(ts: TransitionSystem, part: Formula, history: Sequence[int] | None, walk: Sequence[int]) -> bool:
    """Whether ``part`` alone forbids ``walk`` after the run ``history`` (which ends at walk[0]),
    or, without a history, from every state it can have at walk[0]."""
    reader = WalkReader(ts, Laps(formula_for(ts, part), ts.labels))
    if history is None:
        starts = set(np.flatnonzero(reader.live[walk[0]]).tolist())
    else:
        starts = reader.ends(0, history)[0] if reader.size else set()
    return not any(reader.ends(s, walk)[0] for s in starts)


def conflict_reason(
    reader: WalkReader, formula: Formula, states: Sequence[int], walk: Sequence[int], history: Sequence[int] | None,
) -> str:
    """Why the automaton cannot read ``walk`` from any state in ``states``: the proposition at
    the first node where no live state is left and the top-level conjunct that forbids it, e.g.
    ``"q2 must be avoided: G !q2"``."""
    ts, laps = reader.ts, reader.laps
    fail = max(reader.ends(s, walk)[1] for s in states)
    if fail >= len(walk):
        return ""
    node = walk[fail]
    before = set(states)
    if fail > 0:
        succ = laps.successors(reader.gen[walk[fail - 1]])
        before = {t for s in states for b in reader.ends(s, walk[:fail])[0] for t in succ[b]}
    somewhere = reader.live.any(axis=0)
    culprit = ""
    for p in sorted(ts.labels[node] & set(laps.aps)):
        without = laps.successors(laps.step(laps.letter(ts.labels[node] - {p})))
        if any(somewhere[t] for b in before for t in without[b]):
            culprit = p
            break
    parts = conjuncts(formula)
    part = formula
    if len(parts) > 1:
        blamed = [c for c in parts if _rejects(ts, c, history, walk[: fail + 1])]
        blamed.sort(key=lambda c: culprit not in c.props())
        part = blamed[0] if blamed else formula
    if culprit:
        return f"{culprit} must be avoided: {part}"
    return f"the specification does not allow {ts.ids[node]} at that point of the sketch: {part}"


# ---------------------------------------------------------------------------------------------
# The planner


def _check(suffix_weight: float, method: str) -> None:
    check_suffix_weight(suffix_weight)
    if method not in ("closest", "paper"):
        raise PlannerError("method", repr(method), "must be 'closest' or 'paper'")


def _times(count: int, every_round: bool) -> str:
    if every_round:
        return "every round"
    return {1: "once", 2: "twice"}.get(count, f"{count} times")


def _how_driven(ts: TransitionSystem, mine: Sequence[tuple[Macro, bool]]) -> str:
    """How the run drives a sketch that has a closed loop, in the order of first use, e.g.
    "driven once, then its loop q1 q4 q2 q3 q1 every round"; "" when it never drives the loop.
    ``mine`` are the sketch's macros the run drives, with whether each is in the lasso's loop."""
    loops = [every for m, every in mine if m.kind == "loop"]
    if not loops:
        return ""
    loop = next(m for m, _ in mine if m.kind == "loop")
    text = f"its loop {' '.join(ts.ids[q] for q in _collapse(loop.walk))} {_times(len(loops), any(loops))}"
    leads = [every for m, every in mine if m.kind != "loop"]
    if not leads:
        return text
    lead = f"driven {_times(len(leads), any(leads))}"
    return f"{text}, then {lead}" if mine[0][0].kind == "loop" else f"{lead}, then {text}"


def _report(
    reader: WalkReader, formula: Formula, match: Match, index: int,
    macros: Sequence[Macro], used: list[tuple[int, list[int], bool]], run_nodes: set[int],
) -> SketchReport:
    """The per-sketch report of docs/design/contracts.md; ``used`` are (macro index, the run up
    to its start, whether it is in the lasso's loop) in run order."""
    ts = reader.ts
    walk = [ts.index[q] for q in match.path]
    base = dict(index=index, samples=[tuple(p) for p in match.samples], bmp=list(match.nodes), cwpd_drawn=match.cwpd)
    mine = [(macros[k], history, every) for k, history, every in used if macros[k].sketch == index]
    how = _how_driven(ts, [(m, every) for m, _, every in mine])
    adjusted = [(m, h) for m, h, _ in mine if m.kind in ("closest", "paper")]
    u, v = match.start, match.end
    if adjusted:
        macro, history = adjusted[0]
        states = sorted(set(macro.states or ()) & reader.ends(0, history)[0]) or list(macro.states or ())
        reason = conflict_reason(reader, formula, states, walk, history)
        return SketchReport(status="adjusted", used=[ts.ids[q] for q in _collapse(macro.walk)],
                            cwpd_used=macro.cwpd, reason=reason + (f"; {how}" if how else ""), **base)
    if any(m.kind == "drawn" for m, _, _ in mine):
        return SketchReport(status="followed", used=list(match.nodes), cwpd_used=match.cwpd, reason=how, **base)
    if mine:
        loop = mine[0][0]
        return SketchReport(status="followed", used=[ts.ids[q] for q in _collapse(loop.walk)], cwpd_used=loop.cwpd,
                            reason=f"only {how}: the plan does not need the lead-in from {u} to {v}", **base)
    if walk[0] not in run_nodes:
        why = f"the plan does not pass {u}, where the sketch starts"
    else:
        why = f"the plan does not need the stretch from {u} to {v}"
    states = np.flatnonzero(reader.live[walk[0]]).tolist()
    if states and not any(reader.ends(s, walk)[0] for s in states):
        why += "; besides, " + conflict_reason(reader, formula, states, walk, None)
    elif not states:
        why = f"the specification never lets the robot be at {u}"
    return SketchReport(status="unused", reason=why, **base)


Taken = list[tuple[int, bool, int]]
"""Macros a run drives: (macro index, whether in the lasso's loop, where its walk starts)."""


def insert_loops(
    reader: WalkReader, prefix: list[int], loop: list[int], taken: Taken, macros: Sequence[Macro]
) -> tuple[list[int], list[int], Taken]:
    """Drive the closed sketch walks the run passes: for each sketch the run does not use that
    has a closed macro (from x back to x, read from every state), insert it at the first visit
    of x in the lasso's loop where the lasso stays accepted (so every round drives it), else in
    its prefix; never inside the walk of a macro the run drives. ``prefix`` and ``loop`` are TS
    nodes, the knot ``loop[0]``."""
    used = {macros[k].sketch for k, _, _ in taken}
    for k, macro in enumerate(macros):
        walk = list(macro.walk)
        if macro.sketch in used or macro.states is not None or walk[0] != walk[-1]:
            continue
        for in_loop, nodes in ((True, loop), (False, prefix)):
            inside = {i for j, where, at in taken if where == in_loop for i in range(at + 1, at + len(macros[j].walk) - 1)}

            def keeps(i: int) -> bool:
                grown = nodes[:i] + walk[:-1] + nodes[i:]
                return reader.accepts(prefix, grown) if in_loop else reader.accepts(grown, loop)

            at = next((i for i, q in enumerate(nodes) if q == walk[0] and i not in inside and keeps(i)), None)
            if at is None:
                continue
            grown = nodes[:at] + walk[:-1] + nodes[at:]
            prefix, loop = (prefix, grown) if in_loop else (grown, loop)
            taken = [(j, where, pos + (len(walk) - 1 if where == in_loop and pos >= at else 0))
                     for j, where, pos in taken] + [(k, in_loop, at)]
            used.add(macro.sketch)
            break
    return prefix, loop, taken


def plan_with_sketches(
    roadmap: Roadmap,
    formula: str | Formula,
    sketches: Sequence[Match | Stroke],
    *,
    start: str | None = None,
    suffix_weight: float = 1.0,
    method: Literal["closest", "paper"] = "closest",
    distance: float | None = None,
    angle_deg: float = DEFAULT_ANGLE_DEG,
    max_states: int | None = None,
) -> Plan:
    """The optimal plan of ``formula`` that follows ``sketches`` wherever the formula allows
    (docs/design/algorithms.md §6, objective in docs/extended.md), with one :class:`SketchReport` per sketch.

    ``sketches`` are raw strokes (points in map metres, matched with ``distance`` and
    ``angle_deg`` as in :func:`planner.sketch.match_sketch`) or :class:`Match` objects. The run
    always satisfies ``formula``; its reported cost is its real cost. ``max_states`` bounds the
    exact search as in :func:`planner.planning.plan.optimal_plan`. Raises
    :class:`~planner.errors.NoPlanError` when no run satisfies the formula, and the package's
    other errors on bad input (the sketch named by its index).
    """
    _check(suffix_weight, method)
    tree = parse(formula) if isinstance(formula, str) else formula
    ts = TransitionSystem.from_roadmap(roadmap, start)
    matches = [_as_match(ts, s, i, distance, angle_deg) for i, s in enumerate(sketches)]
    if not matches:
        return optimal_plan(roadmap, tree, start=start, suffix_weight=suffix_weight, max_states=max_states)
    clock = time.perf_counter()
    laps = Laps(formula_for(ts, tree), ts.labels)
    translated = time.perf_counter()
    reader = WalkReader(ts, laps)
    built = time.perf_counter()
    macros = [m for i, match in enumerate(matches) for m in sketch_macros(reader, match, i, method)]
    shortcuts = [Shortcut(m.walk, m.weight, reader.relation(m.walk, m.states)) for m in macros]
    sketched = time.perf_counter()
    run = cheapest_run(ts, laps, suffix_weight=suffix_weight, max_states=max_states, shortcuts=shortcuts)
    if run is None:
        raise NoPlanError(explain_no_plan(ts, tree))
    searched = time.perf_counter()
    prefix, loop, taken = insert_loops(reader, run.prefix, run.loop, list(run.taken), macros)
    timing = {
        "translate": (translated - clock) * 1e3,
        "product": (built - translated) * 1e3,
        "sketches": (sketched - built) * 1e3,
        "search": (searched - sketched) * 1e3,
    }
    plan = plan_of_walk(ts, prefix, loop, formula=tree, suffix_weight=suffix_weight, shortest=True, timing_ms=timing,
                        automaton=Size(states=laps.num_states, edges=len(laps.edges)),
                        product=Size(states=run.settled, edges=run.relaxed))
    used = [(k, (prefix + loop[: at + 1]) if in_loop else prefix[: at + 1], in_loop)
            for k, in_loop, at in sorted(taken, key=lambda x: (x[1], x[2]))]
    run_nodes = {ts.index[q] for q in plan.prefix + plan.suffix}
    reports = [_report(reader, tree, m, i, macros, used, run_nodes) for i, m in enumerate(matches)]
    return plan.model_copy(update={"sketches": reports})
