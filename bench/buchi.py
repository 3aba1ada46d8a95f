"""Benchmark: LTL → Büchi translation against LTL2BA 1.3 and Spot 2.12.1, and the mission patterns.

Prints markdown tables:

1. per corpus group, every formula that the peers were measured on (``REFERENCE`` of
   ``bench/buchi_corpus.py``: LTL2BA 1.3 and Spot 2.12.1 ``ltl2tgba -B`` state counts, measured
   on 2026-12-14): our states, theirs, our cold translation time, and the TGBA (states, edges,
   acceptance sets) that the translation degeneralizes, which is the automaton an exact planner
   on generalized acceptance would use;
2. a summary per group against the goals: at most LTL2BA's states everywhere, at most Spot's on
   90 % of the formulas and never more than Spot + 2;
3. the 22 mission patterns of ``MISSIONS`` for 1 to 5 locations (states and time);
4. the rest of the corpus (``CORPUS``, no peer figures): totals and the slowest formula;
5. long flat chains of distinct propositions (``p0 & … & p999``, ``|``, and the ``F`` / ``G F``
   variants) of 100, 1,000 and 5,000 parts, and chains of 100 and 300 parts that all share a
   proposition: CPU time of one cold translation under a deadline of ``--deadline`` seconds,
   and its outcome (states, or the budget that stopped it).

Times are CPU time (``time.process_time``) of ``translate`` in-process with cold caches, best of
``--repeat`` runs (one run for the chains).

Run: ``.venv/bin/python bench/buchi.py [--repeat 3] [--deadline 60] [--chains-only]``
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from buchi_corpus import CORPUS, MISSION_PATTERNS, MISSIONS, REFERENCE  # noqa: E402

from planner.budget import BudgetError, limits  # noqa: E402
from planner.buchi.translate import clear_caches, translate, translate_tgba  # noqa: E402

CHAIN_SIZES = (100, 1000, 5000)
CHAINS = (("p{}", "&"), ("p{}", "|"), ("F p{}", "&"), ("F p{}", "|"), ("G F p{}", "&"), ("G F p{}", "|"))
"""The long chains: a part pattern over ``p0``, ``p1``, … and the operator that joins them."""
SHARED_SIZES = (100, 300)
SHARED = (("(a | p{})", "&"), ("(a & p{})", "|"))
"""Chains whose parts all share ``a``: every part is compared with every other (quadratic)."""


def timed(formula: str, repeat: int):
    best, ba = float("inf"), None
    for _ in range(repeat):
        clear_caches()
        start = time.process_time()
        ba = translate(formula)
        best = min(best, time.process_time() - start)
    return ba, best * 1000


def shown(formula: str, width: int = 70) -> str:
    text = formula if len(formula) <= width else formula[: width - 3] + "..."
    return "`" + text.replace("|", "\\|") + "`"


def reference_tables(repeat: int) -> None:
    groups: dict[str, list] = {}
    print("| group | formula | states | LTL2BA | Spot | ms | TGBA states / edges / sets |")
    print("|---|---|---:|---:|---:|---:|---|")
    for group, formula, ltl2ba, spot in REFERENCE:
        ba, ms = timed(formula, repeat)
        tgba = translate_tgba(formula)
        groups.setdefault(group, []).append((ba.num_states, ltl2ba, spot, ms))
        peer = lambda v: "–" if v is None else str(v)  # noqa: E731
        print(f"| {group} | {shown(formula)} | {ba.num_states} | {peer(ltl2ba)} | {peer(spot)} "
              f"| {ms:.1f} | {len(tgba.states)} / {len(tgba.edges)} / {tgba.num_sets} |")
    print()
    print("| group | formulas | states | LTL2BA | Spot | > LTL2BA | ≤ Spot | > Spot + 2 | slowest ms |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    every = [row for rows in groups.values() for row in rows]
    for group, rows in [*groups.items(), ("all", every)]:
        both = [r for r in rows if r[1] is not None and r[2] is not None]
        ours = sum(r[0] for r in both)
        over_ltl2ba = sum(1 for r in rows if r[1] is not None and r[0] > r[1])
        at_most_spot = sum(1 for r in rows if r[2] is not None and r[0] <= r[2])
        with_spot = sum(1 for r in rows if r[2] is not None)
        over_spot2 = sum(1 for r in rows if r[2] is not None and r[0] > r[2] + 2)
        print(f"| {group} | {len(rows)} | {ours} | {sum(r[1] for r in both)} | {sum(r[2] for r in both)} "
              f"| {over_ltl2ba} | {at_most_spot}/{with_spot} | {over_spot2} | {max(r[3] for r in rows):.0f} |")
    print()
    print("(state totals over the formulas both peers finished)")


def mission_table(repeat: int) -> None:
    print()
    print("| pattern | n=1 | n=2 | n=3 | n=4 | n=5 | slowest ms |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    results: dict[str, list] = {name: [] for name in MISSION_PATTERNS}
    for name, _, formula in MISSIONS:
        results[name].append(timed(formula, repeat))
    for name, runs in results.items():
        cells = " | ".join(str(ba.num_states) for ba, _ in runs)
        print(f"| {name} | {cells} | {max(ms for _, ms in runs):.0f} |")


def corpus_summary(repeat: int) -> None:
    total_states, total_ms, slowest = 0, 0.0, (0.0, "")
    for group, name, formula in CORPUS:
        ba, ms = timed(formula, repeat)
        total_states += ba.num_states
        total_ms += ms
        slowest = max(slowest, (ms, f"{group} {name}"))
    print()
    print(f"whole corpus, {len(CORPUS)} formulas: {total_states} states, {total_ms / 1000:.2f} s in all; "
          f"slowest: {slowest[1]} ({slowest[0]:.0f} ms)")


def chain_table(deadline: float, chains: tuple, sizes: tuple) -> None:
    print()
    print("| chain | " + " | ".join(f"n={n:,}" for n in sizes) + " |")
    print("|---|" + "---:|" * len(sizes))
    for part, op in chains:
        cells = []
        for n in sizes:
            formula = f" {op} ".join(part.format(i) for i in range(n))
            clear_caches()
            start = time.process_time()
            try:
                with limits(seconds=deadline):
                    outcome = f"{translate(formula).num_states} states"
            except BudgetError as error:
                outcome = f"budget: {error.where}" + (" (deadline)" if "longer" in error.why else "")
            cells.append(f"{time.process_time() - start:.2f} s, {outcome}")
        label = f"{part.format(0)} {op} {part.format(1)} {op} …"
        print(f"| {shown(label)} | " + " | ".join(cells) + " |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="runs per formula, the best is kept")
    parser.add_argument("--deadline", type=float, default=60.0, help="seconds for one chain (the CLI's default)")
    parser.add_argument("--chains-only", action="store_true", help="only the table of long chains")
    args = parser.parse_args()
    if not args.chains_only:
        reference_tables(args.repeat)
        mission_table(args.repeat)
        corpus_summary(args.repeat)
    chain_table(args.deadline, CHAINS, CHAIN_SIZES)
    chain_table(args.deadline, SHARED, SHARED_SIZES)


if __name__ == "__main__":
    main()
