"""Negation normal form with the translator's rewriting (LTL2BA §2; Somenzi & Bloem 2000 §3).

:func:`nnf` takes the negation normal form of :func:`planner.ltl.nnf.to_nnf` (``!`` only in
front of an ``ap``, no ``->`` or ``<->``; the one implementation of the dualities) and simplifies
it bottom-up with equivalences that make automata smaller:
constants, idempotence, ``F F a = F a``, ``G a & G b = G (a & b)``, ``F a | F b = F (a | b)``,
``X a & X b = X (a & b)``, ``a U e = e`` for a purely eventual ``e``, ``a R u = u`` for a purely
universal ``u``, ``G u = u``, ``F e = e``, ``G a | a U b = a W b``, ``F a & a R b = a M b``,
``a U (b | G a) = a W b``, ``a R (b & F a) = a M b``;
``a & b`` is ``a`` when ``a`` implies ``b`` and false when ``a`` implies ``!b``, dually for ``|``
(:mod:`planner.buchi.implication`), so tautologies and contradictions that the implication
check sees are constants before any expansion; ``G F a | G F b = G F (a | b)`` and
``F G a & F G b = F G (a & b)``. Operators kept: ``! & | X F G U R W M``.

A chain of ``&`` or ``|`` is simplified at once by :func:`chain`, in a canonical order of its
parts and comparing each part only with the parts that share a proposition with it, so
``p0 & … & p999`` takes linear time and a shuffled chain gives the same formula.

Under ``G F`` an eventual conjunct splits off: ``G F (a & e) = G F a & G e`` (``e`` holds
infinitely often iff always), so the recurring sequence ``G F (p1 & F (p2 & F p3))`` becomes
``G F p1 & G F p2 & G F p3``; dually ``F G (a | u) = F G a | F u``. A *suspendable* part ``s``
(``G F b``, ``F G b``) leaves ``F``, ``G`` and ``X``: ``F (a & s) = F a & s``,
``G (a | s) = G a | s``, ``X s = s``.

*Purely eventual* formulas hold now as soon as they hold at some later position (``F a``),
*purely universal* ones keep holding once they hold (``G a``); Etessami & Holzmann 2000.
``F`` and ``G`` are not distributed over ``|`` and ``&``: the opposite direction (merging) is
what keeps the number of obligations, hence of automaton states, small.

>>> from planner.ltl.formula import Finally, Globally, Implies, Not, Prop
>>> print(nnf(Not(Implies(Prop("a"), Finally(Finally(Prop("b")))))))
a & G !b
>>> print(nnf(Finally(Globally(Finally(Prop("a"))))))
G F a
"""

from __future__ import annotations

from functools import lru_cache
from typing import Callable, Iterable

from planner.budget import check
from planner.ltl.formula import FALSE, TRUE, Formula, Not, operands
from planner.ltl.nnf import to_nnf


def nnf(f: Formula) -> Formula:
    """The simplified negation normal form of ``f`` (same models): the negation normal form of
    :func:`planner.ltl.nnf.to_nnf` (which also bounds its written-out size), rebuilt bottom-up
    with this module's constructors."""
    return _rewritten(to_nnf(f))


@lru_cache(maxsize=65536)
def _rewritten(f: Formula) -> Formula:
    """``f`` (in negation normal form) rebuilt with the simplifying constructors."""
    op = f.op
    if op in ("ap", "!", "true", "false"):
        return f
    if op == "X":
        return mk_next(_rewritten(f.args[0]))
    if op == "F":
        return mk_finally(_rewritten(f.args[0]))
    if op == "G":
        return mk_globally(_rewritten(f.args[0]))
    if op in ("&", "|"):  # a chain such as a1 & … & a1000, simplified at once, without recursion
        return chain([_rewritten(p) for p in operands(f, op)], op)
    a, b = f.args
    return BUILD[op](_rewritten(a), _rewritten(b))


@lru_cache(maxsize=65536)
def negation(f: Formula) -> Formula:
    """The simplified negation normal form of ``!f``.

    >>> from planner.ltl.parser import parse
    >>> print(negation(parse("G (a -> F b)")))
    F (a & G !b)
    """
    return nnf(Not(f))


@lru_cache(maxsize=65536)
def is_eventual(f: Formula) -> bool:
    """Purely eventual: ``F a``, ``a U e``, ``a M e`` and ``G``/``X``/``&``/``|`` of such."""
    op = f.op
    if op == "F" or op == "true" or op == "false":
        return True
    if op == "U":
        return f.args[0] == TRUE or is_eventual(f.args[1])
    if op == "M":
        return f.args[1] == TRUE or is_eventual(f.args[0]) and is_eventual(f.args[1])
    if op in ("G", "X"):
        return is_eventual(f.args[0])
    if op in ("&", "|"):
        return all(is_eventual(p) for p in operands(f, op))
    return False


@lru_cache(maxsize=65536)
def is_universal(f: Formula) -> bool:
    """Purely universal: ``G a``, ``a R u``, ``a W u`` and ``F``/``X``/``&``/``|`` of such."""
    op = f.op
    if op == "G" or op == "true" or op == "false":
        return True
    if op == "R":
        return f.args[0] == FALSE or is_universal(f.args[1])
    if op == "W":
        return f.args[1] == FALSE or is_universal(f.args[0]) and is_universal(f.args[1])
    if op in ("F", "X"):
        return is_universal(f.args[0])
    if op in ("&", "|"):
        return all(is_universal(p) for p in operands(f, op))
    return False


def mk_and(a: Formula, b: Formula) -> Formula:
    return chain((a, b), "&")


def mk_or(a: Formula, b: Formula) -> Formula:
    return chain((a, b), "|")


def chain(parts: Iterable[Formula], op: str) -> Formula:
    """The simplified ``&`` or ``|`` (``op``) of ``parts``, in time near-linear in their number.

    Nested chains of ``op`` are flattened, the ``G F`` parts of a ``|`` (``F G`` of a ``&``)
    merged into one (:func:`_recurrences_merged`), and the parts taken in a canonical order
    (:func:`_key`), so the result does not depend on the order of the parts. Each part is then compared
    only with the parts kept so far that can imply or contradict it: syntactic implication
    (:mod:`planner.buchi.implication`) holds only through a sub-formula of one side equal to a
    sub-formula of the other, or a constant, so two parts with no proposition in common and no
    constant inside (nor in their negation) never imply, contradict or merge with each other.
    For a new part ``q`` and the kept parts ``R`` it shares a proposition with (for ``&``;
    ``|`` is dual): ``q`` is dropped when ``R`` implies it, the chain is ``false`` when ``R``
    implies ``!q`` or ``q`` implies ``!R``, a part of ``R`` that ``q`` implies is dropped, and a
    pair that the binary rules make a ``W``, an ``M`` (also under ``X``) or a constant is
    replaced by it. When every part left has the same operator, the binary merges apply to all
    of them: ``G a & G b = G (a & b)``, ``F a | F b = F (a | b)``, ``X a & X b = X (a & b)``,
    ``a U c & b U c = (a & b) U c``, ``a R b & a R c = a R (b & c)`` (and their duals).

    >>> from planner.ltl.formula import Prop
    >>> a, b, c = Prop("a"), Prop("b"), Prop("c")
    >>> print(chain([c, Formula("|", (a, b)), a], "&"), chain([Formula("!", (a,)), b, a], "|"))
    a & c true
    """
    absorbing, unit = (FALSE, TRUE) if op == "&" else (TRUE, FALSE)
    flat = _recurrences_merged([p for part in parts for p in operands(part, op)], op)
    todo = sorted(flat, key=_key, reverse=True)
    rank: dict[Formula, int] = {}  # the parts kept so far, in the order kept
    by_prop: dict[str, dict[Formula, None]] = {}
    constant_inside: dict[Formula, None] = {}
    steps = 0
    while todo:
        steps += 1
        check("rewrite")  # a long chain: the deadline and Cancel hold here too (well under 1 µs)
        q = todo.pop()
        if q == absorbing:
            return absorbing
        if q == unit or q in rank:
            continue
        if _matches_any(q):
            related = list(rank)
        else:
            found = dict(constant_inside)
            for name in support(q):
                found.update(by_prop.get(name, {}))
            related = sorted(found, key=rank.__getitem__)
        keep, dropped, merged = _meet(q, related, op)
        for p in dropped:
            del rank[p]
            for name in support(p):
                del by_prop[name][p]
            constant_inside.pop(p, None)
        if merged is not None:
            todo.extend(sorted(operands(merged, op), key=_key, reverse=True))
        if keep:
            rank[q] = steps
            for name in support(q):
                by_prop.setdefault(name, {})[q] = None
            if _matches_any(q):
                constant_inside[q] = None
    result = sorted(rank, key=_key)
    if len(result) > 1:
        merged = _merge_all(result, op)
        if merged is not None:
            return merged
    return _build(result, op) if result else unit


def _recurrences_merged(parts: list[Formula], op: str) -> dict[Formula, None]:
    """The parts, each once, with every ``G F x`` of a ``|`` chain merged into one:
    ``G F a | G F b = G F (a | b)`` (one of them holds infinitely often iff ``a | b`` does); dually
    ``F G a & F G b = F G (a & b)``."""
    outer, inner = ("G", "F") if op == "|" else ("F", "G")
    rest, recurring = _split(parts, lambda p: p.op == outer and p.args[0].op == inner)
    if len(recurring) > 1:
        body = chain([p.args[0].args[0] for p in recurring], op)
        recurring = [mk_globally(mk_finally(body)) if op == "|" else mk_finally(mk_globally(body))]
    return dict.fromkeys([*rest, *recurring])


def _meet(q: Formula, related: list[Formula], op: str) -> tuple[bool, list[Formula], Formula | None]:
    """What a new part ``q`` does to the kept parts ``related`` that can interact with it:
    whether ``q`` is kept, which of them go, and the part they merge into (the absorbing
    constant when ``q`` contradicts them, for ``&``; completes them to a tautology, ``|``)."""
    if not related:
        return True, [], None
    conj = op == "&"
    whole = _build(related, op)
    negated = _build([negation(p) for p in related], "|" if conj else "&")
    not_q = negation(q)
    if _implies(whole, q) if conj else _implies(q, whole):
        return False, [], None
    if conj and (_implies(whole, not_q) or _implies(q, negated)):
        return False, [], FALSE
    if not conj and (_implies(negated, q) or _implies(not_q, whole)):
        return False, [], TRUE
    dropped = [p for p in related if (_implies(q, p) if conj else _implies(p, q))]
    for p in related:
        if p not in dropped:
            merged = _pair(p, q, op)
            if merged is not None:
                return False, dropped + [p], merged
    return True, dropped, None


def _pair(p: Formula, q: Formula, op: str) -> Formula | None:
    """The binary rules that make two parts one smaller formula: a ``W`` or ``M``, also under a
    merged ``X``, a constant, or one of the two; ``None`` when none applies."""
    if op == "&":
        for f, r in ((p, q), (q, p)):
            if f.op == "F" and r.op == "R" and r.args[0] == f.args[0]:
                return mk_strong_release(r.args[0], r.args[1])
    else:
        for g, u in ((p, q), (q, p)):
            if g.op == "G" and u.op == "U" and u.args[0] == g.args[0]:
                return mk_weak_until(u.args[0], u.args[1])
    if p.op == q.op == "X":
        merged = mk_next(chain((p.args[0], q.args[0]), op))
        inner = merged.args[0] if merged.op == "X" else merged
        if inner.op in ("true", "false", "W", "M") or merged in (p, q):
            return merged
    return None


def _merge_all(parts: list[Formula], op: str) -> Formula | None:
    """``G a & G b & … = G (a & b & …)`` and the other binary merges, when every part has the
    operator they merge (across a mixed chain they make Dwyer patterns larger)."""
    first = parts[0]
    same = {p.op for p in parts} == {first.op}
    if not same:
        return None
    if first.op == "X":
        return mk_next(chain([p.args[0] for p in parts], op))
    if first.op == ("G" if op == "&" else "F"):
        inner = chain([p.args[0] for p in parts], op)
        return mk_globally(inner) if op == "&" else mk_finally(inner)
    if first.op in ("U", "R"):
        side = 1 if (first.op == "U") == (op == "&") else 0
        if all(p.args[side] == first.args[side] for p in parts):
            other = chain([p.args[1 - side] for p in parts], op)
            args = (other, first.args[side]) if side == 1 else (first.args[side], other)
            return (mk_until if first.op == "U" else mk_release)(*args)
    return None


def _build(parts: list[Formula], op: str) -> Formula:
    result = parts[0]
    for p in parts[1:]:
        result = Formula(op, (result, p))
    return result


@lru_cache(maxsize=65536)
def _key(f: Formula) -> tuple[bool, str]:
    """The canonical order of a chain's parts: literals first, then by text (hash order changes
    between processes)."""
    return f.op not in ("ap", "!"), str(f)


@lru_cache(maxsize=65536)
def support(f: Formula) -> frozenset[str]:
    """The propositions of ``f`` (cached): :func:`planner.buchi.implication.implies` needs a
    sub-formula of one side equal to one of the other, so constant-free formulas with no
    proposition in common never imply each other.

    >>> sorted(support(Formula("U", (Formula("ap", name="a"), Formula("ap", name="b")))))
    ['a', 'b']
    """
    return f.props()


@lru_cache(maxsize=65536)
def has_constant(f: Formula) -> bool:
    """Whether ``true`` or ``false`` occurs in ``f``: such a formula can imply, or be implied
    by, a formula of other propositions (:func:`support`). The rewriting's own output has none
    inside (its constructors fold them), so this is for formulas built some other way.

    >>> has_constant(Formula("U", (Formula("ap", name="a"), TRUE))), has_constant(nnf(Formula("ap", name="a")))
    (True, False)
    """
    return any(g.op in ("true", "false") for g in f.unique_subformulas())


def _matches_any(f: Formula) -> bool:
    """Whether ``f`` or its negation has a constant inside, so a chain compares it with every part."""
    return has_constant(f) or has_constant(negation(f))


def _implies(a: Formula, b: Formula) -> bool:
    """Syntactic implication (:func:`planner.buchi.implication.implies`, which uses this module)."""
    from planner.buchi.implication import implies

    return implies(a, b)


def is_suspendable(f: Formula) -> bool:
    """Both purely eventual and purely universal (``G F a``, ``F G a``): true at one position iff
    at all, so it can be checked at any time (Babiak et al. 2013, LTL3BA's "suspension")."""
    return is_eventual(f) and is_universal(f)


def _split(parts: list[Formula], test: Callable[[Formula], bool]) -> tuple[list[Formula], list[Formula]]:
    """The parts that fail ``test`` and those that pass it, each in order."""
    passed = [p for p in parts if test(p)]
    return [p for p in parts if not test(p)], passed


def mk_next(a: Formula) -> Formula:
    if a.op in ("true", "false") or is_suspendable(a):
        return a
    return Formula("X", (a,))


def mk_finally(a: Formula) -> Formula:
    if is_eventual(a):
        return a
    if a.op == "&":
        parts = operands(a, "&")
        kept, suspended = _split(parts, is_suspendable)
        if suspended:
            return mk_and(mk_finally(chain(kept, "&")), chain(suspended, "&"))
    if a.op == "G" and a.args[0].op == "|":
        parts = operands(a.args[0], "|")
        rest, universal = _split(parts, is_universal)
        if universal:
            rest = chain(rest, "|")
            return mk_or(mk_finally(mk_globally(rest)), mk_finally(chain(universal, "|")))
    if a.op == "X":
        return mk_next(mk_finally(a.args[0]))
    if a.op in ("U", "M"):
        return mk_finally(a.args[1]) if a.op == "U" else mk_finally(mk_and(a.args[0], a.args[1]))
    return Formula("F", (a,))


def mk_globally(a: Formula) -> Formula:
    if is_universal(a):
        return a
    if a.op == "|":
        parts = operands(a, "|")
        kept, suspended = _split(parts, is_suspendable)
        if suspended:
            return mk_or(mk_globally(chain(kept, "|")), chain(suspended, "|"))
    if a.op == "&":
        parts = operands(a, "&")
        flat = []
        for p in parts:
            g = mk_globally(p) if is_eventual(p) else p
            flat.extend(operands(g.args[0], "&") if g.op == "G" and g != p else [p])
        if flat != parts:
            return mk_globally(chain(flat, "&"))
    if a.op == "F" and a.args[0].op == "&":
        parts = operands(a.args[0], "&")
        rest, eventual = _split(parts, is_eventual)
        if eventual:
            rest = chain(rest, "&")
            return mk_and(mk_globally(mk_finally(rest)), mk_globally(chain(eventual, "&")))
    if a.op == "X":
        return mk_next(mk_globally(a.args[0]))
    if a.op in ("R", "W"):
        return mk_globally(a.args[1]) if a.op == "R" else mk_globally(mk_or(a.args[0], a.args[1]))
    return Formula("G", (a,))


def mk_until(a: Formula, b: Formula) -> Formula:
    if b.op in ("true", "false") or a == FALSE or a == b or is_eventual(b):
        return b
    parts = operands(b, "|")
    if mk_globally(a) in parts and len(parts) > 1:
        return mk_weak_until(a, chain([p for p in parts if p != mk_globally(a)], "|"))
    if a == TRUE:
        return mk_finally(b)
    if a.op == b.op == "X":
        return mk_next(mk_until(a.args[0], b.args[0]))
    return Formula("U", (a, b))


def mk_release(a: Formula, b: Formula) -> Formula:
    if b.op in ("true", "false") or a == TRUE or a == b or is_universal(b):
        return b
    parts = operands(b, "&")
    if mk_finally(a) in parts and len(parts) > 1:
        return mk_strong_release(a, chain([p for p in parts if p != mk_finally(a)], "&"))
    if a == FALSE:
        return mk_globally(b)
    if a.op == b.op == "X":
        return mk_next(mk_release(a.args[0], b.args[0]))
    return Formula("R", (a, b))


def mk_weak_until(a: Formula, b: Formula) -> Formula:
    if a == TRUE or b == TRUE:
        return TRUE
    if b == FALSE:
        return mk_globally(a)
    if a == FALSE or a == b:
        return b
    return Formula("W", (a, b))


def mk_strong_release(a: Formula, b: Formula) -> Formula:
    if a == FALSE or b == FALSE:
        return FALSE
    if a == TRUE:
        return b
    if b == TRUE:
        return mk_finally(a)
    if a == b:
        return a
    return Formula("M", (a, b))


BUILD = {
    "&": mk_and,
    "|": mk_or,
    "U": mk_until,
    "R": mk_release,
    "W": mk_weak_until,
    "M": mk_strong_release,
}
