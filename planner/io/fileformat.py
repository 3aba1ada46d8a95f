"""The common shape of every file this project reads and writes (docs/design/contracts.md).

A file model is a pydantic model with ``format`` and ``version`` fields. Reading checks those
first (a wrong format or a newer version gets its own message), then validates, and turns any
validation failure into the package's :class:`~planner.errors.PlannerError` subclass with
*what* (the kind of file and its path), *where* (the field, e.g. ``nodes[2].x``) and *why*.

>>> class Note(FileModel):
...     FORMAT = "eltlvis-note"
...     format: str = "eltlvis-note"
...     version: int = 1
...     text: str
>>> Note.model_validate({"format": "eltlvis-note", "version": 1, "text": "hi"}).text
'hi'
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, ClassVar, Self

from pydantic import BaseModel, ConfigDict, ValidationError, model_validator

from planner.io.atomic import write_text_atomic
from planner.errors import PlannerError
from planner.io.reading import read_bounded

MAX_FILE_BYTES = 64 * 1024 * 1024


def location(loc: tuple[Any, ...]) -> str:
    """Pydantic's error location as a path: ``('nodes', 2, 'x')`` → ``nodes[2].x``."""
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        elif not str(part).startswith(("function-", "model-")):
            out += ("." if out else "") + str(part)
    return out


class LocatedError(ValueError):
    """A validation failure that knows its place in the file, for checks across fields.

    Raise it from a model validator: ``raise LocatedError("edges[2].v", "unknown node 'q9'")``.
    """

    def __init__(self, where: str, why: str) -> None:
        self.where = where
        self.why = why
        super().__init__(f"{where}: {why}")


def _why(error: dict[str, Any]) -> str:
    message = str(error["msg"])
    for prefix in ("Value error, ", "Assertion failed, "):
        message = message.removeprefix(prefix)
    if error.get("type") == "extra_forbidden":
        return "unknown field (not part of this format)"
    if error.get("type") == "missing":
        return "required field is missing"
    if "input" in error and error.get("type") not in ("model_type", "dict_type"):
        given = error["input"]
        if isinstance(given, float) and not math.isfinite(given):
            return f"{message} (got {given})"
    return message


class Part(BaseModel):
    """A piece of a file (a node, an edge, a cost…): immutable, and an unknown field is refused."""

    model_config = ConfigDict(extra="forbid", frozen=True)


class FileModel(Part):
    """Base of the project's file models; subclasses set ``FORMAT``, ``VERSION``, ``ERROR``."""

    FORMAT: ClassVar[str] = ""
    VERSION: ClassVar[int] = 1
    ERROR: ClassVar[type[PlannerError]] = PlannerError
    WHAT: ClassVar[str] = "file"

    @model_validator(mode="before")
    @classmethod
    def _check_format_and_version(cls, data: Any) -> Any:
        if not isinstance(data, dict):
            raise ValueError(f"expected a JSON object, got {type(data).__name__}")
        fmt = data.get("format", cls.FORMAT)
        if fmt != cls.FORMAT:
            raise ValueError(f"wrong format: expected {cls.FORMAT!r}, got {fmt!r}")
        version = data.get("version", cls.VERSION)
        if not isinstance(version, int) or isinstance(version, bool) or version < 1:
            raise ValueError(f"version must be a positive whole number, got {version!r}")
        if version > cls.VERSION:
            raise ValueError(
                f"version {version} is newer than this program reads ({cls.VERSION}); "
                "upgrade eltlvis"
            )
        return data

    @classmethod
    def model_validate(cls, obj: Any, *args: Any, what: str | None = None, **kwargs: Any) -> Self:
        """Validate ``obj``; failures raise ``cls.ERROR`` (what / where / why), never pydantic's."""
        try:
            return super().model_validate(obj, *args, **kwargs)
        except ValidationError as exc:
            first = exc.errors()[0]
            where = location(first["loc"])
            cause = first.get("ctx", {}).get("error")
            if isinstance(cause, LocatedError):
                where = ".".join(p for p in (where, cause.where) if p)
                raise cls.ERROR(what or cls.WHAT, where, cause.why) from None
            raise cls.ERROR(what or cls.WHAT, where or "file", _why(first)) from None

    @classmethod
    def loads(cls, text: str | bytes, *, what: str | None = None) -> Self:
        """Parse JSON text and validate it."""
        what = what or cls.WHAT
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise cls.ERROR(what, f"line {exc.lineno} column {exc.colno}", f"not valid JSON: {exc.msg}") from None
        except UnicodeDecodeError:
            raise cls.ERROR(what, "file", "not UTF-8 text") from None
        except RecursionError:
            raise cls.ERROR(what, "file", "nested too deeply") from None
        except ValueError as exc:  # e.g. an integer of more digits than Python converts
            raise cls.ERROR(what, "file", f"not valid JSON: {exc}") from None
        return cls.model_validate(data, what=what)

    @classmethod
    def load(cls, path: str | Path) -> Self:
        """Read and validate the file at ``path``."""
        path = Path(path)
        what = f"{cls.WHAT} {path}"
        return cls.loads(read_bounded(path, MAX_FILE_BYTES, cls.ERROR, what), what=what)

    def dumps(self) -> str:
        """The file's JSON text (indented, ``None`` fields left out)."""
        return self.model_dump_json(indent=2, exclude_none=True) + "\n"

    def save(self, path: str | Path) -> None:
        """Write the file atomically: the old file stays whole if anything fails."""
        write_text_atomic(path, self.dumps())
