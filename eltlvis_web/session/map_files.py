"""Opening maps and saving roadmaps: load, upload, switch mode (leaving Roadmap mode saves).

The update functions here (``f(st, world, **arguments) -> Step``, :mod:`~eltlvis_web.session.step`)
read files but write none: opening a map is an :class:`~eltlvis_web.session.step.OpenMap` effect,
saving a :class:`~eltlvis_web.session.step.SaveRoadmap` or an
:class:`~eltlvis_web.session.step.Autosave`, which the session performs. A map that cannot be
read raises :class:`~planner.errors.MapError` and the session stays as it was.

Where a roadmap is saved (:func:`roadmap_file`): a map inside the project tree (a bundled map)
keeps the user's edits in the session's ``workdir`` (``roadmaps/`` beside ``uploads/``), so the
bundled files stay as shipped, and is opened from there when that file exists; any other map
keeps its roadmap beside it (``<map>.roadmap.json``).

>>> step = set_mode(State(), World(), "sketch")
>>> step.state.mode, step.effects
('sketch', (Autosave(), CancelStroke()))
>>> _safe_name("../../etc/my map.png")
'my_map.png'
>>> len(_safe_name("a" * 300 + ".png"))
100
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any

import yaml

from planner.io.atomic import write_bytes_atomic
from planner.errors import MapError
from planner.maps import (
    OccupancyMap,
    is_map_yaml,
    load_map as read_map,
    load_map_bytes,
    open_roadmap,
    parse_map_yaml,
    roadmap_path,
)
from planner.maps.occupancy import MapMeta
from planner.roadmap import Roadmap

from eltlvis_web.session.intents import PROJECT, SessionError
from eltlvis_web.session.state import MODES, State
from eltlvis_web.session.step import Autosave, CancelStroke, Effect, Notice, OpenMap, SaveRoadmap, Step, World, edit


IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".pgm")
"""What an uploaded map image may be named."""
MAX_NAME = 100
"""An uploaded file is stored under at most this many characters of its name (its suffix kept):
file systems refuse names of more than 255 bytes, and its roadmap's name is longer still."""


def roadmap_file(occupancy: OccupancyMap | None, workdir: Path | None) -> Path | None:
    """The file the roadmap of ``occupancy`` is saved to and opened from:
    ``workdir/roadmaps/<path in the project>`` for a map inside the project tree, else beside
    the map; ``None`` without a map or for an uploaded map that has no file."""
    if occupancy is None or occupancy.source is None:
        return None
    source = Path(occupancy.source).resolve()
    if workdir is not None and source.is_relative_to(PROJECT):
        return workdir / "roadmaps" / roadmap_path(source.relative_to(PROJECT))
    return roadmap_path(source)


def opening(path: str, workdir: Path | None, roadmap: dict[str, Any] | None = None,
            sha256: str | None = None) -> tuple[OccupancyMap, Roadmap, list[str]]:
    """Read the map at ``path`` with its roadmap file's roadmap (:func:`roadmap_file`), or with
    ``roadmap`` (a session script's record of the one it started from; ``sha256``: the map
    image's hash then), and the warnings to show."""
    occupancy = read_map(path)
    if roadmap is None:
        mine = roadmap_file(occupancy, workdir)
        started, warnings = open_roadmap(occupancy, mine if mine is not None and mine.is_file() else None)
    else:
        started, warnings = Roadmap.model_validate(roadmap, what="session's roadmap"), []
    if sha256 and sha256 != occupancy.sha256:
        warnings.append(f"map {path}: the image changed since this session was recorded (sha256 {sha256[:12]}… "
                        f"then, {occupancy.sha256[:12]}… now); replaying on the image as it is now")
    return occupancy, started, [str(w) for w in warnings]


def opened(path: str, roadmap: Roadmap) -> State:
    """The state a map opens in: its roadmap, in Sketch mode, or Roadmap mode when it has no nodes."""
    return State(map_path=path, roadmap=roadmap, mode="sketch" if roadmap.nodes else "roadmap")


def save_target(world: World) -> Path:
    """The file the open map's roadmap is saved to (:func:`roadmap_file`); ``SessionError``
    without a map, ``MapError`` for an uploaded map that has no file."""
    if world.map is None:
        raise SessionError("save roadmap", "", "there is no map to save the roadmap beside; open a map first")
    target = roadmap_file(world.map, world.workdir)
    if target is None:
        raise MapError("map", "roadmap file", "an uploaded map has no folder; give the roadmap file's path")
    return target


def roadmap_folder(workdir: Path | None, target: Path) -> None:
    """Make the folder a roadmap file ``target`` goes into; inside ``workdir`` never through a
    link (``SessionError``)."""
    if workdir is not None and target.is_relative_to(workdir):
        _data_folder(workdir, target.parent, "save roadmap")
    else:
        target.parent.mkdir(parents=True, exist_ok=True)


def load_map(st: State, world: World, path: str, roadmap: dict[str, Any] | None = None,
             sha256: str | None = None) -> Step[None]:
    """Open a map and its roadmap (:func:`roadmap_file`); with no roadmap, Roadmap mode opens.

    A session script gives the ``roadmap`` the session opened (and the image's ``sha256``
    then), so a replay starts from it whatever is on disk. The edits of the previous map are
    saved first (when autosave is on). A map that cannot be read raises ``MapError`` and
    everything stays as it was.
    """
    return Step(st, (OpenMap(str(path), roadmap, sha256),))


def set_mode(st: State, world: World, mode: str) -> Step[None]:
    """Switch to ``roadmap``, ``sketch`` or ``ltl``; leaving Roadmap mode saves the roadmap."""
    mode = mode.lower()
    if mode not in MODES:
        raise SessionError("mode", repr(mode), f"choose one of {', '.join(MODES)}")
    effects: tuple[Effect, ...] = (Autosave(),) if st.mode == "roadmap" and mode != "roadmap" else ()
    return Step(edit(st, world, mode=mode, selected=None, spec_selected=None), effects + (CancelStroke(),))


def reset_roadmap(st: State, world: World) -> Step[None]:
    """Go back to the roadmap shipped beside the map (undoable; the next save stores it as yours)."""
    if world.map is None:
        raise SessionError("reset roadmap", "", "there is no map whose roadmap to reset; open a map first")
    bundled, _ = open_roadmap(world.map)
    return Step(edit(st, world, roadmap=bundled, selected=None))


def save_roadmap(st: State, world: World) -> Step[str]:
    """Save the roadmap to :func:`roadmap_file` now (atomically); returns the file's path."""
    target = save_target(world)
    return Step(st, (SaveRoadmap(st.roadmap, target), Notice(f"roadmap saved to {target}")), str(target))


UPDATES = (load_map, set_mode, reset_roadmap, save_roadmap)
"""The map and file intents."""


def store_upload(workdir: Path | None, name: str, data: bytes, yaml_name: str | None = None,
                 yaml_text: bytes | None = None) -> Path:
    """Check an uploaded image (and its map_server YAML), store it in ``workdir``; returns the
    file to open (the YAML when there is one, else the image).

    Nothing the browser sends names a server path. The bytes are validated by
    ``planner.maps.load_map_bytes`` before anything is written. The YAML's ``image`` must be
    the uploaded image (only its base name counts: ``/home/robot/lab.pgm`` names ``lab.pgm``).
    Each upload gets its own folder, ``uploads/<hash of its bytes>/``, so no upload's name
    shadows another's image or roadmap; its YAML is stored rewritten to name only the image
    beside it. The image must be named ``.png``, ``.jpg``, ``.jpeg`` or ``.pgm`` (so no image
    is taken for a roadmap file).
    """
    if workdir is None:
        raise SessionError("upload", name, "this session has no folder for uploaded maps")
    image = _safe_name(name)
    if not image.lower().endswith(IMAGE_SUFFIXES):
        raise SessionError("upload", name, f"a map image is a {', '.join(IMAGE_SUFFIXES)} file")
    stored_yaml = None
    if yaml_text is not None:
        meta = parse_map_yaml(yaml_text, what=f"map yaml {yaml_name or 'upload'}")
        named = meta.image.replace("\\", "/").rsplit("/", 1)[-1]
        if _safe_name(named) != image:
            raise SessionError("upload", name, f"the map YAML names the image {named!r}; upload that file with it")
        stored_yaml = _map_yaml(meta, image)
    load_map_bytes(data, name=name, yaml_text=stored_yaml)
    key = hashlib.sha256(data + b"\0" + (stored_yaml or "").encode()).hexdigest()[:16]
    folder = _data_folder(workdir, workdir / "uploads" / key, "upload")
    target = folder / image
    write_bytes_atomic(target, data)
    if stored_yaml is not None:
        yaml_file = _safe_name(yaml_name or "") if is_map_yaml(yaml_name or "") else Path(image).stem + ".yaml"
        target = folder / yaml_file
        write_bytes_atomic(target, stored_yaml.encode())
    return target


def _data_folder(workdir: Path, folder: Path, what: str) -> Path:
    """``folder`` (inside ``workdir``), made if need be; ``SessionError`` at ``what`` if it or a
    folder above it is a link: nothing is written through a link out of the data folder."""
    if folder.resolve() != workdir.resolve() / folder.relative_to(workdir):
        raise SessionError(what, str(folder), f"is a link; files are stored only inside the data folder {workdir} "
                           "(remove the link)")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise SessionError(what, str(folder), exc.strerror or str(exc)) from None
    return folder


def _map_yaml(meta: MapMeta, image: str) -> str:
    """A map_server YAML of ``meta`` whose ``image`` is the file ``image`` beside it."""
    return yaml.safe_dump({
        "image": image, "resolution": meta.resolution, "origin": [meta.origin[0], meta.origin[1], 0.0],
        "negate": int(meta.negate), "occupied_thresh": meta.occupied_thresh, "free_thresh": meta.free_thresh,
        "mode": meta.mode,
    }, sort_keys=False)


def _safe_name(name: str) -> str:
    """The base name of an uploaded file, with anything but ASCII letters, digits, ``._-``
    replaced (so that its length is its size in bytes), shortened to :data:`MAX_NAME`
    characters, its suffix kept."""
    base = "".join(c if c.isascii() and c.isalnum() or c in "._-" else "_" for c in Path(name).name).lstrip(".")
    stem, suffix = base[: len(base) - len(Path(base).suffix)], Path(base).suffix[: MAX_NAME // 2]
    return (stem[: MAX_NAME - len(suffix)] + suffix) or "upload"

