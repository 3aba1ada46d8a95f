"""The common file model: format/version checks, located errors, atomic save, odd files."""

from __future__ import annotations

from pathlib import Path
from typing import ClassVar

import pytest
from pydantic import model_validator

from planner.io import fileformat
from planner.errors import PlannerError, SketchError
from planner.io.fileformat import FileModel, LocatedError, location


class Note(FileModel):
    FORMAT: ClassVar[str] = "eltlvis-note"
    VERSION: ClassVar[int] = 2
    ERROR: ClassVar[type[PlannerError]] = SketchError
    WHAT: ClassVar[str] = "note"

    format: str = "eltlvis-note"
    version: int = 2
    lines: tuple[str, ...] = ()
    first: int = 0

    @model_validator(mode="after")
    def _first_in_range(self) -> "Note":
        if self.lines and not 0 <= self.first < len(self.lines):
            raise LocatedError("first", f"{self.first} is not a line number (0..{len(self.lines) - 1})")
        return self


def test_location() -> None:
    assert location(("nodes", 2, "x")) == "nodes[2].x"
    assert location(("function-after[_check()]", "edges", 0)) == "edges[0]"
    assert location(()) == ""


def test_round_trip_and_atomic_save(tmp_path: Path) -> None:
    note = Note(lines=("a", "b"), first=1)
    path = tmp_path / "n.json"
    note.save(path)
    assert Note.load(path) == note
    assert path.read_text().endswith("\n")


@pytest.mark.parametrize(
    "text, where, why",
    [
        ('{"format": "x"}', "file", "wrong format: expected 'eltlvis-note', got 'x'"),
        ('{"version": 3}', "file", "version 3 is newer than this program reads (2); upgrade eltlvis"),
        ('{"version": true}', "file", "version must be a positive whole number, got True"),
        ('{"version": -1}', "file", "version must be a positive whole number, got -1"),
        ('{"lines": ["a"], "first": 4}', "first", "4 is not a line number (0..0)"),
        ('{"lines": "abc"}', "lines", "Input should be a valid tuple"),
        ('{"extra": 1}', "extra", "unknown field (not part of this format)"),
        ('"text"', "file", "expected a JSON object, got str"),
        ("{", "line 1 column 2", "not valid JSON: Expecting property name enclosed in double quotes"),
    ],
)
def test_bad_text(text: str, where: str, why: str) -> None:
    with pytest.raises(SketchError) as caught:
        Note.loads(text)
    assert (caught.value.what, caught.value.where, caught.value.why) == ("note", where, why)


def test_older_version_and_missing_fields_are_fine() -> None:
    assert Note.loads('{"version": 1}').version == 1
    assert Note.loads("{}").format == "eltlvis-note"


def test_not_utf8(tmp_path: Path) -> None:
    path = tmp_path / "n.json"
    path.write_bytes(b'{"lines": ["\xff"]}')
    with pytest.raises(SketchError, match="not UTF-8 text"):
        Note.load(path)


def test_too_large(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(fileformat, "MAX_FILE_BYTES", 4)
    path = tmp_path / "n.json"
    path.write_text("{}     ")
    with pytest.raises(SketchError, match="larger than"):
        Note.load(path)


def test_atomic_write_keeps_ordinary_permissions(tmp_path):
    """A saved file is as readable as one written with open(): mkstemp's 0600 must not leak."""
    import os
    import stat

    from planner.io.atomic import write_text_atomic

    fresh = tmp_path / "fresh.json"
    write_text_atomic(fresh, "{}")
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(fresh.stat().st_mode) == 0o666 & ~umask
    kept = tmp_path / "kept.json"
    kept.write_text("old")
    kept.chmod(0o640)
    write_text_atomic(kept, "new")
    assert stat.S_IMODE(kept.stat().st_mode) == 0o640 and kept.read_text() == "new"
