"""``eltlvis serve [MAP] [--host 127.0.0.1] [--port 8080] [--open]``: the browser interface."""

from __future__ import annotations

import argparse


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("map", nargs="?", help="map YAML or image (default: the bundled lab map)")
    parser.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1)")
    parser.add_argument("--port", type=int, default=8080, help="port (default 8080)")
    parser.add_argument("--open", action="store_true", help="open the page in a web browser")


def run(args: argparse.Namespace) -> int:
    from eltlvis_web.app import serve

    return serve(args.map, host=args.host, port=args.port, open_browser=args.open)
