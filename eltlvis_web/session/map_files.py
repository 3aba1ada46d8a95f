"""Opening maps and saving roadmaps: load, upload, switch mode (leaving Roadmap mode saves).

Mixed into :class:`~eltlvis_web.session.Session`. A map that cannot be read raises
:class:`~planner.errors.MapError` and the session stays as it was.

Where a roadmap is saved (:meth:`MapIntents.roadmap_file`): a map inside the project tree (a
bundled map) keeps the user's edits in the session's ``workdir`` (``roadmaps/`` beside
``uploads/``), so the bundled files stay as shipped, and is opened from there when that file
exists; any other map keeps its roadmap beside it (``<map>.roadmap.json``).

>>> _safe_name("../../etc/my map.png")
'my_map.png'
>>> len(_safe_name("a" * 300 + ".png"))
100
"""

from __future__ import annotations

import hashlib
import threading
from pathlib import Path
from typing import Any

import yaml

from planner.atomic import write_bytes_atomic
from planner.errors import PlannerError
from planner.maps import (
    OccupancyMap,
    is_map_yaml,
    load_map,
    load_map_bytes,
    open_roadmap,
    parse_map_yaml,
    roadmap_path,
    save_roadmap,
)
from planner.maps.occupancy import MapMeta
from planner.roadmap import Roadmap

from eltlvis_web.session.intents import PROJECT, IntentMachine, SessionError, action
from eltlvis_web.session.state import MODES, State


IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".pgm")
"""What an uploaded map image may be named."""
MAX_NAME = 100
"""An uploaded file is stored under at most this many characters of its name (its suffix kept):
file systems refuse names of more than 255 bytes, and its roadmap's name is longer still."""


class MapIntents(IntentMachine):
    """The map and file intents of a :class:`~eltlvis_web.session.Session`."""

    def roadmap_file(self, occupancy: OccupancyMap | None = None) -> Path | None:
        """The file the roadmap of ``occupancy`` (default: the open map) is saved to and opened from:
        ``workdir/roadmaps/<path in the project>`` for a map inside the project tree, else beside
        the map; ``None`` for an uploaded map that has no file."""
        occupancy = occupancy if occupancy is not None else self.map
        if occupancy is None or occupancy.source is None:
            return None
        source = Path(occupancy.source).resolve()
        if self.workdir is not None and source.is_relative_to(PROJECT):
            return self.workdir / "roadmaps" / roadmap_path(source.relative_to(PROJECT))
        return roadmap_path(source)

    def _open_map(self, path: str, roadmap: dict[str, Any] | None = None, sha256: str | None = None) -> None:
        """Open the map at ``path`` with its roadmap file's roadmap, or with ``roadmap`` (a session
        script's record of the one it started from; ``sha256``: the map image's hash then)."""
        occupancy = load_map(path)
        if roadmap is None:
            mine = self.roadmap_file(occupancy)
            started, warnings = open_roadmap(occupancy, mine if mine is not None and mine.is_file() else None)
        else:
            started, warnings = Roadmap.model_validate(roadmap, what="session's roadmap"), []
        if sha256 and sha256 != occupancy.sha256:
            warnings.append(f"map {path}: the image changed since this session was recorded (sha256 {sha256[:12]}… "
                            f"then, {occupancy.sha256[:12]}… now); replaying on the image as it is now")
        self.opened.append((started.model_dump(mode="json", exclude_none=True), occupancy.sha256))
        roadmap = started
        self.map = occupancy
        self._walls = None
        self.saved_roadmap = roadmap
        self._state = State(
            map_path=path, roadmap=roadmap, mode="sketch" if roadmap.nodes else "roadmap"
        )
        self._undo.clear()
        self._redo.clear()
        self.stroke, self.stroke_match, self._matcher = (), None, None
        for warning in warnings:
            self.notices.append(str(warning))
        for breach in self.breaches:
            self.notices.append(f"{breach.describe()}: drawn red and left out of planning")

    @action
    def load_map(self, path: str, roadmap: dict[str, Any] | None = None, sha256: str | None = None) -> None:
        """Open a map and its roadmap (:meth:`roadmap_file`); with no roadmap, Roadmap mode opens.

        A session script gives the ``roadmap`` the session opened (and the image's ``sha256``
        then), so a replay starts from it whatever is on disk. The edits of the previous map are
        saved first (when autosave is on). A map that cannot be read raises ``MapError`` and
        everything stays as it was.
        """
        load_map(path)
        self._autosave()
        self._open_map(str(path), roadmap, sha256)
        self._touch("map", "history", "notices", "no-undo")

    def upload_map(self, name: str, data: bytes, yaml_name: str | None = None, yaml_text: bytes | None = None) -> str:
        """Check an uploaded image (and its map_server YAML), store it in ``workdir``, open it.

        Nothing the browser sends names a server path. The bytes are validated by
        ``planner.maps.load_map_bytes`` before anything is written. The YAML's ``image`` must be
        the uploaded image (only its base name counts: ``/home/robot/lab.pgm`` names ``lab.pgm``).
        Each upload gets its own folder, ``uploads/<hash of its bytes>/``, so no upload's name
        shadows another's image or roadmap; its YAML is stored rewritten to name only the image
        beside it. The image must be named ``.png``, ``.jpg``, ``.jpeg`` or ``.pgm`` (so no image
        is taken for a roadmap file). The script records ``load_map`` of the stored file, which
        is returned.
        """
        with self._lock:
            if self.workdir is None:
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
            folder = _data_folder(self.workdir, self.workdir / "uploads" / key, "upload")
            target = folder / image
            write_bytes_atomic(target, data)
            if stored_yaml is not None:
                yaml_file = _safe_name(yaml_name or "") if is_map_yaml(yaml_name or "") else Path(image).stem + ".yaml"
                target = folder / yaml_file
                write_bytes_atomic(target, stored_yaml.encode())
            self.load_map(str(target))
            return str(target)

    @action
    def set_mode(self, mode: str) -> None:
        """Switch to ``roadmap``, ``sketch`` or ``ltl``; leaving Roadmap mode saves the roadmap."""
        mode = mode.lower()
        if mode not in MODES:
            raise SessionError("mode", repr(mode), f"choose one of {', '.join(MODES)}")
        if self._state.mode == "roadmap" and mode != "roadmap":
            self._autosave()
        self.cancel_stroke()
        self._set(mode=mode, selected=None, spec_selected=None)

    def _save_soon(self, changed: frozenset[str]) -> None:
        """Listener: save the roadmap ``save_delay`` s after the last edit of it (one timer, restarted)."""
        if "roadmap" not in changed or self.save_delay is None:
            return
        if self._save_timer is not None:
            self._save_timer.cancel()
        self._save_timer = threading.Timer(self.save_delay, self.flush)
        self._save_timer.daemon = True
        self._save_timer.start()

    def flush(self) -> None:
        """Save a roadmap edit that is waiting for its timer now (``eltlvis serve`` calls it on Ctrl-C)."""
        with self._lock:
            if self._save_timer is not None:
                self._save_timer.cancel()
                self._save_timer = None
            self._autosave()

    def _autosave(self) -> None:
        if not (self.autosave and self.map is not None and self.dirty):
            return
        try:
            self._save_roadmap()
        except PlannerError as exc:
            self._notice(f"the roadmap was not saved: {exc}")

    def _save_roadmap(self) -> str:
        if self.map is None:
            raise SessionError("save roadmap", "", "there is no map to save the roadmap beside; open a map first")
        target = self.roadmap_file()
        if target is not None and self.workdir is not None and target.is_relative_to(self.workdir):
            _data_folder(self.workdir, target.parent, "save roadmap")
        elif target is not None:
            target.parent.mkdir(parents=True, exist_ok=True)
        path = save_roadmap(self._state.roadmap, self.map, target)
        self.saved_roadmap = self._state.roadmap
        return str(path)

    @action
    def reset_roadmap(self) -> None:
        """Go back to the roadmap shipped beside the map (undoable; the next save stores it as yours)."""
        if self.map is None:
            raise SessionError("reset roadmap", "", "there is no map whose roadmap to reset; open a map first")
        bundled, _ = open_roadmap(self.map)
        self._set(roadmap=bundled, selected=None)

    @action
    def save_roadmap(self) -> str:
        """Save the roadmap to :meth:`roadmap_file` now (atomically); returns the file's path."""
        path = self._save_roadmap()
        self._notice(f"roadmap saved to {path}")
        return path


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

