"""LTL (NNF) → transition-based generalized Büchi automaton (TGBA), by symbolic expansion.

The construction is LTL2BA's (Gastin & Oddoux 2001): each state is a set of NNF obligations read
as their conjunction (the very weak alternating automaton's states, taken together, give the
generalized automaton's states directly). ``δ(ψ)`` expands one formula into *terms*
``(cube, next obligations, promises)``: what must hold now, what must hold from the next
position, and which eventualities (``U``, ``F``, ``M``) the term puts off. Acceptance set ``e``
holds the transitions that do not put ``e`` off (Couvreur 1999), so a run is accepting when no
eventuality is put off forever.

On-the-fly simplifications (LTL2BA §4, "transition implication" and "state merging"):
obligations made redundant by another obligation of the same state are dropped (see
:func:`_absorbs` for when that is safe), and a term is dropped when another term of the same
state reads a weaker cube, goes to fewer obligations and puts off fewer eventualities.

>>> from planner.ltl.formula import Finally, Prop
>>> t = build_tgba(Finally(Prop("a")), ("a",))
>>> len(t.states), t.num_sets, sorted((s, g, d, p) for s, g, d, p in t.edges)
(2, 1, [(0, ((0, 0),), 0, 1), (0, ((1, 0),), 1, 0), (1, ((0, 0),), 1, 0)])
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Iterable

from planner.buchi.automaton import Guard
from planner.buchi.cubes import literals as _literals, simplify_guard
from planner.buchi.implication import implies
from planner.buchi.rewrite import has_constant, support
from planner.budget import check
from planner.ltl.formula import FALSE, TRUE, Formula, operands

PRUNE_AT = 64
"""Partial products of a state's terms longer than this are pruned of dominated terms on the
way (a term dominated in part of the product stays dominated in all of it)."""

State = frozenset[Formula]
Term = tuple[int, int, State, int]
"""``(pos, neg, next obligations, promises)``; ``promises`` is a bit mask over eventualities."""


@dataclass(frozen=True)
class Tgba:
    """States ``0..len(states)-1`` (state 0 initial); edges ``(src, guard, dst, promises)``.

    An edge belongs to acceptance set ``e`` (``0 <= e < num_sets``) when bit ``e`` of its
    ``promises`` is clear; a run is accepting when it uses every set infinitely often.
    """

    aps: tuple[str, ...]
    states: tuple[State, ...]
    edges: tuple[tuple[int, Guard, int, int], ...]
    num_sets: int

    def successors(self) -> list[list[int]]:
        """For each state, the targets of its edges (with repeats), in edge order."""
        succ: list[list[int]] = [[] for _ in self.states]
        for src, _, dst, _ in self.edges:
            succ[src].append(dst)
        return succ


def build_tgba(formula: Formula, aps: tuple[str, ...], letters: frozenset[int] | None = None) -> Tgba:
    """The TGBA of an NNF ``formula`` over the propositions ``aps``; with ``letters`` (bit masks
    over ``aps``), over those letters only: a term whose cube no letter satisfies is dropped as
    it is made, so ``G F r1 & … & G F r20`` on a roadmap whose nodes carry one room each
    branches on 21 terms, not 2^20 (its runs on other letters are not kept).

    >>> from planner.ltl.parser import parse
    >>> f = parse("G F a & G F b & G F c")
    >>> len(build_tgba(f, ("a", "b", "c")).edges), len(build_tgba(f, ("a", "b", "c"), frozenset({0, 1, 2, 4})).edges)
    (8, 4)
    """
    return _Builder(aps, letters).run(formula)


@lru_cache(maxsize=65536)
def key(f: Formula) -> str:
    """A deterministic sort key for formulas (hash order changes between processes)."""
    return str(f)


@lru_cache(maxsize=65536)
def state_key(state: State) -> tuple[str, ...]:
    """A deterministic sort key for states."""
    return tuple(sorted(map(key, state)))


class _Builder:
    def __init__(self, aps: tuple[str, ...], letters: frozenset[int] | None) -> None:
        self.index = {ap: i for i, ap in enumerate(aps)}
        self.aps = aps
        self.letters = None if letters is None else tuple(sorted(letters))
        self.possible_memo: dict[tuple[int, int], bool] = {}
        self.eventualities: dict[Formula, int] = {}
        self.delta_memo: dict[Formula, tuple[Term, ...]] = {}
        self.state_memo: dict[frozenset[Formula], State | None] = {}

    def run(self, formula: Formula) -> Tgba:
        first = self.normalize(frozenset({formula}))
        if first is None:
            return Tgba(self.aps, (frozenset({FALSE}),), (), 0)
        ids = {first: 0}
        states = [first]
        edges = []
        todo = [first]
        while todo:
            check("automaton", len(states))
            check("transitions", len(edges))
            state = todo.pop()
            src = ids[state]
            for guard, dst_state, promises in self.expand(state):
                dst = ids.get(dst_state)
                if dst is None:
                    dst = ids[dst_state] = len(states)
                    states.append(dst_state)
                    todo.append(dst_state)
                edges.append((src, guard, dst, promises))
        return Tgba(self.aps, tuple(states), tuple(edges), len(self.eventualities))

    def expand(self, state: State) -> list[tuple[Guard, State, int]]:
        """The outgoing transitions of a state: non-dominated terms, cubes merged per target.

        When the obligations' terms share no proposition, obligation or eventuality, their
        product has no dominated term, the quadratic search for them is skipped and the terms
        keep the order of the product, already deterministic (so ``F p1 & … & F p10`` costs
        time linear in its edges); otherwise long partial products
        are pruned as they grow, the obligations with the most terms first (so a partial
        product meets each small factor once it is pruned)."""
        terms: tuple[Term, ...] = ((0, 0, frozenset(), 0),)
        used = (0, frozenset(), 0)
        disjoint = True
        by_name = sorted(state, key=key)
        for f in sorted(by_name, key=lambda f: -len(self.delta(f))):
            factor = self.delta(f)
            shared, used = _grown(used, factor)
            disjoint = disjoint and not shared
            terms = self.product(terms, factor)
            if not disjoint and len(terms) > PRUNE_AT:
                terms = tuple(_undominated(list(terms)))
        normalized = []
        for pos, neg, nxt, prom in terms:
            target = self.normalize(nxt)
            if target is not None:
                normalized.append((pos, neg, target, prom))
        kept = list(dict.fromkeys(normalized)) if disjoint else _undominated(normalized)
        grouped: dict[tuple[State, int], list[tuple[int, int]]] = {}
        for pos, neg, target, prom in kept:
            grouped.setdefault((target, prom), []).append((pos, neg))
        out = [
            (simplify_guard(cubes) if len(cubes) > 1 else (cubes[0],), target, prom)
            for (target, prom), cubes in grouped.items()
        ]
        if not disjoint:
            out.sort(key=lambda e: (e[0], state_key(e[1]), e[2]))
        return out

    def normalize(self, obligations: frozenset[Formula]) -> State | None:
        """Flatten conjunctions, drop ``true`` and entailed obligations; ``None`` if false."""
        hit = self.state_memo.get(obligations, obligations)
        if hit is not obligations:
            return hit
        flat: set[Formula] = set()
        todo = list(obligations)
        while todo:
            f = todo.pop()
            if f.op == "&":
                todo.extend(f.args)
            elif f != TRUE:
                flat.add(f)
        result: State | None
        if FALSE in flat or any(f.op == "!" and f.args[0] in flat for f in flat):
            result = None
        else:
            result = frozenset(_unabsorbed(flat))
        self.state_memo[obligations] = result
        return result

    def eventuality(self, f: Formula) -> int:
        bit = self.eventualities.get(f)
        if bit is None:
            bit = self.eventualities[f] = 1 << len(self.eventualities)
        return bit

    def delta(self, f: Formula) -> tuple[Term, ...]:
        """``δ(f)``: the terms of one obligation (LTL2BA's alternating automaton, Def. 2)."""
        hit = self.delta_memo.get(f)
        if hit is not None:
            return hit
        op = f.op
        if op == "true":
            terms: tuple[Term, ...] = ((0, 0, frozenset(), 0),)
        elif op == "false":
            terms = ()
        elif op == "ap":
            terms = ((1 << self.index[f.name], 0, frozenset(), 0),)
        elif op == "!":
            terms = ((0, 1 << self.index[f.args[0].name], frozenset(), 0),)
        elif op == "&":  # a chain of any length, without recursion, pruned as it grows
            terms = ((0, 0, frozenset(), 0),)
            used, disjoint = (0, frozenset(), 0), True
            for part in operands(f, "&"):
                factor = self.delta(part)
                shared, used = _grown(used, factor)
                disjoint = disjoint and not shared
                terms = self.product(terms, factor)
                # factors that share nothing leave no dominated term (see expand)
                terms = tuple(_ordered(terms) if disjoint else _undominated(list(terms)))
        elif op == "|":
            terms = tuple(t for part in operands(f, "|") for t in self.delta(part))
        elif op == "X":
            terms = ((0, 0, frozenset({f.args[0]}), 0),)
        elif op == "F":
            terms = self.delta(f.args[0]) + ((0, 0, frozenset({f}), self.eventuality(f)),)
        elif op == "G":
            terms = self.product(self.delta(f.args[0]), ((0, 0, frozenset({f}), 0),))
        else:
            a, b = self.delta(f.args[0]), self.delta(f.args[1])
            if op == "U":
                terms = b + self.product(a, ((0, 0, frozenset({f}), self.eventuality(f)),))
            elif op == "W":
                terms = b + self.product(a, ((0, 0, frozenset({f}), 0),))
            elif op == "R":
                terms = self.product(a, b) + self.product(b, ((0, 0, frozenset({f}), 0),))
            else:
                terms = self.product(a, b) + self.product(
                    b, ((0, 0, frozenset({f}), self.eventuality(f)),)
                )
        terms = tuple(_undominated([t for t in terms if self.possible(t[0], t[1])]))
        self.delta_memo[f] = terms
        return terms

    def product(self, left: tuple[Term, ...], right: tuple[Term, ...]) -> tuple[Term, ...]:
        """The conjunction of two term lists (cubes that no letter satisfies dropped)."""
        check("terms", len(left) * len(right))
        out = []
        append = out.append
        possible = self.possible
        for p1, n1, x1, m1 in left:
            for p2, n2, x2, m2 in right:
                pos, neg = p1 | p2, n1 | n2
                if not pos & neg and possible(pos, neg):
                    append((pos, neg, x1 | x2 if x1 and x2 else x1 or x2, m1 | m2))
        return tuple(out)

    def possible(self, pos: int, neg: int) -> bool:
        """Whether some letter of the alphabet satisfies the cube (any letter without one)."""
        if self.letters is None:
            return True
        found = self.possible_memo.get((pos, neg))
        if found is None:
            found = self.possible_memo[(pos, neg)] = any(x & pos == pos and not x & neg for x in self.letters)
        return found


def _absorbs(g: Formula, f: Formula) -> bool:
    """Whether obligation ``g`` makes ``f`` redundant in a state.

    Two cases are safe for the acceptance condition. ``f`` is a part that every term of ``g``
    expands too (``F a`` next to ``G F a``): ``g`` puts ``f`` off under ``f``'s own promise.
    Or ``f`` has no eventuality and ``g`` entails it: nothing of ``f`` waits for acceptance.
    An eventuality entailed some other way must stay: otherwise ``F c`` could hide in
    ``F (F c | c)`` and back again, and a run would put ``c`` off forever unnoticed.
    Obligations are dropped one at a time, each only for one still kept, and both relations
    are transitive, so what is dropped stays covered.
    """
    if f in _parts(g):
        return True
    return _is_safety(f) and implies(g, f)


def _unabsorbed(flat: set[Formula]) -> set[Formula]:
    """The obligations of ``flat`` left when each one that another kept one absorbs is dropped
    (in the order of :func:`key`). ``_absorbs(g, f)`` needs ``f`` inside ``g`` or ``g``
    implying ``f``, so ``f`` is only compared with the obligations that share a proposition
    with it or hold a constant (:func:`planner.buchi.rewrite.support`): a state of 1,000
    propositions costs 1,000 look-ups, not a million comparisons."""
    kept = set(flat)
    by_prop: dict[str, set[Formula]] = {}
    wild = {g for g in flat if has_constant(g)}
    for g in flat:
        for name in support(g):
            by_prop.setdefault(name, set()).add(g)
    for f in sorted(flat, key=key):
        if has_constant(f):
            related = kept
        else:
            related = set(wild)
            for name in support(f):
                related |= by_prop[name]
        if any(g != f and g in kept and _absorbs(g, f) for g in related):
            kept.discard(f)
    return kept


@lru_cache(maxsize=65536)
def _parts(g: Formula) -> frozenset[Formula]:
    """Formulas ``f`` with ``δ(g) = δ(f) ⊗ …``: ``g`` itself, the body of ``G`` and the
    right-hand side of ``R`` and ``M`` (and their parts), and conjuncts (without recursion, so
    on a chain of any length)."""
    found, todo = set(), [g]
    while todo:
        h = todo.pop()
        found.add(h)
        if h.op == "G":
            todo.append(h.args[0])
        elif h.op in ("R", "M"):
            todo.append(h.args[1])
        elif h.op == "&":
            todo.extend(h.args)
    return frozenset(found)


@lru_cache(maxsize=65536)
def _is_safety(f: Formula) -> bool:
    """No ``U``, ``F`` or ``M`` inside: nothing of ``f`` is ever put off."""
    return all(g.op not in ("U", "F", "M") for g in f.unique_subformulas())


def _support(terms: tuple[Term, ...]) -> tuple[int, frozenset[Formula], int]:
    """The propositions, next obligations and eventualities that some term mentions."""
    props, nxt, prom = 0, frozenset(), 0
    for pos, neg, x, m in terms:
        props |= pos | neg
        nxt |= x
        prom |= m
    return props, nxt, prom


def _grown(
    used: tuple[int, frozenset[Formula], int], factor: tuple[Term, ...]
) -> tuple[bool, tuple[int, frozenset[Formula], int]]:
    """Whether the terms of ``factor`` share a proposition, next obligation or eventuality with
    ``used`` (what the factors before it mention, :func:`_support`), and ``used`` with them."""
    support = _support(factor)
    shared = bool(used[0] & support[0] or used[1] & support[1] or used[2] & support[2])
    return shared, (used[0] | support[0], used[1] | support[1], used[2] | support[2])


def _undominated(terms: list[Term]) -> list[Term]:
    """Drop duplicates and terms that another term dominates (weaker cube, fewer obligations
    and fewer promises): the dominated term's runs are runs of the dominating one."""
    check("terms", len(terms))
    kept: list[Term] = []
    by_literal: dict[tuple[int, int], list[Term]] = {}  # kept terms under the first literal of their cube
    for t in _ordered(dict.fromkeys(terms)):
        pos, neg, nxt, prom = t
        literals = _literals((pos, neg))
        if not any(
            p & pos == p and n & neg == n and m & prom == m and x <= nxt
            for literal in (*literals, (0, 0))
            for p, n, x, m in by_literal.get(literal, ())
        ):
            kept.append(t)
            by_literal.setdefault(literals[0] if literals else (0, 0), []).append(t)
    return kept


def _ordered(terms: Iterable[Term]) -> list[Term]:
    """Terms by number of next obligations, of promises, of literals (a dominating term first)."""
    return sorted(terms, key=lambda t: (len(t[2]), bin(t[3]).count("1"), bin(t[0] | t[1]).count("1")))
