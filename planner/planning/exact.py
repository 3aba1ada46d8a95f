"""The exact cheapest robot lasso: min c(u) + λ·c(v) over every robot run u·v^ω that satisfies
the formula (docs/design/exact-lasso.md; the objective of docs/design/algorithms.md §3).

The automaton is the formula's pruned TGBA and its lap relations (:mod:`planner.planning.laps`). A node
is *dead* when its label lets the automaton go nowhere (the robot may never be there), a
*corridor* node when its label's relation is the corridor relation E (:func:`corridor_relation`:
the most frequent label relation whose powers settle, E^p = E^(p+1); the identity, p = 0, for an
unlabelled node and a formula without ``X``; the letter that only forgets ``!a`` of
``G (a -> X !a)``, p = 2), else a *key* node; the start is always a key node. The search runs on
the key nodes only, joined by the cheapest walks through corridor nodes, one per number k ≤ p
of corridor letters read (a wait at a corridor node reads one more), each reading E^min(k, p)
(one Dijkstra per key node that touches a corridor, on p + 1 layers):

1. the prefix: one Dijkstra over (key node, automaton state) from (start, initial state), the
   state being the one *before* the node's label is read (a move reads the label of the node
   it leaves, so a lasso's word is the labels of its nodes in order);
2. for each candidate *root* r (a key node that a loop of some accepting component must pass:
   where the component's rarest relevant mark can be collected, or any of its key nodes when it
   has none), in increasing order of a lower bound, an A* search on two layers: (node, relation
   of the loop so far) from (r, identity), λ·cost per move; a jump to (x, relation, s0) costing
   the prefix to x with automaton state s0 (x a key node, or a corridor node x on the move: the
   *knot*); then (node, relation, automaton state) back to r. Reaching r with a state in
   ``valid(relation)`` closes an accepting lasso. The potential: λ·(distance back to r), and on
   the first layer also min(1, λ)·(distance from the start); each search stops at the best cost.
3. a wait forever at one node (a key node, or a corridor node for a loop made of corridor nodes
   only, which relates like one) is priced from the prefix directly; the cheapest of them is the
   first bound of the loop searches.

The cheapest closing over all roots is the optimum over all lassos. The A* potentials also
count the marks a loop has still to collect (:class:`_Missing`: a spanning tree over them
raised by Held–Karp penalties, :mod:`planner.planning.tour_bound`, the TSP bound of a patrol); the moves
out of a key node are built when a search first leaves it (:class:`_Moves`); no loop is
searched when a wait already costs the *floor* (the cheapest prefix to a letter every accepted
word reads, :func:`_floor`); corridors of a letter that is not the identity are dropped when
their walks between any two key nodes would outnumber the roadmap's edges. ``max_states``
bounds the number of settled search states (prefix and loop searches together); past it the
search raises :class:`~planner.errors.PlannerError`, so a budget can stop a search that would
take too long.

>>> from planner.roadmap import Roadmap
>>> from planner.ltl.parser import parse
>>> rm = Roadmap.model_validate({"nodes": [{"id": f"q{i}", "x": i, "y": 0, "props": [f"q{i}"]} for i in range(3)],
...     "edges": [{"u": "q0", "v": "q1"}, {"u": "q1", "v": "q2"}]})
>>> run = cheapest_run(TransitionSystem.from_roadmap(rm), Laps(parse("G F q0 & G F q2")))
>>> run.prefix, run.loop, run.cost
([], [0, 1, 2, 1], 4.0)
"""

from __future__ import annotations

import heapq
import math
import time
from collections import Counter
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from scipy.sparse.csgraph import connected_components, dijkstra

from planner.budget import check
from planner.errors import PlannerError
from planner.planning.laps import Laps
from planner.planning.paths import TIE, csr
from planner.planning.tour_bound import penalties, spanning_tree
from planner.planning.ts import TransitionSystem


@dataclass(frozen=True)
class CheapestRun:
    """A cheapest lasso as TS node indices: ``prefix`` (may be empty), then ``loop`` forever
    (from the knot, waits as repeats); ``cost`` = c(prefix) + λ·c(loop); ``settled`` and
    ``relaxed``: the search states settled and the edges relaxed."""

    prefix: list[int]
    loop: list[int]
    cost: float
    settled: int
    relaxed: int
    build_ms: float
    """Milliseconds spent on the key-node graph and the prefix search (the rest: the loops)."""
    taken: tuple[tuple[int, bool, int], ...] = ()
    """The shortcuts the run drives, in run order: (shortcut index, whether in the loop, the
    position in ``prefix`` or ``loop`` where its walk starts)."""


@dataclass(frozen=True)
class Shortcut:
    """An extra move of the search (the extended planner's macro transitions): from ``walk[0]``
    to ``walk[-1]`` along ``walk`` (TS nodes, waits as repeats) at ``cost``, reading the lap
    relation ``relation`` (a :class:`~planner.planning.laps.Laps` id: the letters of ``walk[:-1]``, which
    may be restricted to some automaton states at ``walk[0]``)."""

    walk: tuple[int, ...]
    cost: float
    relation: int


class _Budget:
    def __init__(self, max_states: int | None) -> None:
        self.max_states = max_states
        self.settled = 0
        self.relaxed = 0

    def settle(self) -> None:
        self.settled += 1
        check("product", self.settled)
        if self.max_states is not None and self.settled > self.max_states:
            raise PlannerError("plan", f"more than {self.max_states} search states",
                               "the search budget is exhausted before the cheapest run was found")


SOURCES_AT_ONCE = 32
"""Key nodes whose corridor distances one scipy call computes (the deadline is checked between calls)."""


class _Keys:
    """The key-node graph: key nodes, cheapest corridors between them, and corridor distances
    from the key nodes that touch a corridor, per *layer*: a walk from a key node is in layer
    L at a corridor node or key node when it has passed L + 1 corridor nodes so far (that node
    included if it is a corridor node), the last layer counting all further ones too."""

    def __init__(self, ts: TransitionSystem, gen: list[int], dead: list[bool], forced: set[int],
                 corridor: int, layers: int) -> None:
        n = ts.num_states
        neutral = [gen[q] == corridor and not dead[q] and q not in forced for q in range(n)]
        neutral[ts.init] = False
        self.keys = [q for q in range(n) if not dead[q] and not neutral[q]]
        self.index = {q: i for i, q in enumerate(self.keys)}
        self.corridor = np.array([q for q in range(n) if neutral[q]], dtype=np.int64)
        self.layers = layers
        src_all = np.repeat(np.arange(n), np.diff(ts.indptr))
        alive = ~np.array(dead)
        keep = alive[src_all] & alive[ts.indices]
        src, dst, w = src_all[keep], ts.indices[keep].astype(np.int64), ts.weights[keep]
        is_key = ~np.array(neutral) & alive
        neutral_a = np.array(neutral)
        key_of = np.full(n, -1)
        key_of[self.keys] = np.arange(len(self.keys))
        direct = is_key[src] & is_key[dst]
        enter = is_key[src] & neutral_a[dst]
        inner = neutral_a[src] & neutral_a[dst]
        leave = neutral_a[src] & is_key[dst]
        top = layers - 1
        parts = [(layers * n + key_of[src[enter]], dst[enter], w[enter])]
        for layer in range(layers):
            parts.append((layer * n + src[inner], min(layer + 1, top) * n + dst[inner], w[inner]))
            parts.append((layer * n + src[leave], layer * n + dst[leave], w[leave]))
            if layer < top:  # a wait at a corridor node reads its letter once more, for free
                parts.append((layer * n + self.corridor, (layer + 1) * n + self.corridor, np.zeros(len(self.corridor))))
        self.split = (layers * n + len(self.keys), *(np.concatenate(c) for c in zip(*parts)))
        """Node q in layer L is L·n + q, key k's source layers·n + k; no key–key edges, so its
        distances from a key's source go through corridor nodes only."""
        touching = np.unique(key_of[src[enter]]).tolist()
        self.sources = touching
        self.row = {k: i for i, k in enumerate(touching)}
        self.direct: list[dict[int, float]] = [{} for _ in self.keys]
        """Per key: the cheapest roadmap edge to each other key."""
        for u, v, c in zip(key_of[src[direct]].tolist(), key_of[dst[direct]].tolist(), w[direct].tolist()):
            if c < self.direct[u].get(v, math.inf):
                self.direct[u][v] = c
        self.through: list[list[dict[int, float]]] = [[{} for _ in range(layers)] for _ in self.keys]
        """Per key and layer: the cheapest walk through corridor nodes to each key (itself too)."""
        if touching:
            graph, rows, preds = csr(*self.split), [], []
            for first in range(0, len(touching), SOURCES_AT_ONCE):  # the deadline is checked between
                check("plan")
                found = dijkstra(graph, indices=[layers * n + k for k in touching[first:first + SOURCES_AT_ONCE]],
                                 return_predecessors=True)
                rows.append(found[0])
                preds.append(found[1])
            self.dist, self.pred = np.concatenate(rows), np.concatenate(preds)
            keys = np.array(self.keys)
            for k, row in zip(touching, self.dist.tolist()):
                for layer in range(layers):
                    self.through[k][layer] = {j: row[layer * n + q] for j, q in enumerate(keys.tolist())
                                              if math.isfinite(row[layer * n + q])}
        else:
            self.dist = np.zeros((0, layers * n + len(self.keys)))
        self.n = n
        self.ts = ts
        self.neutral = neutral
        position = np.full(n, -1)
        position[self.corridor] = np.arange(len(self.corridor))
        count, part = connected_components(
            csr(len(self.corridor), position[src[inner]], position[dst[inner]], w[inner]), directed=False)
        pairs = sorted(set(zip(part[position[dst[enter]]].tolist(), key_of[src[enter]].tolist())))
        touching_of: dict[int, list[int]] = {}
        for c, k in pairs:
            touching_of.setdefault(c, []).append(k)
        members = np.argsort(part, kind="stable")
        bounds = np.searchsorted(part[members], np.arange(count + 1))
        self.regions = [(members[bounds[c]:bounds[c + 1]], touching_of[c]) for c in sorted(touching_of)]
        """Per connected corridor region: its positions in ``corridor`` and the key nodes touching it."""

    def to(self, k: int, layer: int) -> np.ndarray:
        """Corridor distances from key ``k`` in ``layer``, one per node of ``corridor``."""
        return self.dist[self.row[k], layer * self.n + self.corridor]

    def path(self, k: int, q: int, layer: int) -> list[int]:
        """A cheapest corridor walk from key ``k`` to node ``q`` (a key node or a corridor
        node) arriving in ``layer``, both ends included; ties: read backwards, the lowest node first."""
        n, top = self.n, self.layers - 1
        dist, pred, origin, ts = self.dist[self.row[k]], self.pred[self.row[k]], self.keys[k], self.ts
        walk = [layer * n + q]
        while walk[-1] < self.layers * n:
            layer, here = divmod(walk[-1], n)
            at = dist[walk[-1]]
            back = None
            steps = [((layer - 1) * n + here, 0.0)] if self.neutral[here] and layer > 0 else []
            for p, c in zip(ts.neighbors(here).tolist(), ts.neighbor_weights(here).tolist()):
                if self.neutral[p]:
                    froms = [layer] if not self.neutral[here] else [layer - 1] * (layer > 0) + [top] * (layer == top)
                    steps += [(f * n + p, c) for f in froms]
                elif p == origin and self.neutral[here] and layer == 0:
                    steps.append((self.layers * n + k, c))
            for node, c in steps:
                if back is None and (dist[node] < at or c == 0.0) and dist[node] + c <= at + TIE * max(1.0, at):
                    back = node
            walk.append(back if back is not None else int(pred[walk[-1]]))
        return [origin] + [node % n for node in walk[::-1][1:]]


class _Moves:
    """The moves of the search out of each key node, built the first time a search leaves it (a
    prefix search that stops early leaves most key nodes alone): (key, cost, relation read,
    kind) of each move, the wait first, of the moves to one key with one relation only the
    cheapest, then the ``extra`` ones (shortcuts); and the automaton successors of each."""

    def __init__(self, laps: Laps, g: _Keys, kgen: list[int], kthrough: list[list[int]], p: int,
                 extra: dict[int, list[tuple[int, float, int, int]]]) -> None:
        self.laps, self.g, self.kgen, self.kthrough, self.p, self.extra = laps, g, kgen, kthrough, p, extra
        self.built: dict[int, tuple[list[tuple[int, float, int, int]], list]] = {}

    def out(self, i: int) -> list[tuple[int, float, int, int]]:
        return self._build(i)[0]

    def successors(self, i: int) -> list:
        return self._build(i)[1]

    def every(self) -> list[list[tuple[int, float, int, int]]]:
        return [self.out(i) for i in range(len(self.kgen))]

    def _build(self, i: int) -> tuple[list[tuple[int, float, int, int]], list]:
        found = self.built.get(i)
        if found is None:
            laps, g, rel_i, p = self.laps, self.g, self.kgen[i], self.p
            cheapest: dict[tuple[int, int], tuple[float, int]] = {(i, rel_i): (0.0, MOVE)}
            walks = [(j, c, rel_i, MOVE) for j, c in sorted(g.direct[i].items())]
            for layer, ends in enumerate(g.through[i]):
                rel = self.kthrough[i][min(layer + 1, p)]
                walks += [(j, c, rel, CORRIDOR - layer) for j, c in sorted(ends.items())]
            for j, c, rel, kind in walks:
                if c < cheapest.get((j, rel), (math.inf,))[0] and any(laps.relations[rel]):
                    cheapest[(j, rel)] = (c, kind)
            out = [(j, c, rel, kind) for (j, rel), (c, kind) in cheapest.items()] + self.extra.get(i, [])
            found = self.built[i] = out, [laps.successors(rel) for _, _, rel, _ in out]
        return found


def _below(value: float, best: float) -> bool:
    """Whether ``value`` is below ``best`` by more than the tie tolerance."""
    return value < best - TIE * max(1.0, abs(best)) if math.isfinite(best) else value < best


def _limit(best: float) -> float:
    """Costs from here up cannot beat ``best`` (the tie tolerance below it)."""
    return best - TIE * max(1.0, abs(best)) if math.isfinite(best) else math.inf


def _roots(laps: Laps, collectors: list[tuple[int, int]]) -> list[int]:
    """Key indices that every accepting loop passes one of. ``collectors`` are the moves a loop
    reads, as (key index, relation): each move from a key node (its label, then the corridor
    nodes or the shortcut's walk it takes).
    Per accepting component: the keys whose moves collect its rarest relevant mark, or, when it
    has none, every key whose moves have an edge inside it."""
    comps: dict[int, list[int]] = {}
    for s in range(laps.num_states):
        if laps.required[s] >= 0:
            comps.setdefault(laps.component[s], []).append(s)
    roots: set[int] = set()
    for states in comps.values():
        inside = set(states)
        need = laps.required[states[0]]
        collected = []
        for i, relation in collectors:
            rows = laps.relations[relation]
            marks, enabled = 0, False
            for s in states:
                for t, masks in rows[s]:
                    if t in inside:
                        enabled = True
                        for m in masks:
                            marks |= m
            collected.append(marks if enabled else -1)
        if need == 0:
            roots.update(i for (i, _), m in zip(collectors, collected) if m >= 0)
            continue
        bits = [1 << b for b in range(need.bit_length()) if need >> b & 1]
        rarest = min(bits, key=lambda b: (sum(1 for m in collected if m >= 0 and m & b), b))
        roots.update(i for (i, _), m in zip(collectors, collected) if m >= 0 and m & rarest)
    return sorted(roots)


MOVE, KNOT, CORRIDOR = -1, -2, -3
"""Kinds of search moves besides shortcut indices: a roadmap edge between key nodes (or a wait),
a jump to the knot on a corridor; ``CORRIDOR - L``: a walk through corridor nodes between key
nodes that arrives in layer L (:class:`_Keys`)."""


def corridor_relation(laps: Laps, relations: Sequence[int], most: int = 6) -> tuple[int, int]:
    """The relation E of the corridor nodes and its index p: the most frequent of ``relations``
    (the lap relations of the labels of the nodes that may be corridor nodes, in node order; of
    equally frequent ones the first) whose powers
    settle, E^p = E^(p+1) for the least p ≤ ``most`` (E^0 the identity), so that a walk
    through p or more corridor nodes reads E^p; the identity (p = 0) when none settles.

    >>> from planner.ltl.parser import parse
    >>> laps = Laps(parse("G (a -> X !a)"))
    >>> blank, a = laps.step(laps.letter(())), laps.step(laps.letter({"a"}))
    >>> corridor_relation(laps, [a, blank, blank]) == (blank, 2), corridor_relation(laps, []) == (0, 0)
    (True, True)
    """
    counts = Counter(relations)  # in order of first occurrence: ties go to the relation met first
    for relation, _ in sorted(counts.items(), key=lambda item: -item[1]):
        power = 0
        for index in range(most + 1):
            following = laps.then(power, relation)
            if following == power:
                return relation, index
            power = following
    return 0, 0


def cheapest_run(
    ts: TransitionSystem, laps: Laps, *, suffix_weight: float = 1.0, max_states: int | None = None,
    shortcuts: Sequence[Shortcut] = (),
) -> CheapestRun | None:
    """The cheapest lasso of ``ts`` from its start whose word the automaton of ``laps``
    accepts, or ``None`` when there is none (see the module's docstring for the method).

    ``shortcuts`` are extra moves (:class:`Shortcut`) the run may take besides the roadmap's;
    their ends are key nodes, and a lasso's knot is never inside one."""
    lam = float(suffix_weight)
    size = laps.num_states
    if size == 0:
        return None
    clock = time.perf_counter()
    budget = _Budget(max_states)
    of_label = {label: laps.step(laps.letter(label)) for label in dict.fromkeys(ts.labels)}
    gen = [of_label[label] for label in ts.labels]
    dead = [not any(laps.relations[g]) for g in gen]
    if dead[ts.init]:
        return None
    usable = [k for k, cut in enumerate(shortcuts)
              if len(cut.walk) > 1 and not dead[cut.walk[-1]] and any(laps.relations[cut.relation])]
    forced = {q for k in usable for q in (shortcuts[k].walk[0], shortcuts[k].walk[-1])}
    E, p = corridor_relation(laps, [gen[q] for q in range(ts.num_states)
                                    if not dead[q] and q not in forced and q != ts.init])
    key_count = sum(1 for q in range(ts.num_states) if not dead[q] and gen[q] != E)
    if p and (key_count + 1) ** 2 * (p + 1) > len(ts.indices):
        E, p = 0, 0  # the corridor walks between any two keys would outnumber the roadmap's edges
    g = _Keys(ts, gen, dead, forced, E, p + 1)
    power = [0]
    for _ in range(p):
        power.append(laps.then(power[-1], E))
    """E^0 … E^p; a walk through k corridor nodes reads power[min(k, p)]."""
    psucc = [laps.successors(rel) for rel in power]
    keys, K = g.keys, len(g.keys)
    kgen = [gen[q] for q in keys]
    ksucc = [laps.successors(e) for e in kgen]
    kthrough = [[laps.then(rel, e) for e in power] for rel in kgen]
    """Per key and k: the relation of its label, then k corridor nodes."""
    start = g.index[ts.init]
    extra: dict[int, list[tuple[int, float, int, int]]] = {}
    for k in usable:
        cut = shortcuts[k]
        extra.setdefault(g.index[cut.walk[0]], []).append((g.index[cut.walk[-1]], cut.cost, cut.relation, k))
    moves = _Moves(laps, g, kgen, kthrough, p, extra)

    # 1. the prefix: (key, state before its label) from (start, initial state)
    reached = [[math.inf] * size for _ in range(K)]
    pred0: dict[tuple[int, int], tuple[int, int, int]] = {}
    reached[start][0] = 0.0
    heap = [(0.0, start, 0)]
    push, pop = heapq.heappush, heapq.heappop
    stays = [laps.valid(rel) for rel in kgen]
    enough = math.inf
    """Past a wait forever at a settled key node of cost w, the states left cost at least w/min(1, λ):
    every lasso through one of them (its knot, or a loop's walk from the start) costs w or more,
    so the search stops there (their distances stay upper bounds of at least that much)."""
    while heap:
        d, i, s = pop(heap)
        if d > reached[i][s]:
            continue
        if d >= enough:
            break
        if stays[i] >> s & 1 and enough == math.inf:
            enough = d / min(1.0, lam)
        budget.settle()
        for (j, c, _, kind), succ in zip(moves.out(i), moves.successors(i)):
            nd, row, targets = d + c, reached[j], succ[s]
            budget.relaxed += len(targets)
            for t in targets:
                if nd < row[t]:
                    row[t] = nd
                    pred0[(j, t)] = (i, s, kind)
                    push(heap, (nd, j, t))
    d0 = np.array(reached).reshape(K, size)

    # prefixes to corridor nodes, after leaving a key node w: pre[w, s0], then the corridor
    src_rows = np.array(g.sources, dtype=np.int64)
    after = [[math.inf] * size for _ in range(K)]
    for i, row in enumerate(reached):
        into = after[i]
        for s, d in enumerate(row):
            if d < math.inf:
                for t in ksucc[i][s]:
                    if d < into[t]:
                        into[t] = d
    pre = np.array(after).reshape(K, size)
    corr, layers = g.corridor, p + 1
    best, found = math.inf, None
    d0n = np.zeros((layers, size, 0))
    if len(src_rows) and len(corr):
        d0n = np.full((layers, size, len(corr)), np.inf)
        """d0n[L, t, x]: the cheapest prefix to corridor node x, in layer L after its last key node
        (so with L corridor nodes before x and state power[L] of t at x)."""
        for where, touching in g.regions:
            check("plan")
            for layer in range(layers):
                dc = np.stack([g.to(k, layer)[where] for k in touching])
                d0n[layer][:, where] = np.min(pre[touching][:, :, None] + dc[:, None, :], axis=0)
        wait = laps.valid(E)
        for layer in range(layers):
            for t in range(size):
                if any(wait >> u & 1 for u in psucc[min(layer, p)][t]) and np.isfinite(d0n[layer, t]).any():
                    x = int(np.argmin(d0n[layer, t]))
                    if _below(float(d0n[layer, t, x]), best):
                        best, found = float(d0n[layer, t, x]), ("wait", int(corr[x]), t, layer)

    for i, row in enumerate(reached):
        stay = stays[i]
        for s0, d in enumerate(row):
            if stay >> s0 & 1 and _below(d, best):
                best, found = d, ("stay", i, s0)
    floor = 0.0 if usable else min(1.0, lam) * _floor(ts, laps, dead, g, d0, d0n)
    """No lasso costs less: it reads each letter that every accepted word reads."""
    knots = _knots(g, d0n, pre, lam, p) if _below(floor, best) else [[] for _ in range(K)]
    built = time.perf_counter()

    # 2. the loop searches, one per root (none when a wait costs no more than the floor)
    if _below(floor, best):
        msucc = [moves.successors(i) for i in range(K)]
        looped = _loops(laps, moves.every(), msucc, kthrough, psucc, knots, d0, start, lam, floor, best, budget)
        if looped is not None:
            best, found = looped
    if found is None:
        return None
    parts = _Parts(g, d0, pred0, pre, d0n, lam, ksucc, shortcuts)
    prefix, loop, taken = parts.assemble(found)
    return CheapestRun(prefix=prefix, loop=loop, cost=best, settled=budget.settled, relaxed=budget.relaxed,
               build_ms=(built - clock) * 1e3, taken=tuple(taken))


class _Missing:
    """A lower bound on the rest of a loop from the marks it has still to collect: a loop
    whose relation so far is e closes only when ``marks(e ; rest)`` holds all relevant marks of
    some accepting component C, so the rest visits a *collector* (a key node whose moves collect
    the mark) of each mark M of C missing from ``marks(e)``, in some order m1 … mk, from q back to
    the root r: at least λ·(d(q, m1) + d(m1, m2) + … + d(mk, r)), the distance between two marks
    being that of their nearest collectors. With the Held–Karp penalties π of C's marks
    (:func:`~planner.planning.tour_bound.penalties`, for the tour through all of them) added to every
    leg's ends, that order gains 2·Σπ over the missing marks and is one of the shapes "q joined
    to one mark, a spanning tree over the missing marks, one mark joined to r", so the rest costs
    at least min_m (d(q, m) + π_m) + the cheapest such tree + min_m (d(m, r) + π_m) − 2·Σπ,
    whatever π (π = 0: the plain spanning-tree bound). The smallest over the components; 0 when
    a component has no relevant marks. This is what makes a patrol of 30 rooms a search of
    thousands of states, not Held–Karp's 30·2^30.

    >>> from planner.ltl.parser import parse
    >>> laps = Laps(parse("G F a & G F b"))
    >>> a, b = laps.step(laps.letter({"a"})), laps.step(laps.letter({"b"}))
    >>> sym = csr(3, np.array([0, 1, 1, 2]), np.array([1, 0, 2, 1]), np.array([1.0, 1.0, 2.0, 2.0]))
    >>> bound = _Missing(laps, [(0, 0), (1, a), (2, b)], sym, 1.0).rooted(0)
    >>> bound(0, 0), bound(2, laps.then(a, b)), bound(1, a)
    (4.0, 0.0, 5.0)
    """

    def __init__(self, laps: Laps, collectors: list[tuple[int, int]], sym, lam: float) -> None:
        needs = sorted({laps.required[s] for s in range(laps.num_states) if laps.required[s] >= 0})
        self.needs = [] if 0 in needs else needs
        self.laps = laps
        self.bits = sorted({1 << b for need in self.needs for b in range(need.bit_length()) if need >> b & 1})
        self.to = np.full((len(self.bits), sym.shape[0]), np.inf)
        """Per mark: λ·the distance from its nearest collector to every key node."""
        self.between = np.full((len(self.bits), len(self.bits)), np.inf)
        """Per two marks: λ·the distance between their nearest collectors."""
        marks = [(i, laps.marks(rel)) for i, rel in collectors]
        keys = [sorted({i for i, got in marks if got & bit}) for bit in self.bits]
        for row, of_mark in enumerate(keys):
            if of_mark:
                self.to[row] = lam * dijkstra(sym, indices=of_mark, min_only=True)
        for column, of_mark in enumerate(keys):
            if of_mark:
                self.between[:, column] = self.to[:, of_mark].min(axis=1)
        self.pi: dict[int, np.ndarray] = {}
        """Per component's marks: the Held–Karp penalties of their tour, one per row of ``bits``."""
        for need in self.needs:
            rows = self._rows(need)
            self.pi[need] = np.zeros(len(self.bits))
            self.pi[need][rows] = penalties(self.between[np.ix_(rows, rows)])
        self.parts: dict[tuple[int, int], tuple[np.ndarray, float]] = {}

    def _rows(self, marks: int) -> list[int]:
        return [row for row, bit in enumerate(self.bits) if marks & bit]

    def rooted(self, r: int):
        """The bound for loops through root ``r``, as a function of (key node, relation so far)."""
        by_relation: dict[int, list[float]] = {}
        laps, needs = self.laps, self.needs
        zero = [0.0] * self.to.shape[1]

        def bound(q: int, e: int) -> float:
            found = by_relation.get(e)
            if found is None:
                found = by_relation[e] = self._per_key(r, laps.marks(e)) if needs else zero
            return found[q]

        return bound

    def _per_key(self, r: int, got: int) -> list[float]:
        """The bound at every key node for a loop through ``r`` that has collected ``got``."""
        best = np.full(self.to.shape[1], np.inf)
        for need in self.needs:
            missing = need & ~got
            if not missing:
                return [0.0] * len(best)
            near, rest = self.part(need, missing)
            best = np.minimum(best, near + (rest + near[r]))
        return best.tolist()

    def part(self, need: int, missing: int) -> tuple[np.ndarray, float]:
        """For the marks ``missing`` of the component that needs ``need``: min_m λ·d(q, m) + π_m
        at every key node q, and the cheapest spanning tree of the raised distances − 2·Σπ."""
        found = self.parts.get((need, missing))
        if found is None:
            rows = self._rows(missing)
            pi = self.pi[need][rows]
            near = (self.to[rows] + pi[:, None]).min(axis=0)
            tree = spanning_tree(self.between[np.ix_(rows, rows)] + pi[:, None] + pi[None, :])[0]
            found = self.parts[(need, missing)] = near, tree - 2.0 * float(pi.sum())
        return found


def _loops(laps: Laps, moves: list, msucc: list, kthrough: list, psucc: list, knots: list, d0: np.ndarray,
           start: int, lam: float, floor: float, best: float, budget: _Budget) -> tuple[float, tuple] | None:
    """The loop searches of :func:`cheapest_run` (step 2 of the module's docstring), one per
    root, each cut off at ``best``: the cheaper lasso found, or ``None``."""
    K, size = len(moves), laps.num_states
    found = None

    def lower(i: int) -> float:
        return max(min(1.0, lam) * float(d0[i].min()), floor)

    collectors = [(i, rel) for i in range(K) for _, _, rel, _ in moves[i]]
    roots = [i for i in _roots(laps, collectors) if math.isfinite(d0[i].min())]
    roots.sort(key=lambda i: (lower(i), i))
    steps = [[(j, lam * c, rel, kind) for j, c, rel, kind in out] for out in moves]
    jumps = [[(s0, float(d0[i, s0])) for s0 in range(size) if math.isfinite(d0[i, s0])] for i in range(K)]
    then, valid, push, pop = laps.then, laps.valid, heapq.heappush, heapq.heappop
    sym = _symmetric(K, moves)
    away = min(1.0, lam) * dijkstra(sym, indices=start)
    missing = _Missing(laps, collectors, sym, lam)
    searched = [False] * K
    """Roots searched already: no lasso through one of them beats the best cost any more, so the
    later searches do not enter them."""
    for r in roots:
        if not _below(lower(r), best):
            break
        home = (lam * dijkstra(sym, indices=r)).tolist()
        ahead = np.maximum(away, home).tolist()
        bound = missing.rooted(r)
        dist: dict[tuple, float] = {(r, 0): 0.0}
        pred: dict[tuple, tuple] = {}
        heap2: list = [(max(ahead[r], bound(r, 0)), 0, 0.0, (r, 0))]
        count = 1
        closing = None
        limit = _limit(best)
        while heap2:
            f, _, d, state = pop(heap2)
            if f >= limit:
                break
            if d > dist[state]:
                continue
            budget.settle()
            if len(state) == 2:
                i, e = state
                out = [((j, then(e, rel)), d + c, kind, -1) for j, c, rel, kind in steps[i]]
                out += [((i, e, s0), d + c, MOVE, -1) for s0, c in jumps[i]]
                for z, a, b, t, c, lz in knots[i]:
                    e2 = then(e, kthrough[i][a])
                    closes = valid(e2) if z == r else 0
                    nd = d + c
                    for u in psucc[b][t]:
                        if closes >> u & 1 and nd < limit:
                            best, closing, limit = nd, (state, (z, e2, u), KNOT, (t, a, b, lz)), _limit(nd)
                        out.append(((z, e2, u), nd, KNOT, (t, a, b, lz)))
            else:
                i, e, s = state
                out = []
                for (j, c, rel, kind), succ in zip(steps[i], msucc[i]):
                    e2 = then(e, rel)
                    closes = valid(e2) if j == r else 0
                    for t in succ[s]:
                        nd = d + c
                        if closes >> t & 1 and nd < limit:
                            best, closing, limit = nd, (state, (j, e2, t), kind, -1), _limit(nd)
                        out.append(((j, e2, t), nd, kind, -1))
            budget.relaxed += len(out)
            for nxt, nd, kind, s0 in out:
                if nd < dist.get(nxt, math.inf) and not searched[nxt[0]]:
                    f = nd + max((ahead if len(nxt) == 2 else home)[nxt[0]], bound(nxt[0], nxt[1]))
                    if f < limit:  # past the best cost found: never popped before the search stops
                        dist[nxt] = nd
                        pred[nxt] = (state, kind, s0)
                        count += 1
                        push(heap2, (f, count, nd, nxt))
        if closing is not None:
            found = ("loop", r, closing, pred)
        searched[r] = True
    return None if found is None else (best, found)


FLOOR_LETTERS = 64
"""Past this many distinct labels the floor is not looked for (one emptiness check per label,
each over every label)."""


def _floor(ts: TransitionSystem, laps: Laps, dead: list[bool], g: _Keys, d0: np.ndarray,
           d0n: np.ndarray) -> float:
    """A lower bound on the cost of every walk from the start that an accepted lasso begins
    with, up to its first node of a *necessary* letter (one without which the automaton accepts
    no word of the roadmap's letters; ``c`` of ``F c & G (a -> X !a)``): the cheapest prefix to
    a node of that letter, the largest over the necessary letters. A lasso u·v^ω reads such a
    node in u or on the first lap of v, so it costs at least min(1, λ) times this; when a wait
    costs no more, no loop search is needed."""
    of_label = {label: laps.letter(label) for label in dict.fromkeys(ts.labels)}
    letters: dict[int, list[int]] = {}
    for q, label in enumerate(ts.labels):
        if not dead[q]:
            letters.setdefault(of_label[label], []).append(q)
    if len(letters) > FLOOR_LETTERS:
        return 0.0
    prefix = np.full(ts.num_states, np.inf)
    """The cheapest prefix to every node: to a key node, or to a corridor node in any layer."""
    prefix[g.keys] = d0.min(axis=1)
    if d0n.shape[2]:
        prefix[g.corridor] = d0n.min(axis=(0, 1))
    floor = 0.0
    for letter, nodes in letters.items():
        if not laps.accepts_over(x for x in letters if x != letter):
            floor = max(floor, float(prefix[nodes].min()))
    return floor


def _knots(g: _Keys, d0n: np.ndarray, pre: np.ndarray, lam: float, p: int) -> list[list[tuple]]:
    """Per key y: (z, a, b, t, cost, lz) of each knot on a corridor walk y → z: it reads y's
    label and power[a], and its state at z follows power[b] from t (the state after the label
    of the prefix's last key node); lz is the layer of the walk from z at the knot. Of the knots
    with one (z, a, b, t) only the cheapest."""
    knots: list[list[tuple]] = [[] for _ in g.keys]
    if not d0n.shape[2]:
        return knots
    layers = p + 1
    for where, touching in g.regions:
        dc = np.stack([np.stack([g.to(k, layer)[where] for k in touching]) for layer in range(layers)])
        cheapest: list[dict[tuple[int, int, int, int], tuple[float, int]]] = [{} for _ in touching]
        for lz in range(layers):
            loops = _by_class(dc, lz, p)  # the walks from y by the corridor letters of y → z
            prefixes = _by_class(d0n[:, :, where], lz, p)  # the prefixes by those of the run to z
            for st, prefix in prefixes.items():
                back = lam * dc[lz][:, None, :] + prefix[None, :, :]  # (keys z, states t, corridor nodes)
                for rel, walk in loops.items():
                    for a in range(len(touching)):
                        check("plan")
                        low = (lam * walk[a][None, None, :] + back).min(axis=2)
                        for b, t in zip(*np.nonzero(np.isfinite(low))):
                            key, c = (touching[b], rel, st, int(t)), float(low[b, t])
                            if c < cheapest[a].get(key, (math.inf,))[0]:
                                cheapest[a][key] = (c, lz)
        for y, entries in zip(touching, cheapest):
            knots[y] += [(*key, c, lz) for key, (c, lz) in sorted(entries.items())]
    return knots


def _by_class(rows: np.ndarray, lz: int, p: int) -> dict[int, np.ndarray]:
    """``rows`` (one array per layer L) merged by min(L + lz + 1, p), the corridor letters a
    walk in layer L at a knot reads up to a key whose walk is in layer lz there: per count, the
    elementwise minimum over its layers."""
    merged: dict[int, np.ndarray] = {}
    for layer, row in enumerate(rows):
        count = min(layer + lz + 1, p)
        merged[count] = np.minimum(merged[count], row) if count in merged else row
    return merged


def _symmetric(n: int, moves: list[list[tuple[int, float, int, int]]]):
    """The key-node graph with every move also reversed, cheapest of parallel moves: its
    distances are lower bounds of the search's in both directions (shortcuts are one-way)."""
    cheapest: dict[tuple[int, int], float] = {}
    for i, out in enumerate(moves):
        for j, c, _, _ in out:
            if i != j:
                for key in ((i, j), (j, i)):
                    if c < cheapest.get(key, math.inf):
                        cheapest[key] = c
    pairs = np.array(sorted(cheapest), dtype=np.int64).reshape(-1, 2)
    costs = np.array([cheapest[(int(a), int(b))] for a, b in pairs], dtype=float)
    return csr(n, pairs[:, 0], pairs[:, 1], costs)


@dataclass
class _Parts:
    """What the searches leave behind, to read the lasso's TS nodes back."""

    g: _Keys
    d0: np.ndarray
    pred0: dict
    pre: np.ndarray
    d0n: np.ndarray
    lam: float
    ksucc: list
    shortcuts: Sequence[Shortcut]

    def move(self, a: int, b: int, kind: int) -> list[int]:
        """The TS nodes of a move from key a to key b, without b's."""
        if kind >= 0:
            return list(self.shortcuts[kind].walk[:-1])
        return self.g.path(a, self.g.keys[b], CORRIDOR - kind)[:-1] if kind <= CORRIDOR else [self.g.keys[a]]

    def to_key(self, i: int, s: int) -> tuple[list[int], list[tuple[int, bool, int]]]:
        """The prefix to key i with state s, without i, and the shortcuts it takes."""
        chain = [(i, s, MOVE)]
        while chain[-1][:2] in self.pred0:
            chain.append(self.pred0[chain[-1][:2]])
        chain.reverse()
        nodes: list[int] = []
        taken: list[tuple[int, bool, int]] = []
        for (a, _, kind), (b, _, _) in zip(chain, chain[1:]):
            if kind >= 0:
                taken.append((kind, False, len(nodes)))
            nodes += self.move(a, b, kind)
        return nodes, taken

    def to_corridor(self, x: int, t: int, layer: int) -> tuple[list[int], list[tuple[int, bool, int]]]:
        """The prefix to corridor node x (a TS node) arriving in ``layer``, with state t after
        its last key node's label, without x."""
        g = self.g
        at = layer * g.n + x
        w = min(g.sources, key=lambda k: (self.pre[k, t] + g.dist[g.row[k], at], k))
        s = min((s for s in range(self.d0.shape[1]) if t in self.ksucc[w][s]), key=lambda s: (self.d0[w, s], s))
        nodes, taken = self.to_key(w, s)
        return nodes + g.path(w, x, layer)[:-1], taken

    def knot(self, y: int, z: int, t: int, rel: int, st: int, lz: int) -> tuple[int, int, int]:
        """The corridor node x where the prefix (state t) joins a walk y → z, the walk from z in
        layer lz at x, the walk y → z through ``rel`` corridor letters and the run from the
        prefix to z through ``st`` (as capped by the corridor relation's index): x and the
        layers of the walk from y and of the prefix at x."""
        g, p = self.g, self.g.layers - 1
        best = math.inf, 0, 0, 0
        for ly in range(g.layers):
            for lw in range(g.layers):
                if min(ly + lz + 1, p) == rel and min(lw + lz + 1, p) == st:
                    cost = self.lam * (g.to(y, ly) + g.to(z, lz)) + self.d0n[lw, t]
                    x = int(np.argmin(cost))
                    best = min(best, (float(cost[x]), x, ly, lw))
        _, x, ly, lw = best
        return int(g.corridor[x]), ly, lw

    def assemble(self, found: tuple) -> tuple[list[int], list[int], list[tuple[int, bool, int]]]:
        if found[0] == "stay":
            _, i, s0 = found
            prefix, taken = self.to_key(i, s0)
            return prefix, [self.g.keys[i]], taken
        if found[0] == "wait":
            _, x, t, layer = found
            prefix, taken = self.to_corridor(x, t, layer)
            return prefix, [x], taken
        _, r, (last, target, kind, s0), pred = found
        edges = [(last, target, kind, s0)]
        state = last
        while state in pred:
            p, k, s = pred[state]
            edges.append((p, state, k, s))
            state = p
        edges.reverse()
        first: list[int] = []  # the loop from the root to the knot
        second: list[int] = []  # the loop from the knot back to the root
        in_first: list[tuple[int, int]] = []
        in_second: list[tuple[int, int]] = []
        prefix: list[int] = []
        taken: list[tuple[int, bool, int]] = []
        for a, b, kind, at in edges:
            if len(a) == 3:
                if kind >= 0:
                    in_second.append((kind, len(second)))
                second += self.move(a[0], b[0], kind)
            elif len(b) == 2:
                if kind >= 0:
                    in_first.append((kind, len(first)))
                first += self.move(a[0], b[0], kind)
            elif kind == MOVE:
                prefix, taken = self.to_key(b[0], b[2])
            else:
                y, z, (t, rel, st, lz) = a[0], b[0], at
                x, ly, lw = self.knot(y, z, t, rel, st, lz)
                first += self.g.path(y, x, ly)[:-1]
                second += self.g.path(z, x, lz)[::-1][:-1]
                prefix, taken = self.to_corridor(x, t, lw)
        taken += [(k, True, at) for k, at in in_second] + [(k, True, len(second) + at) for k, at in in_first]
        return prefix, second + first, taken
