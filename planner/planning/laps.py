"""Lap relations of a formula's generalised Büchi automaton (docs/design/exact-lasso.md).

The automaton is the formula's TGBA (:func:`planner.buchi.translate.translate_tgba`, before degeneralisation),
*pruned*: states that cannot reach an accepting strongly connected component are removed, and an
edge keeps an acceptance *mark* only when it lies inside an accepting component C and the mark's
set is one that some edge of C puts off (C's *relevant* marks; the others hold on every edge of
C and say nothing). Mark e is on an edge when the edge does not put eventuality e off.

The **lap relation** R_w of a finite word w maps each state s to the states s' that a path of
the automaton reading w leads to, each with the *maximal* sets of marks such paths collect.
R_{wx} = R_w ; R_x, so relations form a monoid; :class:`Laps` interns them (an id per relation,
0 the identity, i.e. the empty word) and composes them lazily with a cache. A lasso word
u·v^ω is accepted iff some state s0 the automaton can be in after u is in ``valid(R_v)``: in the
graph of R_v's pairs, s0 reaches a cycle inside one accepting component C whose marks together
are all of C's relevant marks.

>>> from planner.ltl.parser import parse
>>> laps = Laps(parse("G F a & G F b"))
>>> a, b, none = (laps.letter({p}) for p in ("a", "b", "zz"))
>>> ab = laps.then(laps.then(0, laps.step(a)), laps.step(b))
>>> bool(laps.valid(ab) & 1), bool(laps.valid(laps.step(a)) & 1), laps.step(none) == 0
(True, False, True)
"""

from __future__ import annotations

from functools import lru_cache
from typing import Iterable

from planner.buchi.automaton import guard_holds
from planner.buchi.scc import can_reach, strongly_connected_components
from planner.buchi.translate import translate_tgba
from planner.ltl.formula import Formula

Relation = tuple[tuple[tuple[int, tuple[int, ...]], ...], ...]
"""Per source state, the sorted pairs (target, maximal mark sets as sorted bit masks)."""


@lru_cache(maxsize=256)
def pruned_tgba(formula: Formula, alphabet: frozenset[frozenset[str]] | None = None) -> tuple:
    """The pruned TGBA of ``formula`` over ``alphabet`` (every letter when ``None``; see
    :func:`~planner.buchi.translate.translate_tgba`): ``(aps, num_states, edges, component, required)``.

    States are renumbered 0..n-1 (0 the initial state; n = 0 when no word satisfies the
    formula); each edge is ``(src, guard, dst, marks)``; ``component[s]`` is s's strongly
    connected component and ``required[s]`` its relevant marks, or -1 when it is not accepting.
    """
    aps = tuple(sorted(formula.props()))
    tgba = translate_tgba(formula, alphabet)
    n = len(tgba.states)
    succ = tgba.successors()
    comp = strongly_connected_components(succ)
    count = max(comp) + 1
    internal = [False] * count
    every = [-1] * count
    some = [0] * count
    for src, _, dst, prom in tgba.edges:
        if comp[src] == comp[dst]:
            c = comp[src]
            internal[c] = True
            every[c] &= prom
            some[c] |= prom
    accepting = [internal[c] and every[c] == 0 for c in range(count)]
    useful = can_reach(succ, [accepting[comp[s]] for s in range(n)])
    if not useful[0]:
        return aps, 0, (), (), ()
    kept = [s for s in range(n) if useful[s]]
    new = {s: i for i, s in enumerate(kept)}
    edges = []
    for src, guard, dst, prom in tgba.edges:
        if useful[src] and useful[dst]:
            c = comp[src]
            marks = ~prom & some[c] if c == comp[dst] and accepting[c] else 0
            edges.append((new[src], guard, new[dst], marks))
    component = tuple(comp[s] for s in kept)
    required = tuple(some[comp[s]] if accepting[comp[s]] else -1 for s in kept)
    return aps, len(kept), tuple(edges), component, required


def _maximal(masks: Iterable[int]) -> tuple[int, ...]:
    """The masks that no other mask of the set strictly contains, sorted."""
    unique = sorted(set(masks), key=lambda m: -bin(m).count("1"))
    kept: list[int] = []
    for m in unique:
        if not any(k | m == k for k in kept):
            kept.append(m)
    return tuple(sorted(kept))


class Laps:
    """The monoid of lap relations of ``formula``'s pruned TGBA, built as it is used.

    ``num_states`` is 0 when no word satisfies the formula. Relation ids: 0 is the identity
    (the empty word); :meth:`step` gives the id of one letter, :meth:`then` composes ids.
    With ``alphabet`` (the labels a run can read: a roadmap's node labels) the automaton is
    built over those letters only, so its size grows with the labels that occur, not with
    2^|propositions|; a letter outside the alphabet then reads as no word may.
    """

    def __init__(self, formula: Formula, alphabet: Iterable[Iterable[str]] | None = None) -> None:
        letters = None
        if alphabet is not None:
            props = formula.props()
            letters = frozenset(frozenset(label) & props for label in alphabet)
        self.aps, self.num_states, self.edges, self.component, self.required = pruned_tgba(formula, letters)
        self._out: list[list[tuple]] = [[] for _ in range(self.num_states)]
        for src, guard, dst, marks in self.edges:
            self._out[src].append((guard, dst, marks))
        identity: Relation = tuple(((s, (0,)),) for s in range(self.num_states))
        self.relations: list[Relation] = [identity]
        self._ids: dict[Relation, int] = {identity: 0}
        self._steps: dict[int, int] = {}
        self._then: dict[tuple[int, int], int] = {}
        self._valid: dict[int, int] = {}
        self._succ: dict[int, tuple[tuple[int, ...], ...]] = {}
        self._marks: dict[int, int] = {}

    def letter(self, props: Iterable[str]) -> int:
        """The letter (bit mask over ``aps``) of a set of true propositions."""
        true = set(props)
        return sum(1 << i for i, ap in enumerate(self.aps) if ap in true)

    def _intern(self, relation: Relation) -> int:
        found = self._ids.get(relation)
        if found is None:
            found = self._ids[relation] = len(self.relations)
            self.relations.append(relation)
        return found

    def step(self, letter: int) -> int:
        """The id of the relation of the one-letter word ``letter``."""
        found = self._steps.get(letter)
        if found is None:
            rows = []
            for s in range(self.num_states):
                reach: dict[int, list[int]] = {}
                for guard, dst, marks in self._out[s]:
                    if guard_holds(guard, letter):
                        reach.setdefault(dst, []).append(marks)
                rows.append(tuple((t, _maximal(m)) for t, m in sorted(reach.items())))
            found = self._steps[letter] = self._intern(tuple(rows))
        return found

    def marks(self, relation: int) -> int:
        """Every mark some pair of the relation collects: a loop whose relation is ``e ; f``
        collects no mark outside ``marks(e) | marks(f)``."""
        found = self._marks.get(relation)
        if found is None:
            found = 0
            for row in self.relations[relation]:
                for _, masks in row:
                    for m in masks:
                        found |= m
            self._marks[relation] = found
        return found

    def accepts_over(self, letters: Iterable[int]) -> bool:
        """Whether the automaton accepts some infinite word of ``letters`` only: some state
        reachable from the initial one over edges of those letters lies on a cycle of such
        edges, inside an accepting component, whose marks are all the component's relevant
        marks. A letter without which no word is accepted is one every accepted lasso reads.

        >>> from planner.ltl.parser import parse
        >>> laps = Laps(parse("F c & G F a"))
        >>> a, c, blank = laps.letter({"a"}), laps.letter({"c"}), 0
        >>> laps.accepts_over([a, c]), laps.accepts_over([a, blank]), laps.accepts_over([c, blank])
        (True, False, False)
        """
        letters = list(letters)
        kept = [(src, dst, marks) for src, guard, dst, marks in self.edges
                if any(guard_holds(guard, x) for x in letters)]
        succ: list[list[int]] = [[] for _ in range(self.num_states)]
        for src, dst, _ in kept:
            succ[src].append(dst)
        comp = strongly_connected_components(succ)
        marks: dict[int, int] = {}
        for src, dst, m in kept:
            if comp[src] == comp[dst]:
                marks[comp[src]] = marks.get(comp[src], 0) | m
        good = [self.required[s] >= 0 and comp[s] in marks and marks[comp[s]] & self.required[s] == self.required[s]
                for s in range(self.num_states)]
        return self.num_states > 0 and can_reach(succ, good)[0]

    def successors(self, relation: int) -> tuple[tuple[int, ...], ...]:
        """Per state, the states the relation leads to."""
        found = self._succ.get(relation)
        if found is None:
            found = self._succ[relation] = tuple(tuple(t for t, _ in row) for row in self.relations[relation])
        return found

    def then(self, first: int, second: int) -> int:
        """The id of ``first ; second`` (the word of ``first``, then that of ``second``)."""
        key = (first, second)
        found = self._then.get(key)
        if found is None:
            right = self.relations[second]
            rows = []
            for row in self.relations[first]:
                reach: dict[int, set[int]] = {}
                for t, masks in row:
                    for t2, masks2 in right[t]:
                        into = reach.setdefault(t2, set())
                        into.update(m | m2 for m in masks for m2 in masks2)
                rows.append(tuple((t2, _maximal(m)) for t2, m in sorted(reach.items())))
            found = self._then[key] = self._intern(tuple(rows))
        return found

    def word(self, letters: Iterable[int]) -> int:
        """The id of the relation of the word ``letters`` (the identity for the empty word)."""
        relation = 0
        for letter in letters:
            relation = self.then(relation, self.step(letter))
        return relation

    def restrict(self, relation: int, states: Iterable[int]) -> int:
        """The id of ``relation`` read from ``states`` only (the other states go nowhere)."""
        keep = set(states)
        rows = self.relations[relation]
        return self._intern(tuple(row if s in keep else () for s, row in enumerate(rows)))

    def valid(self, relation: int) -> int:
        """Bit mask of the states s0 from which the lasso loop with this relation is accepting.

        ``relation`` must be the relation of a non-empty loop (the identity id 0 stands for the
        empty word, so it is never asked about; a loop of neutral letters has its own id)."""
        found = self._valid.get(relation)
        if found is not None:
            return found
        rows = self.relations[relation]
        n = self.num_states
        succ = [[t for t, _ in row] for row in rows]
        comp = strongly_connected_components(succ)
        marks: dict[int, int] = {}
        cyclic: set[int] = set()
        for s, row in enumerate(rows):
            for t, masks in row:
                if comp[t] == comp[s]:
                    cyclic.add(comp[s])
                    for m in masks:
                        marks[comp[s]] = marks.get(comp[s], 0) | m
        good = [False] * n
        for s in range(n):
            need = self.required[s]
            good[s] = comp[s] in cyclic and need >= 0 and marks.get(comp[s], 0) & need == need
        good = can_reach(succ, good)
        found = self._valid[relation] = sum(1 << s for s in range(n) if good[s])
        return found
