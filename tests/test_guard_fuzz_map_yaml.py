"""Fuzzing map_server YAML values: an upload of any YAML is a clear error or a map (docs/security.md).

Each key of a map YAML gets a value of about the right kind or a hostile one (a tag, NUL, a
lone surrogate, 1e308, a list where a number belongs, a nested mapping, a 20,000-character
text); the YAML is uploaded with its image as the browser uploads it
(:meth:`~eltlvis_web.session.Session.upload_map`). The answer is the opened map or a
:class:`~planner.errors.PlannerError` that says what, where and why in a bounded message.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from PIL import Image

from conftest import examples
from eltlvis_web.session import Session
from planner.errors import PlannerError

MESSAGE = 2_000
"""The longest error message: one never formats an unbounded value."""
HOSTILE = st.one_of(
    st.sampled_from([None, True, "", "<img src=x>", "a\x00b", "x" * 20_000, 1e308, -1e308, 10**30, [], {}, [[1, 2]],
                     {"a": [1, {"b": 2}]}, "0.05", "nan", ".inf", -0.0]),
    st.integers(), st.floats(), st.text(max_size=10), st.lists(st.floats(), max_size=4),
)
PLAUSIBLE = {
    "image": st.sampled_from(["room.png", "/home/robot/room.png", "other.png", "room.PNG", "..\\room.png"]),
    "resolution": st.one_of(st.floats(0.001, 1.0), st.sampled_from([0, -0.05, 1e-300, 5e-2])),
    "origin": st.lists(st.floats(-1e7, 1e7), min_size=0, max_size=4),
    "negate": st.sampled_from([0, 1, 2, -1]),
    "occupied_thresh": st.floats(-0.5, 1.5), "free_thresh": st.floats(-0.5, 1.5),
    "mode": st.sampled_from(["trinary", "scale", "raw", "Trinary", "other"]),
}
"""For each key, values of about the right kind, inside and just outside what map_server reads."""


@st.composite
def map_yaml(draw: st.DrawFn) -> bytes:
    data = {}
    for key, plausible in PLAUSIBLE.items():
        kind = draw(st.sampled_from(("plausible", "plausible", "hostile", "left out")))
        if kind != "left out":
            data[key] = draw(HOSTILE if kind == "hostile" else plausible)
    if draw(st.booleans()):
        data[draw(st.sampled_from(["extra", "Image", "resolution "]))] = draw(HOSTILE)
    return yaml.safe_dump(data, allow_unicode=True).encode("utf-8", "surrogatepass")


def room() -> bytes:
    buffer = io.BytesIO()
    Image.fromarray(np.full((30, 40), 254, dtype=np.uint8)).save(buffer, format="PNG")
    return buffer.getvalue()


@pytest.mark.slow
@settings(max_examples=examples(200), deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(map_yaml())
def test_any_uploaded_map_yaml_is_a_map_or_a_clear_error(tmp_path_factory: pytest.TempPathFactory, text: bytes) -> None:
    session = Session(workdir=Path(tmp_path_factory.mktemp("yaml")))
    try:
        stored = session.upload_map("room.png", room(), "room.yaml", text)
    except PlannerError as exc:
        assert exc.what and (exc.where or exc.why), repr(exc)
        assert len(str(exc)) <= MESSAGE, str(exc)[:200]
    else:
        assert Path(stored).is_file() and session.map is not None and session.map.resolution > 0


@pytest.mark.slow
@settings(max_examples=examples(200), deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(map_yaml())
def test_any_map_yaml_on_disk_opens_or_is_a_clear_error(tmp_path_factory: pytest.TempPathFactory, text: bytes) -> None:
    folder = Path(tmp_path_factory.mktemp("disk"))
    (folder / "room.png").write_bytes(room())
    (folder / "room.yaml").write_bytes(text)
    try:
        Session(folder / "room.yaml", autosave=False)
    except PlannerError as exc:
        assert exc.what and (exc.where or exc.why), repr(exc)
        assert len(str(exc)) <= MESSAGE, str(exc)[:200]
