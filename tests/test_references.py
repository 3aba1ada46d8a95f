"""Everything the code, docs and tests cite is in the repository or is the report.

A clone holds neither the team's working notes nor its issue tracker, so a pointer to a file
outside the tree, to a design page by a bare name, or to an issue number leads a reader nowhere.
"""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FOLDERS = ("planner", "robot_sim", "robot_link", "eltlvis_web", "tests", "bench", "docs", "scripts", "examples", "maps")
SUFFIXES = {".py", ".md", ".json", ".yaml", ".toml", ".txt"}

OUTSIDE = re.compile(r"\.\./shared|/work/|seeds/")
BARE_DESIGN_PAGE = re.compile(
    r"(?<![\w/-])(algorithms|contracts|architecture|ltlvis-language|viser-notes|exact-lasso)\.md"
)
ISSUE_NUMBER = re.compile(r"\b[Ii]ssues? #?\d+|(?:^|[\s(])#\d{1,4}(?=[\s),.:]|$)")


def files() -> list[Path]:
    found = [ROOT / "README.md", ROOT / "pyproject.toml"]
    for folder in FOLDERS:
        found += [p for p in (ROOT / folder).rglob("*") if p.suffix in SUFFIXES and p.is_file()]
    return [p for p in found if p != Path(__file__).resolve()]


def offences(pattern: re.Pattern[str], *, skip_design: bool = False) -> list[str]:
    hits = []
    for path in files():
        relative = path.relative_to(ROOT)
        if skip_design and relative.parts[:2] == ("docs", "design"):
            continue
        for number, line in enumerate(path.read_text(encoding="utf-8", errors="replace").splitlines(), 1):
            if pattern.search(line):
                hits.append(f"{relative}:{number}: {line.strip()[:120]}")
    return hits


def test_no_path_outside_the_repository() -> None:
    assert offences(OUTSIDE) == []


def test_design_pages_are_cited_by_their_path_in_docs_design() -> None:
    assert offences(BARE_DESIGN_PAGE, skip_design=True) == []


def test_no_issue_numbers() -> None:
    assert offences(ISSUE_NUMBER) == []
