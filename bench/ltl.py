"""Speed of the LTL layer: parse, print, simplify and ``holds`` per call (prints a table).

Run: ``.venv/bin/python bench/ltl.py``. Formulas are the report's experiment formulas and random
ones of 12 operators; words are random lassos over 3 propositions.
"""

from __future__ import annotations

import random
import timeit

from planner.ltl import Formula, holds, parse, simplify, to_nnf, to_string
from planner.ltl.formula import BINARY, UNARY, Prop

REPORT = ["(q0 -> X q1) & (q0 & F q2)", "q0 & G F (q1 & F q2)", "q0 && [] <> (q1 && <> q2)"]


def random_formula(rnd: random.Random, ops: int) -> Formula:
    if ops == 0:
        return Prop(rnd.choice("abc"))
    op = rnd.choice(UNARY + BINARY)
    if op in UNARY:
        return Formula(op, (random_formula(rnd, ops - 1),))
    left = rnd.randint(0, ops - 1)
    return Formula(op, (random_formula(rnd, left), random_formula(rnd, ops - 1 - left)))


def random_word(rnd: random.Random, length: int) -> list[frozenset[str]]:
    return [frozenset(p for p in "abc" if rnd.random() < 0.5) for _ in range(length)]


def per_call_us(fn, items: list) -> float:
    runs = 5
    seconds = min(timeit.repeat(lambda: [fn(*item) for item in items], number=1, repeat=runs))
    return 1e6 * seconds / len(items)


def main() -> None:
    rnd = random.Random(1)
    randoms = [random_formula(rnd, 12) for _ in range(500)]
    texts = [to_string(f) for f in randoms]
    rows = [
        ("parse, report formulas", per_call_us(parse, [(t,) for t in REPORT * 100])),
        ("parse, random 12-op formulas", per_call_us(parse, [(t,) for t in texts])),
        ("to_string, random 12-op", per_call_us(to_string, [(f,) for f in randoms])),
        ("to_nnf, random 12-op", per_call_us(to_nnf, [(f,) for f in randoms])),
        ("simplify, random 12-op", per_call_us(simplify, [(f,) for f in randoms])),
    ]
    for prefix_len, loop_len in ((2, 3), (10, 10), (100, 100)):
        pairs = [
            (f, random_word(rnd, prefix_len), random_word(rnd, loop_len)) for f in randoms[:200]
        ]
        rows.append((f"holds, random 12-op, word {prefix_len}+{loop_len}", per_call_us(holds, pairs)))
    width = max(len(name) for name, _ in rows)
    print(f"| {'operation'.ljust(width)} | µs per call |")
    print(f"|{'-' * (width + 2)}|------------:|")
    for name, us in rows:
        print(f"| {name.ljust(width)} | {us:11.1f} |")


if __name__ == "__main__":
    main()
