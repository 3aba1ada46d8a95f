"""A plan: the robot's run as a lasso, prefix then suffix forever (docs/design/contracts.md ``plan``), and the
search for the cheapest one (report §"LTL Path Planning", docs/design/algorithms.md §3).

:func:`optimal_plan` translates the formula, builds the product (:mod:`planner.planning.product`) and
runs :func:`cheapest_lasso` on it, a function of a plain weighted graph; :func:`plan_from_lasso`
turns the lasso back into roadmap nodes. When no run exists, :func:`explain_no_plan` says why.

>>> p = Plan(formula="q0 & F q1", start="q0", prefix=["q0"], suffix=["q1"],
...          cost=Cost(prefix=1.0, suffix=0.0, suffix_weight=1.0, total=1.0))
>>> p.run(loops=2)
['q0', 'q1', 'q1']
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import ClassVar, Literal, Sequence

import numpy as np
from pydantic import Field
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components, dijkstra

from planner.budget import BudgetError, check
from planner.errors import NoPlanError, PlannerError
from planner.planning.exact import cheapest_run
from planner.io.fileformat import FileModel, Part
from planner.planning.laps import Laps
from planner.ltl.formula import And, Formula, conjuncts
from planner.ltl.parser import parse
from planner.ltl.semantics import holds
from planner.planning.paths import TIE, csr, path_tree, tied, walk_back
from planner.planning.product import Product, automaton_for, build_product, formula_for
from planner.roadmap import Roadmap
from planner.planning.ts import TransitionSystem


class Cost(Part):
    """cost(prefix) + λ·cost(suffix) (docs/design/algorithms.md §3)."""

    prefix: float
    suffix: float
    suffix_weight: float = 1.0
    total: float


class Size(Part):
    states: int
    edges: int


class SketchReport(Part):
    """What the plan did with one sketch (docs/design/algorithms.md §6)."""

    index: int
    status: Literal["followed", "adjusted", "unused"]
    samples: list[tuple[float, float]] = Field(default_factory=list)
    bmp: list[str] = Field(default_factory=list)
    used: list[str] = Field(default_factory=list)
    cwpd_drawn: float = 0.0
    cwpd_used: float = 0.0
    reason: str = ""


class Plan(FileModel):
    """The optimal lasso run; ``prefix`` may be empty when the run loops from the start."""

    FORMAT: ClassVar[str] = "eltlvis-plan"
    ERROR: ClassVar[type[PlannerError]] = PlannerError
    WHAT: ClassVar[str] = "plan"

    format: Literal["eltlvis-plan"] = "eltlvis-plan"
    version: int = 1
    formula: str
    start: str
    prefix: list[str]
    suffix: list[str] = Field(min_length=1)
    cost: Cost
    automaton: Size | None = None
    product: Size | None = None
    sketches: list[SketchReport] = Field(default_factory=list)
    timing_ms: dict[str, float] = Field(default_factory=dict)

    def run(self, loops: int = 1) -> list[str]:
        """The run's first nodes: the prefix, then the suffix ``loops`` times."""
        return list(self.prefix) + list(self.suffix) * loops


@dataclass(frozen=True)
class Lasso:
    """A cheapest lasso of a product graph: ``path`` from an initial state to the knot (both
    included), then ``loop`` from the knot round the cycle (the closing edge returns to
    ``loop[0]``, which is ``path[-1]``); ``cost`` = cost(path) + λ·cost(loop)."""

    path: tuple[int, ...]
    loop: tuple[int, ...]
    cost: float


def cheapest_lasso(
    graph: csr_matrix,
    init: np.ndarray,
    accepting: np.ndarray,
    *,
    suffix_weight: float = 1.0,
    objective: Literal["run", "classic"] = "run",
) -> Lasso | None:
    """The cheapest accepting lasso of a weighted graph, or ``None`` when there is none (docs/design/algorithms.md §3).

    ``graph`` is an N×N sparse matrix of non-negative edge costs (explicit zeros are edges),
    ``init`` the initial states, ``accepting`` an (N,) bool array. ``objective="run"``: the
    minimum over states x on a cycle through an accepting state of
    dist(init, x) + λ·(cheapest cycle through x and an accepting state). ``"classic"`` (Smith et
    al.): the knot must be the accepting state itself.

    One multi-source Dijkstra from ``init``; then, for each accepting state f in a strongly
    connected component with a cycle, in increasing order of a lower bound on the best lasso
    through f, one forward (and for "run" one backward) Dijkstra inside f's component, cut off
    at the best cost found so far; the loop stops when the next lower bound reaches that cost.
    The bound uses d⁺(f), the cheapest non-empty path from f to any accepting state (one more
    backward Dijkstra from all of them): every cycle through f costs at least d⁺(f).

    >>> g = csr(3, np.array([0, 1, 2, 2]), np.array([1, 2, 1, 2]), np.array([5.0, 1.0, 1.0, 4.0]))
    >>> cheapest_lasso(g, np.array([0]), np.array([False, True, False]))
    Lasso(path=(0, 1), loop=(1, 2), cost=7.0)
    >>> cheapest_lasso(g, np.array([0]), np.array([False, False, True]), objective="classic").cost
    8.0
    """
    lam = float(suffix_weight)
    n = graph.shape[0]
    if n == 0 or len(init) == 0:
        return None
    src = np.repeat(np.arange(n), np.diff(graph.indptr))
    dst = graph.indices.astype(np.int64)
    w = graph.data.astype(float)
    d0 = dijkstra(graph, indices=np.asarray(init), min_only=True)
    num_comp, comp = connected_components(graph, directed=True, connection="strong")
    cyclic = np.bincount(comp, minlength=num_comp) > 1
    cyclic[comp[src[src == dst]]] = True
    cand = np.flatnonzero(np.asarray(accepting) & np.isfinite(d0) & cyclic[comp])
    if not len(cand):
        return None
    reverse = csr(n, dst, src, w)
    to_accepting = dijkstra(reverse, indices=cand, min_only=True)
    plus = np.full(n, np.inf)
    np.minimum.at(plus, src, w + to_accepting[dst])
    plus = plus[cand]
    if objective == "classic":
        bound = d0[cand] + lam * plus
    elif lam >= 1.0:
        bound = np.maximum(d0[cand] + (lam - 1.0) * plus, lam * plus)
    else:
        bound = lam * np.maximum(d0[cand], plus)
    by_comp = np.argsort(comp, kind="stable")
    node_ptr = np.searchsorted(comp[by_comp], np.arange(num_comp + 1))
    inside = np.flatnonzero(comp[src] == comp[dst])
    inside = inside[np.argsort(comp[src[inside]], kind="stable")]
    edge_ptr = np.searchsorted(comp[src[inside]], np.arange(num_comp + 1))
    best, found = np.inf, None
    parts: dict[int, tuple] = {}
    for k in np.lexsort((cand, bound)):
        check("plan")
        if np.isfinite(best) and bound[k] >= best - TIE * max(1.0, best):
            break
        f = int(cand[k])
        c = int(comp[f])
        if c not in parts:
            members = by_comp[node_ptr[c] : node_ptr[c + 1]]
            edges = inside[edge_ptr[c] : edge_ptr[c + 1]]
            a, b = np.searchsorted(members, src[edges]), np.searchsorted(members, dst[edges])
            m = len(members)
            parts[c] = (members, a, b, w[edges], csr(m, a, b, w[edges]), csr(m, b, a, w[edges]))
        members, a, b, wc, sub, sub_reverse = parts[c]
        local = int(np.searchsorted(members, f))
        floor = d0[f] if objective == "classic" else d0[members].min()
        limit = max(0.0, (best - floor) / lam * (1 + TIE) + TIE) if np.isfinite(best) else np.inf
        fwd = dijkstra(sub, indices=local, limit=limit)
        row = slice(sub_reverse.indptr[local], sub_reverse.indptr[local + 1])
        cycle = float((fwd[sub_reverse.indices[row]] + sub_reverse.data[row]).min())
        if objective == "classic":
            knot, value, bwd = local, d0[f] + lam * cycle, None
        else:
            bwd = dijkstra(sub_reverse, indices=local, limit=limit)
            values = d0[members] + lam * (fwd + bwd)
            values[local] = d0[f] + lam * cycle
            knot = int(np.flatnonzero(tied(values, float(values.min())))[0])
            value = float(values[knot])
        if value < best - TIE * max(1.0, abs(value)):
            best, found = value, (c, local, knot, fwd, bwd)
    if found is None:
        return None
    c, local, knot, fwd, bwd = found
    members, a, b, wc, sub, sub_reverse = parts[c]
    m = len(members)
    ahead = path_tree(m, a, b, wc, fwd, [local])
    if knot == local:
        into = b == local
        around = fwd[a[into]] + wc[into]
        closing = int(a[into][tied(around, float(around.min()))].min())
        loop = walk_back(ahead, closing)
    else:
        back = path_tree(m, b, a, wc, bwd, [local])
        loop = walk_back(back, knot)[::-1] + walk_back(ahead, knot)[1:-1]
    loop_states = tuple(int(members[i]) for i in loop)
    path = tuple(walk_back(path_tree(n, src, dst, w, d0, init), loop_states[0]))
    return Lasso(path=path, loop=loop_states, cost=float(best))


def _canonical(prefix: list[str], suffix: list[str]) -> tuple[list[str], list[str]]:
    """The shortest lasso of the same run: the loop's smallest period, the prefix's tail folded in.

    >>> _canonical(["a", "b", "c"], ["d", "c", "d", "c"])
    (['a', 'b'], ['c', 'd'])
    """
    n = len(suffix)
    period = next(p for p in range(1, n + 1) if n % p == 0 and suffix == suffix[:p] * (n // p))
    prefix, suffix = list(prefix), suffix[:period]
    while prefix and prefix[-1] == suffix[-1]:
        suffix = [prefix.pop()] + suffix[:-1]
    return prefix, suffix


def _without_waits(prefix: list[str], suffix: list[str]) -> tuple[list[str], list[str]]:
    """The lasso with every wait (a node repeated at the next step) left out.

    >>> _without_waits(["a", "a", "b"], ["c", "c", "b", "b"])
    (['a'], ['b', 'c'])
    """
    prefix, suffix = _canonical(prefix, suffix)
    loop = [q for j, q in enumerate(suffix) if j == 0 or q != suffix[j - 1]]
    if len(loop) > 1 and loop[-1] == loop[0]:
        loop.pop()
    path = [q for i, q in enumerate(prefix) if i == 0 or q != prefix[i - 1]]
    if path and path[-1] == loop[0]:
        path.pop()
    return _canonical(path, loop)


def plan_from_lasso(
    product: Product,
    lasso: Lasso,
    *,
    formula: Formula,
    suffix_weight: float = 1.0,
    objective: Literal["run", "classic"] = "run",
    timing_ms: dict[str, float] | None = None,
) -> Plan:
    """The :class:`Plan` of a product lasso: node ids and its cost.

    The cost is recomputed on the roadmap walk (docs/design/algorithms.md §3). For
    ``objective="run"`` the lasso is reduced to the shortest one of the same run
    (:func:`_canonical`), and its waits are left out when the run without them still satisfies
    ``formula`` (waits cost nothing, so the search has no reason to avoid them); ``"classic"``
    keeps Smith et al.'s shape.
    """
    path_nodes = product.walk(lasso.path)
    loop_nodes = product.walk(lasso.loop)
    return plan_of_walk(
        product.ts, path_nodes[:-1], loop_nodes, formula=formula, suffix_weight=suffix_weight,
        shortest=objective == "run", timing_ms=timing_ms,
        automaton=Size(states=product.ba.num_states, edges=product.ba.num_edges),
        product=Size(states=product.num_states, edges=product.num_edges),
    )


def plan_of_walk(
    ts: TransitionSystem,
    prefix_nodes: Sequence[int],
    loop_nodes: Sequence[int],
    *,
    formula: Formula,
    suffix_weight: float,
    shortest: bool,
    automaton: Size,
    product: Size,
    timing_ms: dict[str, float] | None = None,
) -> Plan:
    """The :class:`Plan` of a robot lasso given as TS node indices, with its real cost.

    ``shortest``: reduce it to the shortest lasso of the same run (:func:`_canonical`) and leave
    its waits out when the run without them still satisfies ``formula`` (a wait costs nothing,
    so a search has no reason to avoid one); otherwise (the classic objective) keep its shape.
    ``automaton`` and ``product`` are the sizes the search reports."""
    prefix = [ts.ids[q] for q in prefix_nodes]
    suffix = [ts.ids[q] for q in loop_nodes]
    if shortest:
        prefix, suffix = _canonical(prefix, suffix)
        path, loop = _without_waits(prefix, suffix)
        if (path, loop) != (prefix, suffix) and holds(
            formula, [ts.labels[ts.index[q]] for q in path], [ts.labels[ts.index[q]] for q in loop]
        ):
            prefix, suffix = path, loop
    cost_prefix = ts.walk_cost(prefix + suffix[:1])
    cost_suffix = ts.walk_cost(suffix + suffix[:1])
    return Plan(
        formula=str(formula),
        start=ts.ids[ts.init],
        prefix=prefix,
        suffix=suffix,
        cost=Cost(
            prefix=cost_prefix,
            suffix=cost_suffix,
            suffix_weight=suffix_weight,
            total=cost_prefix + suffix_weight * cost_suffix,
        ),
        automaton=automaton,
        product=product,
        timing_ms=dict(timing_ms or {}),
    )


MAX_SUFFIX_WEIGHT = 1e6
"""The largest λ: λ times a run's cost stays finite (1e308 overflowed the search, which then
found no run where there are many)."""


def check_suffix_weight(suffix_weight: float) -> None:
    """A ``PlannerError`` unless ``suffix_weight`` (λ) is a number more than 0, at most
    :data:`MAX_SUFFIX_WEIGHT`."""
    if not (isinstance(suffix_weight, (int, float)) and 0 < suffix_weight <= MAX_SUFFIX_WEIGHT):
        raise PlannerError("suffix weight", repr(suffix_weight), f"must be a positive number of at most {MAX_SUFFIX_WEIGHT:g}")


def _check_options(suffix_weight: float, objective: str) -> None:
    check_suffix_weight(suffix_weight)
    if objective not in ("run", "classic"):
        raise PlannerError("objective", repr(objective), "must be 'run' or 'classic'")


def optimal_plan(
    roadmap: Roadmap,
    formula: str | Formula,
    *,
    start: str | None = None,
    suffix_weight: float = 1.0,
    objective: Literal["run", "classic"] = "run",
    max_states: int | None = None,
) -> Plan:
    """The cheapest run of ``roadmap`` from ``start`` that satisfies ``formula`` (docs/design/algorithms.md §3).

    ``objective="run"``: the exact minimum of c(prefix) + λ·c(suffix) over every robot lasso
    (:func:`planner.planning.exact.cheapest_run`, docs/design/exact-lasso.md); ``max_states`` bounds its
    settled search states. ``"classic"``: Smith et al.'s product objective (the knot at an
    accepting product state), for comparison. Raises :class:`~planner.errors.NoPlanError` with
    the reason when no run satisfies the formula, and the package's other errors on bad input
    (a formula that does not parse, an unknown start, a search over ``max_states``).

    >>> rm = Roadmap.model_validate({"nodes": [{"id": f"q{i}", "x": i, "y": 0} for i in range(3)],
    ...     "edges": [{"u": "q0", "v": "q1"}, {"u": "q1", "v": "q2"}]})
    >>> p = optimal_plan(rm, "q0 & G F q2 & G F q0")
    >>> p.prefix, p.suffix, p.cost.total
    ([], ['q0', 'q1', 'q2', 'q1'], 4.0)
    """
    _check_options(suffix_weight, objective)
    tree = parse(formula) if isinstance(formula, str) else formula
    ts = TransitionSystem.from_roadmap(roadmap, start)
    clock = time.perf_counter()
    if objective == "classic":
        ba = automaton_for(ts, tree)
        translated = time.perf_counter()
        product = build_product(ts, ba)
        built = time.perf_counter()
        lasso = cheapest_lasso(
            product.graph(), product.init, product.accepting, suffix_weight=suffix_weight, objective=objective
        )
        if lasso is None:
            raise NoPlanError(explain_no_plan(ts, tree))
        searched = time.perf_counter()
        timing = {
            "translate": (translated - clock) * 1e3,
            "product": (built - translated) * 1e3,
            "search": (searched - built) * 1e3,
        }
        return plan_from_lasso(
            product, lasso, formula=tree, suffix_weight=suffix_weight, objective=objective, timing_ms=timing
        )
    laps = Laps(formula_for(ts, tree), ts.labels)
    translated = time.perf_counter()
    run = cheapest_run(ts, laps, suffix_weight=suffix_weight, max_states=max_states)
    if run is None:
        raise NoPlanError(explain_no_plan(ts, tree))
    searched = time.perf_counter()
    timing = {
        "translate": (translated - clock) * 1e3,
        "product": run.build_ms,
        "search": (searched - translated) * 1e3 - run.build_ms,
    }
    return plan_of_walk(
        ts, run.prefix, run.loop, formula=tree, suffix_weight=suffix_weight, shortest=True, timing_ms=timing,
        automaton=Size(states=laps.num_states, edges=len(laps.edges)),
        product=Size(states=run.settled, edges=run.relaxed),
    )


# --- Why there is no plan -------------------------------------------------------------------

MAX_PAIRS_CONJUNCTS = 10
"""Above this many top-level conjuncts, pairs are not tried one by one."""


def _has_run(ts: TransitionSystem, formula: Formula) -> bool:
    """Whether some run of ``ts`` from its start satisfies ``formula``."""
    return cheapest_run(ts, Laps(formula_for(ts, formula), ts.labels)) is not None


def _language_empty(formula: Formula) -> bool:
    """Whether no word at all satisfies ``formula``: its pruned automaton has no state. An
    automaton past its size budget is not known to be empty (the explanation goes on with the
    conjuncts; a deadline or a cancel stops it at the next check)."""
    try:
        return Laps(formula).num_states == 0
    except BudgetError:
        return False


def _positive_props(formula: Formula) -> set[str]:
    """Propositions that occur under an even number of negations (ones the run may need to meet)."""
    out: set[str] = set()
    todo = [(formula, True)]
    while todo:
        f, positive = todo.pop()
        if f.op == "ap":
            if positive:
                out.add(f.name)
        elif f.op == "!":
            todo.append((f.args[0], not positive))
        elif f.op == "->":
            todo += [(f.args[0], not positive), (f.args[1], positive)]
        elif f.op == "<->":
            todo += [(a, p) for a in f.args for p in (True, False)]
        else:
            todo += [(a, positive) for a in f.args]
    return out


def _next_goals(formula: Formula) -> list[tuple[Formula, int, str]]:
    """``X…X p`` parts of the formula reached through ``&``, ``|`` and ``->`` only: (part, steps, p)."""
    out, todo = [], [formula]
    while todo:
        f = todo.pop()
        if f.op in ("&", "|"):
            todo.extend(f.args)
        elif f.op == "->":
            todo.append(f.args[1])
        elif f.op == "X":
            steps, inner = 0, f
            while inner.op == "X":
                steps, inner = steps + 1, inner.args[0]
            if inner.op == "ap":
                out.append((f, steps, inner.name))
    return out


def _within(ts: TransitionSystem, steps: int) -> set[int]:
    """TS nodes the robot can be at after exactly ``steps`` steps (waiting allowed): a breadth-first search."""
    seen, frontier = {ts.init}, [ts.init]
    for _ in range(steps):
        fresh = [int(j) for i in frontier for j in ts.neighbors(i) if int(j) not in seen]
        frontier = list(dict.fromkeys(fresh))
        seen.update(frontier)
        if not frontier:
            break
    return seen


GERUNDS = {"visit": "visiting", "reach": "reaching", "stay": "staying", "avoid": "avoiding",
           "be": "being", "start": "starting", "satisfy": "satisfying"}


def _while(f: Formula) -> str:
    """:func:`_describe` after "while": its first verb as a gerund ("always avoiding q2")."""
    words = _describe(f).split(" ")
    k = next(i for i, word in enumerate(words) if word in GERUNDS)
    words[k] = GERUNDS[words[k]]
    return " ".join(words)


def _describe(f: Formula) -> str:
    """A short English phrase for a common formula shape ("visit q1 infinitely often")."""

    def name(g: Formula) -> str:
        return g.name if g.op == "ap" else f"`{g}`"

    a = f.args[0] if f.args else None
    if f.op == "ap":
        return f"start in {f.name}"
    if f.op == "!" and a.op == "ap":
        return f"start outside {a.name}"
    if f.op == "G" and a.op == "F":
        return f"visit {name(a.args[0])} infinitely often"
    if f.op == "F" and a.op == "G":
        return f"stay in {name(a.args[0])} forever from some time on"
    if f.op == "G" and a.op == "!":
        return f"always avoid {name(a.args[0])}"
    if f.op == "G":
        return f"always stay in {name(a)}"
    if f.op == "F":
        return f"reach {name(a)}"
    if f.op == "X":
        return f"be in {name(a)} after one step"
    if f.op == "U" and a.op == "!":
        return f"avoid {name(a.args[0])} until reaching {name(f.args[1])}"
    if f.op == "U":
        return f"stay in {name(a)} until reaching {name(f.args[1])}"
    return f"satisfy `{f}`"


def _explain_part(ts: TransitionSystem, part: Formula) -> str:
    """Why one conjunct alone has no run from the start."""
    start = ts.ids[ts.init]
    if _language_empty(part):
        return f"`{part}` is unsatisfiable: no run of any robot satisfies it"
    reachable = set(ts.ids[i] for i in _within(ts, ts.num_states))
    for p in sorted(_positive_props(part)):
        holders = [ts.ids[i] for i, label in enumerate(ts.labels) if p in label]
        if not holders:
            return f"{p} is not on the roadmap (no node has the proposition {p})"
        if not reachable.intersection(holders):
            return f"{p} is not reachable from {start}"
    for sub, steps, p in _next_goals(part):
        near = _within(ts, steps)
        if not any(p in ts.labels[i] for i in near):
            where = "next to" if steps == 1 else f"within {steps} steps of"
            return f"`{sub}`: {p} is not {where} {start}"
    if part.op == "ap":
        return f"the run starts at {start}, where {part.name} does not hold"
    return f"no run from {start} can {_describe(part)}"


def explain_no_plan(ts: TransitionSystem, formula: Formula) -> str:
    """Why no run of ``ts`` from its start satisfies ``formula``, in words a user understands.

    Tried in order: the formula is unsatisfiable; one top-level conjunct alone has no run (a
    proposition nowhere or out of reach, ``X p`` with p too far, the start's label); two
    conjuncts conflict ("no run can visit q1 infinitely often while always avoiding q2");
    otherwise all of them together.
    """
    if _language_empty(formula):
        return "the formula is unsatisfiable: no run of any robot satisfies it"
    parts = conjuncts(formula)
    for part in parts:
        if not _has_run(ts, part):
            return _explain_part(ts, part)
    start = ts.ids[ts.init]
    if len(parts) <= MAX_PAIRS_CONJUNCTS:
        for i, a in enumerate(parts):
            for b in parts[i + 1 :]:
                if not _has_run(ts, And(a, b)):
                    return f"no run from {start} can {_describe(a)} while {_while(b)}"
    phrases = [_describe(p) for p in parts]
    return f"no run from {start} can {', '.join(phrases[:-1])} and {phrases[-1]} at once"
