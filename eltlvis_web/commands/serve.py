"""``eltlvis serve [MAP] [--host 127.0.0.1] [--port 8080] [--open] [--foxglove [PORT]]``: the browser
interface; ``--foxglove`` also streams the session's map, roadmap, plan and robot runs as ROS 2
topics over the Foxglove WebSocket protocol on 127.0.0.1:PORT (default 8765; docs/ros.md). That
protocol carries no token, so it listens on loopback only, whatever ``--host`` says
(docs/security.md)."""

from __future__ import annotations

import argparse

from eltlvis_web.commands import ros_module

FOXGLOVE_PORT = 8765


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("map", nargs="?", help="map YAML or image (default: the bundled lab map)")
    parser.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1)")
    parser.add_argument("--port", type=int, default=8080, help="port (default 8080)")
    parser.add_argument("--open", action="store_true", help="open the page in a web browser")
    parser.add_argument("--foxglove", type=int, nargs="?", const=FOXGLOVE_PORT, metavar="PORT",
                        help=f"also serve the session to Foxglove on 127.0.0.1:PORT (default {FOXGLOVE_PORT})")


def run(args: argparse.Namespace) -> int:
    from eltlvis_web.app import serve

    foxglove = None
    if args.foxglove is not None:
        stream_session = ros_module("foxglove").stream_session
        foxglove = lambda session: stream_session(session, args.foxglove)  # noqa: E731
    return serve(args.map, host=args.host, port=args.port, open_browser=args.open, foxglove=foxglove)
