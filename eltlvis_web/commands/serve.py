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
"""

from __future__ import annotations

import argparse
import errno
import socket

from eltlvis_web.commands import ros_module
from planner.errors import PlannerError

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
    from eltlvis_web.app import serve

    foxglove = None
    if args.foxglove is not None:
        stream_session = ros_module("foxglove").stream_session
        foxglove = lambda session: stream_session(session, args.foxglove)  # noqa: E731
    return serve(args.map, host=args.host, port=args.port, open_browser=args.open, foxglove=foxglove)
