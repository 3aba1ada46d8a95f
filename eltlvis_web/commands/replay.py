"""``eltlvis replay SESSION.json [--out DIR] [--mcap OUT]``: run a session script headless (docs/design/contracts.md).

The script's actions are performed, in order, by the same :class:`~eltlvis_web.session.Session`
model the browser drives, with no server. Then DIR (default: ``<session stem>.out`` in the
current folder) receives, each file written atomically:

- ``roadmap.json``: the roadmap at the end (an ``eltlvis-roadmap`` file; also written at each
  ``save_roadmap`` action, so a replay writes only into DIR, never beside the map);
- ``spec.json``: the LTLvis graph, if there is one; ``formula.txt``: the specification;
- ``plan.json``: the plan, if the script planned; ``trajectory.csv``: the robot's run
  (t, x, y, θ, v, ω), if it simulated; ``execution.json`` and ``execution.csv``: the live run
  (replans, monitor, word; its trajectory), if the script has an ``execute`` action;
- ``team.json``: the team's plan, when the session planned a team;
- ``session.png``: the picture of it all (:func:`eltlvis_web.picture.session_picture`);
- ``manifest.json``: the names of these files. A replay into the folder of an earlier one
  removes the files the earlier manifest lists and this replay did not write (a stale
  ``plan.json``), and nothing else.

and a summary JSON is printed (formula, plan and its cost, nodes reached, collisions, files).

Actions are counted from 1, as a person counts them in the file: a failing action stops the
replay with ``error: action 4 (set_formula): column 5: …`` and exit code 2 (a specification that
no run satisfies: exit code 3). Nothing in DIR is removed or half-written: the files of an
earlier replay, and the roadmap a ``save_roadmap`` before the failure wrote, stay as they were.

A version 2 script starts each map from the roadmap it recorded (whatever is on disk now), and
the summary's ``notices`` say when a map image's sha256 differs from the recorded one; a version
1 script starts from the roadmap file on disk.

Paths a script opens (its ``map`` and each ``load_map``) are looked up in the script's folder,
then in the project's folder, and must lie inside one of them (also the image a map YAML
names): a script may come from someone else, so no absolute path or ``..`` leads elsewhere,
and no link: a roadmap beside the map that links outside them is refused too.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from eltlvis_web.commands import emit, ros_module
from eltlvis_web.commands.simulate import trajectory_csv
from eltlvis_web.picture import save_picture, session_picture
from eltlvis_web.session import Session, SessionError, SessionScript
from eltlvis_web.session.intents import perform as perform_actions
from planner.io.atomic import write_text_atomic
from planner.maps import is_map_yaml, read_map_yaml, roadmap_path, save_roadmap
from planner.io.reading import read_bounded

MANIFEST = "manifest.json"
"""The file in DIR that lists what the replay wrote (so the next replay replaces exactly those)."""
PROJECT_ROOT = Path(__file__).resolve().parents[2]
"""The project's folder (where ``maps/`` lives); scripts may open files inside it."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("session", help="an eltlvis-session file")
    parser.add_argument("--out", help="folder for the results (default: SESSION's stem + '.out')")
    parser.add_argument("--mcap", help="also record the session's run here as MCAP (docs/ros.md)")


def _inside(path: Path, folders: list[Path]) -> bool:
    return any(path.is_relative_to(folder) for folder in folders)


def resolve_path(name: str, script_dir: Path, where: str, root: Path = PROJECT_ROOT) -> Path:
    """The file a script names: ``name`` in the script's folder, else in the project's folder.

    The file must exist and lie inside one of these folders (after following ``..`` and links);
    else :class:`~eltlvis_web.session.SessionError` says so, at ``where``. A map YAML's image
    must lie inside them too.

    >>> import tempfile
    >>> folder = Path(tempfile.mkdtemp())
    >>> resolve_path("maps/lab/lab.yaml", folder, "map").relative_to(PROJECT_ROOT).as_posix()
    'maps/lab/lab.yaml'
    >>> resolve_path("../../etc/passwd", folder, "map")
    Traceback (most recent call last):
    ...
    eltlvis_web.session.intents.SessionError: session: map: '../../etc/passwd' lies outside the script's folder and the project's folder; a session script may only open files inside them
    """
    folders = list(dict.fromkeys([script_dir.resolve(), root.resolve()]))
    try:
        candidates = [(folder / name).resolve() for folder in folders]
        found = next((c for c in candidates if c.is_file() and _inside(c, folders)), None)
    except (OSError, ValueError) as exc:  # a NUL in it, a name longer than the file system takes
        why = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        raise SessionError("session", where, f"{name[:80]!r} is no file name here: {why}") from None
    if found is None:
        if any(not _inside(c, folders) for c in candidates):
            raise SessionError("session", where, f"{name!r} lies outside the script's folder and the project's "
                                                 "folder; a session script may only open files inside them")
        raise SessionError("session", where, f"no file {name!r} in {folders[0]} or {folders[-1]}")
    if is_map_yaml(found):
        meta, image = read_map_yaml(found)
        if not _inside(image.resolve(), folders):
            raise SessionError("session", where, f"the map YAML {name!r} names the image {meta.image!r}, which lies "
                                                 "outside the script's folder and the project's folder")
    beside = roadmap_path(found)
    if beside.is_symlink() and not _inside(beside.resolve(), folders):
        raise SessionError("session", where, f"the roadmap beside {name!r} is a link to {beside.resolve()}, outside "
                                             "the script's folder and the project's folder")
    return found


def _write_roadmap(session: Session, out: Path) -> Path:
    target = out / "roadmap.json"
    if session.map is not None:
        save_roadmap(session.state.roadmap, session.map, target)
    else:
        session.state.roadmap.save(target)
    return target


def perform(session: Session, script: SessionScript, script_dir: Path, out: Path) -> list[str]:
    """Do the script's actions on ``session`` (the session's own loop,
    :func:`eltlvis_web.session.intents.perform`); ``load_map`` opens only files
    :func:`resolve_path` allows and ``save_roadmap`` writes ``out/roadmap.json``.

    Returns the files written on the way. Raises the first failing action's error, located.
    """
    written: list[str] = []

    def load_map(path: str, roadmap: dict[str, Any] | None = None, sha256: str | None = None) -> None:
        session.load_map(str(resolve_path(str(path), script_dir, "path")), roadmap, sha256)

    def save_roadmap() -> None:
        written.append(str(_write_roadmap(session, out)))

    perform_actions(session, script.actions, {"load_map": load_map, "save_roadmap": save_roadmap})
    return written


def write_results(session: Session, out: Path) -> dict[str, str]:
    """Write the session's results into ``out`` (atomically); returns {kind: path}."""
    st = session.state
    files = {"roadmap": str(_write_roadmap(session, out))}
    if st.spec is not None:
        files["spec"] = str(out / "spec.json")
        st.spec.save(files["spec"])
    if session.formula:
        files["formula"] = str(out / "formula.txt")
        write_text_atomic(files["formula"], session.formula + "\n")
    if st.plan is not None:
        files["plan"] = str(out / "plan.json")
        st.plan.save(files["plan"])
    if st.run is not None:
        files["trajectory"] = str(out / "trajectory.csv")
        write_text_atomic(files["trajectory"], trajectory_csv(st.run.trajectory))
    if st.team_plan is not None:
        files["team"] = str(out / "team.json")
        st.team_plan.save(files["team"])
    if st.execution is not None:
        files["execution"] = str(out / "execution.json")
        write_text_atomic(files["execution"], json.dumps(st.execution.to_json(), indent=1, ensure_ascii=False) + "\n")
        files["execution_trajectory"] = str(out / "execution.csv")
        write_text_atomic(files["execution_trajectory"], trajectory_csv(st.execution.trajectory))
    files["picture"] = str(out / "session.png")
    save_picture(session_picture(session), files["picture"])
    return files


def summary(session: Session, files: dict[str, str], script_path: Path, saved: list[str]) -> dict[str, Any]:
    """What the replay printed: the specification, the plan, the robot's result, the files."""
    st = session.state
    plan, run = st.plan, st.run
    return {
        "session": str(script_path),
        "map": st.map_path,
        "actions": len(session.script().actions),
        "formula": session.formula or None,
        "plan": None if plan is None else {"start": plan.start, "prefix": plan.prefix, "suffix": plan.suffix},
        "cost": None if plan is None else plan.cost.model_dump(),
        "sketches": [list(s.match.nodes) if s.match is not None else None for s in st.sketches],
        "sketch_robots": [s.robot for s in st.sketches],
        "planned": None if run is None else list(run.planned),
        "reached": None if run is None else list(run.reached),
        "collisions": None if run is None else run.collisions,
        "finished": None if run is None else run.finished,
        "monitor": None if run is None else str(run.monitor),
        "team": _team_summary(st.team_plan, st.team_run),
        "live": None if st.execution is None else {
            "word": list(st.execution.word),
            "replans": [(round(r.time, 3), r.reason, r.stopped) for r in st.execution.replans],
            "monitor": [str(c) for c in st.execution.monitor],
        },
        "notices": list(session.notices),
        "files": files,
        "saved_during_replay": saved,
    }


def _team_summary(team: Any, run: Any) -> dict[str, Any] | None:
    if team is None:
        return None
    out: dict[str, Any] = {"allocation": team.allocation, "shares": team.shares, "cost": team.cost.model_dump(),
                           "plans": {r: {"prefix": p.prefix, "suffix": p.suffix} for r, p in team.plans.items()},
                           "sketches": {r: [[k.index, k.status, k.reason] for k in p.sketches]
                                        for r, p in team.plans.items()}}
    if run is not None:
        out["run"] = {"robot_contacts": run.robot_contacts, "wall_contacts": run.wall_contacts,
                      "finished": run.finished, "reached": {r: list(x.reached) for r, x in run.runs.items()},
                      "monitor": {r: str(x.verdict) for r, x in run.runs.items()}}
    return out


def replay(script_path: str | Path, out: str | Path | None = None, mcap: str | Path | None = None) -> dict[str, Any]:
    """Replay the session script at ``script_path`` into ``out`` (and its run into the MCAP file
    ``mcap``, :func:`robot_link.recording.state_recording`); returns the summary.

    Raises the package's errors (the first failing action's, located) and then writes nothing.
    """
    script_path = Path(script_path)
    mcap_file = ros_module("mcap_file") if mcap is not None else None
    script = SessionScript.load(script_path)
    out = Path(out) if out is not None else Path.cwd() / f"{script_path.stem}.out"
    script_dir = script_path.parent
    map_path = resolve_path(script.map, script_dir, "map") if script.map is not None else None
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise SessionError("output folder", str(out), exc.strerror or str(exc)) from None
    session = Session(map_path, autosave=False, roadmap=script.roadmap, sha256=script.sha256)
    written = perform(session, script, script_dir, out)
    files = write_results(session, out)
    if mcap_file is not None:
        st = session.state
        mcap_file.write_mcap(mcap, ros_module("recording").state_recording(
            st.roadmap, session.map, st.spec, st.plan, st.run, st.execution, st.team_run))
    files["manifest"] = str(replace_outputs(out, files))
    return {**summary(session, files, script_path, written), "mcap": None if mcap is None else str(mcap)}


def replace_outputs(out: Path, files: dict[str, str]) -> Path:
    """Write ``out/manifest.json`` (the files this replay wrote) and remove the files an earlier
    replay's manifest lists that this one did not write (a stale ``plan.json`` or
    ``trajectory.csv``). Only names of an earlier manifest, plain file names inside ``out`` that
    name a file or a link, are ever removed: nothing else in the folder is touched. Returns the
    manifest's path."""
    manifest = out / MANIFEST
    names = sorted(Path(p).name for p in files.values())
    try:
        earlier = json.loads(read_bounded(manifest, 1 << 20, SessionError, "manifest")).get("files", [])
    except (SessionError, ValueError, AttributeError, RecursionError):
        earlier = []
    for name in earlier if isinstance(earlier, list) else []:
        if isinstance(name, str) and name not in names and name != MANIFEST and name == Path(name).name:
            stale = out / name  # a file or a link (``..``, ``.`` and folders are not files: left alone)
            if stale.is_symlink() or stale.is_file():
                stale.unlink()
    write_text_atomic(manifest, json.dumps({"format": "eltlvis-replay-manifest", "version": 1, "files": names},
                                           indent=1) + "\n")
    return manifest


def run(args: argparse.Namespace) -> int:
    result = replay(args.session, args.out, args.mcap)
    emit(result)
    return 0
