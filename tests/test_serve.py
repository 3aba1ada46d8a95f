"""``eltlvis serve``: the real command, as a user starts and stops it."""

from __future__ import annotations

import re
import signal
import urllib.request
from pathlib import Path

import pytest

from conftest import start_eltlvis


@pytest.mark.slow
def test_serve_prints_a_loopback_url_answers_and_stops_cleanly_on_ctrl_c(tmp_path: Path) -> None:
    server = start_eltlvis(["serve", "--port", "0"], tmp_path)
    try:
        url = server.stdout.readline().strip()
        assert re.fullmatch(r"http://127\.0\.0\.1:\d+/", url), url
        with urllib.request.urlopen(url, timeout=10) as page:
            assert page.status == 200 and b"<html" in page.read(2000).lower()
        server.send_signal(signal.SIGINT)
        assert server.wait(timeout=15) == 0
    finally:
        if server.poll() is None:
            server.kill()
    err = server.stderr.read()
    assert "Traceback" not in err
    assert server.stdout.read() == "", "stdout carries only the URL"
