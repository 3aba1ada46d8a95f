"""``eltlvis simulate``: metrics JSON, the roadmap's own map by default, CSV trajectory, errors."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from eltlvis_web.cli import main
from planner.planning.plan import Cost, Plan

LAB = Path(__file__).resolve().parent.parent / "maps" / "lab"


@pytest.fixture()
def lab(tmp_path: Path) -> Path:
    for name in ("lab.yaml", "lab.pgm", "lab.roadmap.json"):
        shutil.copy(LAB / name, tmp_path / name)
    Plan(formula="q0 && F q2", start="q0", prefix=["q0", "q1", "q3"], suffix=["q2"],
         cost=Cost(prefix=0, suffix=0, total=0)).save(tmp_path / "plan.json")
    return tmp_path


def test_simulate_prints_metrics_and_writes_the_trajectory(lab: Path, capsys) -> None:
    out = lab / "run.csv"
    assert main(["simulate", str(lab / "lab.roadmap.json"), str(lab / "plan.json"), "--trajectory", str(out)]) == 0
    metrics = json.loads(capsys.readouterr().out)
    assert metrics["reached"] == ["q0", "q1", "q3", "q2", "q2"] and metrics["collisions"] == 0
    assert metrics["monitor"] == {"satisfied": True, "step": None, "verdict": "satisfied so far"}
    assert metrics["map"].endswith("lab.yaml") and metrics["realtime_factor"] > 1
    assert out.read_text().splitlines()[0] == "t,x,y,theta,v,omega"
    rows = np.loadtxt(out, delimiter=",", skiprows=1)
    assert rows.shape[1] == 6 and rows[-1, 0] == pytest.approx(metrics["duration"], abs=1e-4)
    assert list(lab.glob(".run.csv*")) == []  # no temporary file left behind


def test_an_explicit_map_overrides_and_a_bare_graph_has_no_walls(lab: Path, capsys) -> None:
    bare = json.loads((lab / "lab.roadmap.json").read_text())
    bare.pop("map")
    (lab / "bare.json").write_text(json.dumps(bare))
    assert main(["simulate", str(lab / "bare.json"), str(lab / "plan.json"), "--loops", "2"]) == 0
    metrics = json.loads(capsys.readouterr().out)
    assert metrics["map"] is None and metrics["loops"] == 2
    assert main(["simulate", str(lab / "bare.json"), str(lab / "plan.json"), "--map", str(lab / "lab.yaml")]) == 0
    assert json.loads(capsys.readouterr().out)["map"].endswith("lab.yaml")


@pytest.mark.parametrize("change, message", [
    ({"prefix": ["q0", "q9"]}, "plan prefix[1]: node 'q9' is not in the roadmap"),
    ({"suffix": []}, "plan"),
])
def test_bad_plans_are_reported_what_where_why(lab: Path, capsys, change, message) -> None:
    data = json.loads((lab / "plan.json").read_text()) | change
    (lab / "plan.json").write_text(json.dumps(data))
    assert main(["simulate", str(lab / "lab.roadmap.json"), str(lab / "plan.json")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and message in err and "Traceback" not in err


def test_bad_loops_and_missing_map_image(lab: Path, capsys) -> None:
    assert main(["simulate", str(lab / "lab.roadmap.json"), str(lab / "plan.json"), "--loops", "0"]) == 2
    assert "loops" in capsys.readouterr().err
    (lab / "lab.yaml").unlink()
    (lab / "lab.pgm").unlink()
    assert main(["simulate", str(lab / "lab.roadmap.json"), str(lab / "plan.json")]) == 2
    assert "no map image" in capsys.readouterr().err
