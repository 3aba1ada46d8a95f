"""``eltlvis serve [MAP] [--host 127.0.0.1] [--port 8080] [--open] [--foxglove [PORT]]``: the browser
interface; ``--foxglove`` also streams the session's map, roadmap, plan and robot runs as ROS 2
topics over the Foxglove WebSocket protocol on 127.0.0.1:PORT (default 8765; docs/ros.md). That
protocol carries no token, so it listens on loopback only, whatever ``--host`` says
(docs/security.md).

The address is checked before the server starts, so that a bad one is an ``error:`` line at once:
viser would try the next port a thousand times, each time resolving the host again (and each
next port is refused too when the first one is refused for want of rights), then stop its
server thread without saying so, and a port outside 0–65535 stops that thread before it says it
is ready: either way ``serve`` waited for ever. A port that is taken is fine: viser takes the
next free one.

:func:`serve` makes the session (the bundled lab map unless told otherwise, edits kept in
:func:`data_dir`), a viser server and the binding (:class:`eltlvis_web.app.App`), prints the URL
and runs until Ctrl-C, saving the roadmap on the way out.

>>> DEFAULT_MAP.relative_to(ROOT).as_posix(), "lab" in bundled_maps()
('maps/lab/lab.yaml', True)
"""

from __future__ import annotations

import argparse
import contextlib
import errno
import os
import socket
import sys
import time
import webbrowser
from pathlib import Path
from typing import TYPE_CHECKING, Callable

from eltlvis_web.commands import ros_module
from planner.errors import PlannerError

if TYPE_CHECKING:
    from eltlvis_web.session import Session

ROOT = Path(__file__).resolve().parents[2]
BUNDLED_MAPS = ROOT / "maps"
DEFAULT_MAP = BUNDLED_MAPS / "lab" / "lab.yaml"
SAVE_DELAY = 0.5
"""Seconds after the last roadmap edit at which ``eltlvis serve`` saves the roadmap (so Ctrl-C loses nothing)."""
FOXGLOVE_PORT = 8765
MAX_PORT = 65535


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("map", nargs="?", help="map YAML or image (default: the bundled lab map)")
    parser.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1)")
    parser.add_argument("--port", type=int, default=8080,
                        help=f"port, 0 to {MAX_PORT} (default 8080; the next free one if it is taken; 0: any free one)")
    parser.add_argument("--open", action="store_true", help="open the page in a web browser")
    parser.add_argument("--foxglove", type=int, nargs="?", const=FOXGLOVE_PORT, metavar="PORT",
                        help=f"also serve the session to Foxglove on 127.0.0.1:PORT (default {FOXGLOVE_PORT})")


def check_address(host: str, port: int) -> None:
    """A ``PlannerError`` unless ``port`` is 0 to :data:`MAX_PORT` and ``host`` is an address of
    this machine on which the port may be opened (it is resolved once and the port bound, then
    let go; a port another program holds is fine).

    >>> check_address("127.0.0.1", 70000)
    Traceback (most recent call last):
    ...
    planner.errors.PlannerError: --port: 70000: a port is a whole number from 0 (any free one) to 65535
    """
    if not 0 <= port <= MAX_PORT:
        raise PlannerError("--port", str(port), f"a port is a whole number from 0 (any free one) to {MAX_PORT}")
    try:
        # "" is every address, as asyncio binds it
        family, kind, _, _, address = socket.getaddrinfo(host or None, port, type=socket.SOCK_STREAM,
                                                         flags=socket.AI_PASSIVE)[0]
        with socket.socket(family, kind) as probe:
            probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as asyncio's server
            probe.bind(address)
    except (OSError, UnicodeError) as exc:
        if getattr(exc, "errno", None) == errno.EADDRINUSE:
            return  # viser takes the next free port
        why = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        raise PlannerError("--host", f"{host[:80]!r} port {port}", f"cannot listen there: {why}") from None


def run(args: argparse.Namespace) -> int:
    check_address(args.host, args.port)
    if args.foxglove is not None and not 0 <= args.foxglove <= MAX_PORT:
        raise PlannerError("--foxglove", str(args.foxglove), f"a port is a whole number from 0 to {MAX_PORT}")
    foxglove = None
    if args.foxglove is not None:
        stream_session = ros_module("foxglove").stream_session
        foxglove = lambda session: stream_session(session, args.foxglove)  # noqa: E731
    return serve(args.map, host=args.host, port=args.port, open_browser=args.open, foxglove=foxglove)


def bundled_maps() -> dict[str, Path]:
    """The maps shipped in ``maps/<name>/<name>.yaml``, by name."""
    return {p.parent.name: p for p in sorted(BUNDLED_MAPS.glob("*/*.yaml"))}


def data_dir() -> Path:
    """Where uploaded maps (and their roadmaps) and the edits of bundled roadmaps are kept:
    ``$XDG_DATA_HOME/eltlvis``."""
    base = os.environ.get("XDG_DATA_HOME") or str(Path.home() / ".local" / "share")
    return Path(base) / "eltlvis"


def can_open_browser() -> bool:
    """Whether a graphical browser can be opened here (not over a bare SSH session or in a
    container, where Python's ``webbrowser`` would start a text browser in the terminal)."""
    return sys.platform in ("darwin", "win32") or bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def serve(map_path: str | Path | None, host: str = "127.0.0.1", port: int = 8080, open_browser: bool = False,
          foxglove: Callable[[Session], Callable[[], None]] | None = None) -> int:
    """Run the interface until Ctrl-C; prints the URL. Returns the exit code (0).

    Bound beyond loopback, the URL carries a secret token that every websocket must present.
    ``foxglove`` starts a stream of the session (:func:`robot_link.foxglove.stream_session`) and
    returns what stops it. viser and the binding are imported here, so that ``eltlvis serve
    --help`` stays quick."""
    import viser

    from eltlvis_web.app import App
    from eltlvis_web.guard import ServerGuard, page_url
    from eltlvis_web.session import Session

    session = Session(map_path if map_path is not None else DEFAULT_MAP, workdir=data_dir(), save_delay=SAVE_DELAY)
    stop_foxglove = foxglove(session) if foxglove is not None else None
    with contextlib.redirect_stdout(sys.stderr):  # viser's banner: stdout carries only the URL
        server = viser.ViserServer(host=host, port=port, verbose=False)
    token = ServerGuard.new_token(host)
    app = App(session, server, bundled_maps(), token=token)
    url = page_url(socket.gethostname() if host in ("0.0.0.0", "", "::") else host, server.get_port(), token)
    print(url, flush=True)
    if open_browser:
        if can_open_browser():
            webbrowser.open(url)
        else:
            print(f"no graphical display here: open {url} in a browser", file=sys.stderr, flush=True)
    try:
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        pass
    finally:
        session.flush()
        if stop_foxglove is not None:
            stop_foxglove()
        app.close()
        with contextlib.redirect_stdout(sys.stderr):
            server.stop()
    return 0
