"""The printers: Spot text with minimal parentheses that parses back; spin text fully grouped."""

from __future__ import annotations

import pytest
from hypothesis import given, settings

from conftest import examples
from ltl_strategies import formulas, words
from planner.errors import FormulaSyntaxError
from planner.ltl import Formula, holds, parse, to_spin, to_string


@pytest.mark.slow
@settings(max_examples=examples(800), deadline=None)
@given(formulas(max_ops=12))
def test_round_trip(f: Formula) -> None:
    assert parse(to_string(f)) == f
    assert str(f) == to_string(f)


def _drop_one_pair(text: str) -> list[str]:
    """``text`` with each matching pair of parentheses removed in turn."""
    opened, out = [], []
    for i, ch in enumerate(text):
        if ch == "(":
            opened.append(i)
        elif ch == ")":
            j = opened.pop()
            out.append(text[:j] + " " + text[j + 1 : i] + " " + text[i + 1 :])
    return out


@pytest.mark.slow
@settings(max_examples=examples(500), deadline=None)
@given(formulas(max_ops=10))
def test_parentheses_are_minimal(f: Formula) -> None:
    """Removing any one pair of parentheses changes the tree (or breaks the syntax)."""
    for text in _drop_one_pair(to_string(f)):
        try:
            assert parse(text) != f
        except FormulaSyntaxError:
            pass  # breaking the syntax also shows the pair was needed


@pytest.mark.parametrize(
    "text, printed",
    [
        ("q0 && [] <> (q1 && <> q2)", "q0 & G F (q1 & F q2)"),
        ("q0 & G !obs", "q0 & G !obs"),
        ("q0 & (!a U b)", "q0 & !a U b"),
        ("true & G (p -> F q)", "true & G (p -> F q)"),
        ("((q0 & F a) | (q0 & F b)) & (q0 & F c)", "(q0 & F a | q0 & F b) & (q0 & F c)"),
        ("(a U b) U c", "(a U b) U c"),
        ("a -> (b -> c)", "a -> b -> c"),
        ("(a -> b) -> c", "(a -> b) -> c"),
        ("a <-> (b <-> c)", "a <-> (b <-> c)"),
        ("!(a & b)", "!(a & b)"),
        ("!!X a", "!!X a"),
        ("a V b", "a R b"),
        ("1 | 0", "true | false"),
    ],
)
def test_spot_text(text: str, printed: str) -> None:
    assert to_string(parse(text)) == printed


@pytest.mark.parametrize(
    "text, printed",
    [
        ("q0 & G F (q1 & F q2)", "(q0 && []<>(q1 && <>q2))"),
        ("a | b & c", "(a || (b && c))"),
        ("!a U b R c", "(!a U (b V c))"),
        ("X (a -> b) <-> c", "(X (a -> b) <-> c)"),
        ("a W b", "(b V (b || a))"),
        ("a M b", "(b U (b && a))"),
    ],
)
def test_spin_text(text: str, printed: str) -> None:
    assert to_spin(parse(text)) == printed


def _read_spin(text: str) -> Formula:
    """Read spin text with spin's own rules: &&, ||, ->, <-> one level, left associative."""
    import re

    tokens = re.findall(r"\(|\)|&&|\|\||<->|->|\[\]|<>|!|[A-Za-z_][A-Za-z0-9_]*", text)
    pos = 0

    def operand() -> Formula:
        nonlocal pos
        token = tokens[pos]
        pos += 1
        if token == "(":
            f = expression()
            pos += 1
            return f
        unary = {"!": "!", "X": "X", "<>": "F", "[]": "G"}
        if token in unary:
            return Formula(unary[token], (operand(),))
        if token in ("true", "false"):
            return Formula(token)
        return Formula("ap", (), token)

    def expression() -> Formula:
        nonlocal pos
        binary = {"&&": "&", "||": "|", "->": "->", "<->": "<->", "U": "U", "V": "R"}
        f = operand()
        while pos < len(tokens) and tokens[pos] in binary:
            op = binary[tokens[pos]]
            pos += 1
            f = Formula(op, (f, operand()))
        return f

    return expression()


@pytest.mark.slow
@settings(max_examples=examples(500), deadline=None)
@given(formulas(max_ops=10), words())
def test_spin_text_means_the_same_under_spin_precedence(f: Formula, word: tuple) -> None:
    prefix, loop = word
    assert holds(_read_spin(to_spin(f)), prefix, loop) == holds(f, prefix, loop)


def test_chains_print_flat_and_keep_their_nesting() -> None:
    left = parse(" & ".join(f"p{i}" for i in range(5000)))
    assert to_string(left) == " & ".join(f"p{i}" for i in range(5000))
    mixed = parse("a & (b & c) & (d | e | f) & g")
    assert to_string(mixed) == "a & (b & c) & (d | e | f) & g" and parse(to_string(mixed)) == mixed
    assert to_spin(parse("a & b & c | d")) == "(((a && b) && c) || d)"


def test_equal_formulas_built_apart_compare_in_time_linear_in_their_dag() -> None:
    def ladder(depth: int, leaf: str) -> Formula:
        f = Formula("ap", name=leaf)
        for i in range(depth):  # a tree of 2^depth leaves, a DAG of 3 * depth nodes
            y = Formula("ap", name=f"y{i}")
            f = Formula("|", (Formula("&", (f, y)), Formula("&", (y, f))))
        return f

    assert ladder(80, "a") == ladder(80, "a") and ladder(80, "a") != ladder(80, "b")
