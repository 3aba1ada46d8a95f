"""Atomic file writes: a temporary file in the same folder, then a rename.

A crash or a full disk leaves the old file as it was, never half a file. A process killed
between the two leaves its temporary file (``.<name>.<random>.tmp``); the next write of the
same file removes such orphans once they are older than :data:`ORPHAN_AGE` seconds (younger
ones may belong to a write under way in another process).

>>> import tempfile, pathlib
>>> p = pathlib.Path(tempfile.mkdtemp()) / "x.json"
>>> write_text_atomic(p, "{}")
>>> p.read_text()
'{}'
"""

from __future__ import annotations

import glob
import os
import tempfile
import time
from pathlib import Path

ORPHAN_AGE = 60.0
"""Seconds after which a temporary file of an atomic write is an orphan."""


def write_bytes_atomic(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (temporary file + ``os.replace``)."""
    path = Path(path)
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    except OSError as exc:  # named as the file asked for, not its temporary
        raise OSError(exc.errno, exc.strerror, str(path)) from None
    try:
        os.fchmod(fd, _mode_for(path))
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        raise OSError(exc.errno, exc.strerror, str(path)) from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    remove_orphans(path)


def remove_orphans(path: str | Path) -> list[Path]:
    """Remove the temporary files that killed writes of ``path`` left (older than
    :data:`ORPHAN_AGE` s); returns them."""
    path = Path(path)
    now, removed = time.time(), []
    for tmp in path.parent.glob(f".{glob.escape(path.name)}.*.tmp"):
        try:
            if now - tmp.lstat().st_mtime > ORPHAN_AGE:
                tmp.unlink()
                removed.append(tmp)
        except OSError:
            continue
    return removed


def write_text_atomic(path: str | Path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    write_bytes_atomic(path, text.encode("utf-8"))


def _mode_for(path: Path) -> int:
    """The existing file's permissions, or those a plain ``open()`` would give (umask applied).

    ``mkstemp`` creates 0600 files; without this a saved roadmap would become private.
    """
    try:
        return path.stat().st_mode & 0o777
    except FileNotFoundError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask
