"""``translate``: LTL formula → state-based Büchi automaton (docs/design/algorithms.md §2).

The pipeline: rewriting into negation normal form (:mod:`planner.buchi.rewrite`), expansion into
a transition-based generalized Büchi automaton with LTL2BA's on-the-fly simplifications
(:mod:`planner.buchi.tgba`), SCC pruning and degeneralization
(:mod:`planner.buchi.degeneralize`), simulation-based reduction (:mod:`planner.buchi.reduce`),
and, when the language is an obligation, its minimal weak deterministic automaton
(:mod:`planner.buchi.wdba`, kept when smaller and checked against the automaton of the
negated formula). Results are cached per formula.

>>> ba = translate("(q0 -> X q1) && (q0 && <> q2)")
>>> ba.num_states, ba.accepts([{"q0"}, {"q1"}], [{"q2"}]), ba.accepts([{"q0"}], [set()])
(5, True, False)
"""

from __future__ import annotations

from functools import lru_cache, reduce
from itertools import permutations

from planner.buchi.automaton import BuchiAutomaton
from planner.buchi.degeneralize import degeneralize, needed_sets
from planner.buchi.reduce import SIMULATION_LIMIT, reduce_automaton
from planner.buchi.rewrite import is_eventual, nnf
from planner.buchi.tgba import Tgba, build_tgba
from planner.buchi.wdba import minimal_wdba, same_language
from planner.ltl.formula import FALSE, TRUE, And, Formula, Not, Or, operands
from planner.ltl.semantics import holds


ORDERS_LIMIT = 300


def translate(formula: str | Formula) -> BuchiAutomaton:
    """The Büchi automaton of ``formula`` (text in the syntax of docs/design/algorithms.md §2, or a tree).

    Its ``aps`` are the formula's propositions, sorted; its ``formula`` is the input printed.
    Raises :class:`~planner.errors.FormulaSyntaxError` on text that does not parse.
    """
    if isinstance(formula, str):
        from planner.ltl import parse

        formula = parse(formula)
    return _translate(formula)


@lru_cache(maxsize=512)
def _translate(formula: Formula) -> BuchiAutomaton:
    aps, text = tuple(sorted(formula.props())), str(formula)
    core = _without_trivial(nnf(formula))
    ba = _construct(core, aps, text)
    if is_eventual(core):
        looped = _loop_at_start(ba)
        if looped.num_states < ba.num_states:
            ba = looped
    weak = minimal_wdba(ba)
    if weak is not None and weak[0].num_states < ba.num_states:
        if same_language(ba, weak[1], _construct(nnf(Not(core)), aps, text)):
            return weak[0]
    return ba


def translate_tgba(formula: str | Formula, alphabet: frozenset[frozenset[str]] | None = None) -> Tgba:
    """The generalized automaton that :func:`translate` degeneralizes, after the same rewriting
    (for planners that work on generalized acceptance directly).

    With ``alphabet`` (the sets of propositions that can hold together: a roadmap's node labels)
    the automaton reads those letters only, and its guards, states and branching grow with the
    letters, not with 2^|propositions| (propositions outside the formula are ignored).

    >>> t = translate_tgba("G (s -> F r)")
    >>> len(t.states), t.num_sets
    (2, 1)
    >>> rooms = " & ".join(f"G F r{i}" for i in range(20))
    >>> len(translate_tgba(rooms, frozenset(frozenset({f"r{i}"}) for i in range(20))).edges)
    21
    """
    if isinstance(formula, str):
        from planner.ltl import parse

        formula = parse(formula)
    aps = tuple(sorted(formula.props()))
    letters = None
    if alphabet is not None:
        index = {ap: i for i, ap in enumerate(aps)}
        letters = frozenset(sum(1 << index[ap] for ap in label if ap in index) for label in alphabet)
    return build_tgba(_without_trivial(nnf(formula)), aps, letters)


def _without_trivial(f: Formula) -> Formula:
    """``f`` (in NNF) without the top-level conjuncts whose automaton accepts every word and the
    disjuncts whose automaton accepts none: a semantic check of the parts, for the tautologies
    that syntactic implication misses (``(X a U b) | !X (a U (a & b))``)."""
    if f.op not in ("&", "|"):
        return f
    parts = operands(f, f.op)
    kept = [p for p in parts if not _trivial(p, f.op)]
    if len(kept) == len(parts):
        return f
    if not kept:
        return TRUE if f.op == "&" else FALSE
    return nnf(reduce(And if f.op == "&" else Or, kept))


def _trivial(part: Formula, op: str) -> bool:
    """Whether a conjunct (``op`` is ``&``) accepts every word, or a disjunct (``|``) none.

    When each proposition occurs in ``part`` with one sign only, ``part`` (in NNF, so monotone
    in each proposition) is decided on one word, without an automaton: it is valid iff it holds
    where every letter is the worst for it (positive propositions false, negative ones true),
    and satisfiable iff it holds where every letter is the best. So the parts of
    ``p1 & … & p1000`` cost one evaluation each, not one translation each."""
    signs = _signs(part)
    if signs is not None:
        positive, negative = signs
        return holds(part, [], [negative]) if op == "&" else not holds(part, [], [positive])
    return (_is_universal if op == "&" else _is_empty)(_translate(part))


def _signs(f: Formula) -> tuple[frozenset[str], frozenset[str]] | None:
    """The propositions that occur positively and those that occur negatively in ``f`` (NNF),
    or ``None`` when one occurs both ways."""
    positive, negative = set(), set()
    for g in f.unique_subformulas():
        if g.op == "!":
            negative.add(g.args[0].name)
        elif g.op != "ap":
            positive.update(arg.name for arg in g.args if arg.op == "ap")
    if f.op == "ap":
        positive.add(f.name)
    if positive & negative:
        return None
    return frozenset(positive), frozenset(negative)


def _loop_at_start(ba: BuchiAutomaton) -> BuchiAutomaton:
    """``ba`` with a non-accepting ``true`` loop on its initial state, reduced again: the same
    language when that language is purely eventual (a word is in it when a suffix is, as for
    ``F G a | G F b``), and the loop lets simulation drop the states that only wait
    (4 states instead of 5 there). Unchanged when the initial state is an accepting state that
    a run can come back to, or over :data:`~planner.buchi.reduce.SIMULATION_LIMIT` edges (a
    second reduction of the coverage family doubled its time for nothing)."""
    (start,) = ba.initial
    if ba.num_edges > SIMULATION_LIMIT or start in ba.accepting and any(dst == start for _, _, dst in ba.edges):
        return ba
    edges = [e for e in ba.edges if not (e[0] == start and e[2] == start)] + [(start, ((0, 0),), start)]
    return reduce_automaton(
        BuchiAutomaton(ba.aps, ba.num_states, ba.initial, ba.accepting - {start}, tuple(edges), ba.formula)
    )


def _is_universal(ba: BuchiAutomaton) -> bool:
    return ba.num_states == 1 and ba.accepting == {0} and (0, ((0, 0),), 0) in ba.edges


def _is_empty(ba: BuchiAutomaton) -> bool:
    return not ba.accepting


def _construct(f: Formula, aps: tuple[str, ...], text: str) -> BuchiAutomaton:
    """Expansion of ``f`` (in NNF), degeneralization and reduction; the order in which
    degeneralization passes the acceptance sets changes the result's size, so small automata
    try several and keep the best."""
    tgba = build_tgba(f, aps)
    best = None
    for order in _set_orders(tgba):
        ba = reduce_automaton(degeneralize(tgba, text, order))
        if best is None or ba.num_states < best.num_states:
            best = ba
    return best


def _set_orders(tgba: Tgba) -> list[tuple[int, ...]]:
    """Every order of up to three needed acceptance sets, else by number and backwards; on
    automata over :data:`ORDERS_LIMIT` edges only the default order (by number)."""
    if len(tgba.edges) > ORDERS_LIMIT:
        return [()]
    sets = tuple(needed_sets(tgba))
    if len(sets) <= 3:
        return list(permutations(sets))
    return [sets, sets[::-1]]


def clear_caches() -> None:
    """Forget every cached translation and rewriting (for benchmarks that time cold runs)."""
    from planner.buchi import implication, rewrite, tgba

    _translate.cache_clear()
    for cached in (rewrite._rewritten, rewrite.negation, rewrite.is_eventual, rewrite.is_universal, rewrite._key, rewrite.support,
                   rewrite.has_constant, implication.implies, tgba.key, tgba.state_key, tgba._parts,
                   tgba._is_safety):
        cached.cache_clear()
