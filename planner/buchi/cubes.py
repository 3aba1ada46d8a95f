"""Boolean guards as sets of cubes over proposition indices (the labels of every automaton here).

A cube ``(pos, neg)`` is a conjunction of literals: bit ``i`` of ``pos`` means proposition ``i``
is true, bit ``i`` of ``neg`` that it is false. A guard is a tuple of cubes read as their
disjunction. Guards are never expanded into letters, so ten propositions cost what two do.

>>> a, b = (0b01, 0), (0b10, 0)
>>> cube_and(a, (0, 0b01)) is None
True
>>> simplify_guard(((0b11, 0), (0b01, 0b10)))
((1, 0),)
>>> guard_covers(((0b01, 0), (0, 0b01)), (0, 0))
True
"""

from __future__ import annotations

from typing import Iterable

from planner.buchi.automaton import BuchiAutomaton, Cube, Guard, guard_holds

from planner.budget import check


def cube_and(a: Cube, b: Cube) -> Cube | None:
    """The conjunction of two cubes, or ``None`` when it is unsatisfiable."""
    pos, neg = a[0] | b[0], a[1] | b[1]
    return None if pos & neg else (pos, neg)


def cube_implies(a: Cube, b: Cube) -> bool:
    """Whether every letter of cube ``a`` satisfies cube ``b`` (``b``'s literals are ``a``'s)."""
    return a[0] & b[0] == b[0] and a[1] & b[1] == b[1]


def simplify_guard(cubes: Iterable[Cube]) -> Guard:
    """A small equivalent guard: subsumed cubes removed, cubes that differ in one literal merged.

    The result is sorted, so equal inputs give equal guards.
    """
    work = set(cubes)
    if len(work) == 1:
        return tuple(work)
    changed = True
    while changed:
        check("terms", len(work))
        changed = False
        merged = set()
        for pos, neg in work:
            for bit in _bits(pos):
                if (pos & ~bit, neg | bit) in work:
                    merged.add((pos & ~bit, neg))
            for bit in _bits(neg):
                if (pos | bit, neg & ~bit) in work:
                    merged.add((pos, neg & ~bit))
        if merged - work:
            work |= merged
            changed = True
        kept = _unsubsumed(work)
        if kept != work:
            work = kept
            changed = True
    return tuple(sorted(work))


def guard_of_letters(letters: Iterable[int], num_aps: int) -> Guard:
    """A small guard satisfied by exactly ``letters`` (bit masks over ``num_aps`` propositions),
    by Shannon expansion: a half that both branches share loses its literal.

    >>> guard_of_letters([0b01, 0b11], 2)
    ((1, 0),)
    """
    return simplify_guard(_cover(frozenset(letters), num_aps - 1))


def _cover(letters: frozenset[int], var: int) -> set[Cube]:
    if len(letters) == 1 << (var + 1):
        return {(0, 0)}
    if not letters or var < 0:
        return {(0, 0)} if letters else set()
    bit = 1 << var
    high = _cover(frozenset(x for x in letters if x & bit), var - 1)
    low = _cover(frozenset(x for x in letters if not x & bit), var - 1)
    both = high & low
    return both | {(p | bit, n) for p, n in high - both} | {(p, n | bit) for p, n in low - both}


def letter_classes(num_aps: int, automata: list[BuchiAutomaton]) -> tuple[list[int], list[int]]:
    """``(column, representatives)``: letters that satisfy the same guards of ``automata`` share
    a column; ``representatives[c]`` is one letter of column ``c``."""
    guards = sorted({guard for ba in automata for _, guard, _ in ba.edges})
    column: list[int] = []
    seen: dict[tuple[bool, ...], int] = {}
    representatives: list[int] = []
    for letter in range(1 << num_aps):
        signature = tuple(guard_holds(guard, letter) for guard in guards)
        c = seen.get(signature)
        if c is None:
            c = seen[signature] = len(representatives)
            representatives.append(letter)
        column.append(c)
    return column, representatives


def guard_covers(guard: Guard, cube: Cube) -> bool:
    """Whether every letter of ``cube`` satisfies ``guard`` (Shannon expansion, no letter lists;
    without recursion, so on guards over any number of propositions)."""
    todo = [(tuple(guard), cube)]
    while todo:
        guard, cube = todo.pop()
        relevant = [c for c in guard if not (c[0] & cube[1] or c[1] & cube[0])]
        if not relevant:
            return False
        if any(cube_implies(cube, c) for c in relevant):
            continue
        fixed = cube[0] | cube[1]
        positive = negative = 0
        for c in relevant:
            positive, negative = positive | c[0], negative | c[1]
        if not (positive & negative & ~fixed):
            return False  # unate: each literal false at once falsifies every cube (Espresso)
        free = (relevant[0][0] | relevant[0][1]) & ~fixed
        bit = free & -free
        todo.append((tuple(relevant), (cube[0], cube[1] | bit)))
        todo.append((tuple(relevant), (cube[0] | bit, cube[1])))
    return True


def guard_implies(a: Guard, b: Guard) -> bool:
    """Whether every letter that satisfies guard ``a`` satisfies guard ``b``: a cube of ``a``
    that one cube of ``b`` covers is found through :func:`_by_literal`, the others by
    :func:`guard_covers`."""
    index = _by_literal(b)
    return all(any(_below(cube, index)) or guard_covers(b, cube) for cube in a)


def literals(cube: Cube) -> list[tuple[int, int]]:
    """The literals of a cube: ``(bit, 0)`` for a positive one, ``(0, bit)`` for a negative one.

    >>> literals((0b101, 0b010))
    [(1, 0), (4, 0), (0, 2)]
    """
    return [*((bit, 0) for bit in _bits(cube[0])), *((0, bit) for bit in _bits(cube[1]))]


def _by_literal(cubes: Iterable[Cube]) -> dict[tuple[int, int], list[Cube]]:
    """The cubes under their first literal (the ``true`` cube under ``(0, 0)``): a cube whose
    literals are all another's is under one of that other's literals."""
    index: dict[tuple[int, int], list[Cube]] = {}
    for cube in cubes:
        first = next(iter(literals(cube)), (0, 0))
        index.setdefault(first, []).append(cube)
    return index


def _below(cube: Cube, index: dict[tuple[int, int], list[Cube]]) -> Iterable[Cube]:
    """The cubes of ``index`` (:func:`_by_literal`) that have only literals of ``cube``."""
    for literal in (*literals(cube), (0, 0)):
        for d in index.get(literal, ()):
            if cube_implies(cube, d):
                yield d


def _unsubsumed(work: set[Cube]) -> set[Cube]:
    """The cubes of ``work`` that no other cube of it subsumes, in time near-linear in their
    number (a guard of 1,000 disjoint literals is not compared pairwise)."""
    index = _by_literal(work)
    return {c for c in work if not any(d != c for d in _below(c, index))}


def _bits(mask: int) -> Iterable[int]:
    while mask:
        bit = mask & -mask
        yield bit
        mask ^= bit
