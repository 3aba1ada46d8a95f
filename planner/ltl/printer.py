"""Formula → text. Placeholder-free minimal version: fully parenthesised Spot syntax.

The LTL issue replaces this with a printer that uses Spot's precedence to drop parentheses.
"""

from __future__ import annotations

from planner.ltl.formula import Formula


def to_string(f: Formula) -> str:
    """Print ``f`` in Spot syntax, fully parenthesised: ``(q0 & (F q2))``."""
    if f.op == "ap":
        return f.name
    if f.op in ("true", "false"):
        return f.op
    if len(f.args) == 1:
        return f"({f.op} {to_string(f.args[0])})"
    return f"({to_string(f.args[0])} {f.op} {to_string(f.args[1])})"
