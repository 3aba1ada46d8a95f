"""Bounded reads: a file's bytes, at most a limit, without trusting what ``stat`` says.

``stat`` says 0 bytes for ``/dev/zero``, a FIFO never ends, and a file can grow between the
``stat`` and the read. :func:`read_bounded` opens the path, refuses anything but a regular
file (a folder, a device, a FIFO), and reads at most ``limit + 1`` bytes, so an oversized or
endless source is refused after reading ``limit`` bytes at most.

>>> import tempfile, os
>>> with tempfile.NamedTemporaryFile(delete=False) as f:
...     _ = f.write(b"12345")
>>> read_bounded(f.name, 10, OSError, "file")
b'12345'
>>> read_bounded(f.name, 4, ValueError, "file")
Traceback (most recent call last):
...
ValueError: ('file', 'file', 'larger than 4 bytes')
>>> os.unlink(f.name)
"""

from __future__ import annotations

import os
import stat
from pathlib import Path
from typing import Callable

CHUNK = 1 << 20


def read_bounded(path: str | Path, limit: int, error: Callable[[str, str, str], Exception], what: str) -> bytes:
    """The bytes of the regular file ``path`` (at most ``limit``); otherwise
    ``error(what, where, why)`` is raised: no such file, a folder, not a regular file,
    permission denied, or larger than ``limit``."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
    except FileNotFoundError:
        raise error(what, "", "no such file") from None
    except PermissionError:
        raise error(what, "", "permission denied") from None
    except OSError as exc:
        raise error(what, "", exc.strerror or str(exc)) from None
    mode = os.fstat(fd).st_mode
    if not stat.S_ISREG(mode):
        os.close(fd)
        raise error(what, "", "is a folder, not a file" if stat.S_ISDIR(mode) else "not a regular file (a device, pipe or socket)")
    with os.fdopen(fd, "rb", buffering=0) as f:
        parts, size = [], 0
        while size <= limit:
            try:
                part = f.read(min(CHUNK, limit + 1 - size))
            except OSError as exc:
                raise error(what, "", exc.strerror or str(exc)) from None
            if not part:
                break
            parts.append(part)
            size += len(part)
    if size > limit:
        unit = f"{limit // 2**20} MiB" if limit >= 2**20 else f"{limit} bytes"
        raise error(what, "file", f"larger than {unit}")
    return b"".join(parts)
