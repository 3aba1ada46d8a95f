"""The intent machinery: every user intent is an :func:`action` of an :class:`IntentMachine`
(:func:`intent` makes one of a mode's update function).

An action is locked, rolled back when it raises (the state stays exactly as it was), recorded
for the session script, and observed: listeners get one event per intent (or per
:meth:`IntentMachine.batch`) naming the parts of the state that changed. Edits can be undone
and redone (at least :data:`UNDO_LIMIT` steps). The recorded intents make an ``eltlvis-session``
script (docs/design/contracts.md) that :meth:`IntentMachine.replay` performs again.

>>> from eltlvis_web.session import Session
>>> s = Session()
>>> seen = []
>>> _ = s.subscribe(seen.append)
>>> with s.batch():
...     s.add_node(0.0, 0.0); s.add_node(1.0, 0.0)
'q0'
'q1'
>>> len(seen), sorted(seen[-1])
(1, ['history', 'roadmap'])
>>> s.undo(); len(s.state.roadmap.nodes)
0
>>> [a["do"] for a in s.script().actions]
['add_node', 'add_node', 'undo']
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
import threading
import typing
from collections import deque
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Callable, ClassVar, Iterator, Literal, Mapping

from pydantic import Field, TypeAdapter, ValidationError

from planner.budget import BudgetError
from planner.errors import NoPlanError, PlannerError
from planner.io.fileformat import FileModel

from eltlvis_web.session.state import State

UNDO_LIMIT = 100
"""Undo keeps this many steps (at least 50)."""

Listener = Callable[[frozenset[str]], None]

NOT_UNDO_STEPS = frozenset({"mode", "selected", "spec_selected", "pattern_pick", "plan", "run", "robot_pick",
                            "team_plan", "team_run", "execution"})
"""Changes that alone do not make an undo step (navigation and computed results)."""


class SessionError(PlannerError):
    """A session script or an intent that makes no sense (unknown action, wrong mode…)."""


class SessionScript(FileModel):
    """An ``eltlvis-session`` file: the starting map and the intents, in order (docs/design/contracts.md)."""

    FORMAT: ClassVar[str] = "eltlvis-session"
    ERROR: ClassVar[type[PlannerError]] = SessionError
    WHAT: ClassVar[str] = "session"

    VERSION: ClassVar[int] = 2

    format: Literal["eltlvis-session"] = "eltlvis-session"
    version: int = 2
    map: str | None = None
    roadmap: dict[str, Any] | None = None
    """Version 2: the roadmap the session started from on ``map`` (an ``eltlvis-roadmap``); replay
    starts from it whatever is on disk. Absent (version 1): the roadmap file on disk."""
    sha256: str | None = None
    """Version 2: the sha256 of ``map``'s image then; replay notes a different image."""
    actions: list[dict[str, Any]] = Field(default_factory=list)


PROJECT = Path(__file__).resolve().parents[2]
"""The project tree: the bundled maps are under it, and the interface writes nothing there."""


def portable(path: str) -> str:
    """A map path for a session script: relative to the project when the map is inside it (so
    the script replays wherever it is kept), else as it is.

    >>> portable(str(PROJECT / "maps" / "lab" / "lab.yaml"))
    'maps/lab/lab.yaml'
    """
    resolved = Path(path).resolve()
    return resolved.relative_to(PROJECT).as_posix() if resolved.is_relative_to(PROJECT) else path


ACTIONS: dict[str, Callable[..., Any]] = {}
"""Every recordable intent by name (what a session script's ``"do"`` may say)."""


def _jsonable(value: Any) -> Any:
    if isinstance(value, (tuple, list)):
        return [_jsonable(v) for v in value]
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if hasattr(value, "tolist"):
        return value.tolist()
    return value


def action(method: Callable[..., Any]) -> Callable[..., Any]:
    """Make ``method`` a user intent: locked, recorded, rolled back on error, observed."""
    signature = inspect.signature(method)
    ACTIONS[method.__name__] = method

    @functools.wraps(method)
    def intent(self: "IntentMachine", *args: Any, **kwargs: Any) -> Any:
        with self._lock:
            outermost = self._depth == 0
            before = self._state
            self._depth += 1
            try:
                with self.batch():
                    result = method(self, *args, **kwargs)
            except BaseException:
                self._depth -= 1
                if outermost:
                    self._state = before
                raise
            self._depth -= 1
            if outermost:
                bound = signature.bind(self, *args, **kwargs)
                record = {"do": method.__name__}
                record.update({k: _jsonable(v) for k, v in list(bound.arguments.items())[1:]})
                self._actions.append(record)
            return result

    return intent


def intent(update: Callable[..., Any]) -> Callable[..., Any]:
    """The :func:`action` method of an update function ``update(st, world, **arguments) -> Step``
    (:mod:`~eltlvis_web.session.step`): it takes the update's arguments after ``st`` and ``world``,
    has the session dispatch the intent record ``{"do": name, **arguments}`` (the arguments given,
    as a script records them) and returns the step's result.

    >>> from eltlvis_web.session import Session
    >>> str(inspect.signature(Session.add_node))
    '(self, x: float, y: float, id: str | None = None) -> str'
    """
    name = update.__name__
    hints = typing.get_type_hints(update)
    parameters = [p.replace(annotation=hints.get(p.name, p.annotation))
                  for p in list(inspect.signature(update).parameters.values())[2:]]
    (result,) = typing.get_args(hints["return"])  # Step[result]
    signature = inspect.Signature([inspect.Parameter("self", inspect.Parameter.POSITIONAL_OR_KEYWORD), *parameters],
                                  return_annotation=None if result is type(None) else result)

    def method(self: Any, *args: Any, **kwargs: Any) -> Any:
        arguments = list(signature.bind(self, *args, **kwargs).arguments.items())[1:]
        return self._dispatch({"do": name, **dict(arguments)})

    method.__name__ = method.__qualname__ = name
    method.__module__, method.__doc__ = update.__module__, update.__doc__
    method.__annotations__ = {p.name: p.annotation for p in parameters} | {"return": signature.return_annotation}
    vars(method)["__signature__"] = signature
    return action(method)


class IntentMachine:
    """A :class:`State` changed only by :func:`action` s: observers, batches, undo/redo, scripts."""

    def __init__(self) -> None:
        self._lock = threading.RLock()
        self._state = State()
        self._depth = 0
        self._batch = 0
        self._batch_before = self._state
        self._listeners: list[Listener] = []
        self._undo: deque[State] = deque(maxlen=UNDO_LIMIT)
        self._redo: list[State] = []
        self._actions: list[dict[str, Any]] = []
        self._extra: set[str] = set()
        self.start_map: str | None = None
        """The map the session opened first (a script's ``map``)."""
        self.opened: list[tuple[dict[str, Any], str]] = []
        """(roadmap, image sha256) each map was opened with, in order: what a script records."""

    @property
    def state(self) -> State:
        """The current state (immutable)."""
        return self._state

    @property
    def can_undo(self) -> bool:
        return bool(self._undo)

    @property
    def can_redo(self) -> bool:
        return bool(self._redo)

    # ------------------------------------------------------------------ observing, batching

    def subscribe(self, listener: Listener) -> Callable[[], None]:
        """Call ``listener(changed)`` after every intent; returns a function that unsubscribes.

        ``changed`` names :class:`State` fields, plus ``"map"`` (a new map image),
        ``"stroke"`` (the live stroke), ``"notices"`` and ``"history"`` (undo/redo availability).
        """
        self._listeners.append(listener)
        return lambda: self._listeners.remove(listener)

    @contextmanager
    def batch(self) -> Iterator[None]:
        """Group intents: observers hear once and undo takes the whole group back in one step."""
        with self._lock:
            if self._batch == 0:
                self._batch_before = self._state
                self._extra = set()
            self._batch += 1
            try:
                yield
            finally:
                self._batch -= 1
                if self._batch == 0:
                    self._commit(self._batch_before)

    def _commit(self, before: State) -> None:
        changed = {f.name for f in dataclasses.fields(State) if getattr(before, f.name) is not getattr(self._state, f.name)}
        # A new robot run is a change (a run holds numpy arrays, which have no single equality).
        changed = {name for name in changed
                   if name in ("run", "team_run", "execution") or getattr(before, name) != getattr(self._state, name)}
        edited = changed - NOT_UNDO_STEPS
        changed |= self._extra
        if edited and "no-undo" not in self._extra:
            self._undo.append(before)
            self._redo.clear()
            changed.add("history")
        changed.discard("no-undo")
        if "map_path" in changed:
            changed.add("map")
        if changed:
            self._emit(frozenset(changed))

    def _emit(self, changed: frozenset[str]) -> None:
        for listener in list(self._listeners):
            listener(changed)

    def _touch(self, *names: str) -> None:
        """Report changes that are not State fields (map, stroke, notices) with this intent."""
        if self._batch:
            self._extra.update(names)
        else:
            self._emit(frozenset(names))

    # ------------------------------------------------------------------ undo / redo

    @action
    def undo(self) -> None:
        """Take the last edit back (the mode stays)."""
        if not self._undo:
            raise SessionError("undo", "", "nothing to undo")
        self._redo.append(self._state)
        self._state = dataclasses.replace(self._undo.pop(), mode=self._state.mode)
        self._extra.update({"no-undo", "history"})

    @action
    def redo(self) -> None:
        """Do the last undone edit again."""
        if not self._redo:
            raise SessionError("redo", "", "nothing to redo")
        self._undo.append(self._state)
        self._state = dataclasses.replace(self._redo.pop(), mode=self._state.mode)
        self._extra.update({"no-undo", "history"})

    # ------------------------------------------------------------------ scripts

    def script(self) -> SessionScript:
        """The session so far as an ``eltlvis-session`` script (docs/design/contracts.md), self-contained:
        the roadmap (and image sha256) each map was opened with, map paths inside the project
        relative to it."""
        with self._lock:
            opened = iter(self.opened)
            start: dict[str, Any] = {}
            if self.start_map is not None:
                roadmap, sha256 = next(opened)
                start = {"map": portable(self.start_map), "roadmap": roadmap, "sha256": sha256}
            actions = []
            for record in self._actions:
                record = dict(record)
                if record["do"] == "load_map":
                    roadmap, sha256 = next(opened)
                    record.update(path=portable(record["path"]), roadmap=roadmap, sha256=sha256)
                actions.append(record)
            return SessionScript(actions=actions, **start)

    @classmethod
    def replay(cls, script: SessionScript | dict[str, Any], **options: Any) -> Any:
        """A new session (``cls(script.map, **options)``) that performs the script's intents.

        A failing action raises as :func:`perform` says (``action N (name): where: why``).
        """
        if not isinstance(script, SessionScript):
            script = SessionScript.model_validate(script)
        session = cls(script.map, roadmap=script.roadmap, sha256=script.sha256, **options)  # type: ignore[call-arg]
        perform(session, script.actions)
        return session


MAX_NUMBER = 1e9
"""The largest magnitude of a number in a session script (coordinates, settings, a seed)."""
MAX_TEXT = 10_000
"""The longest text in a session script, as in the panel's text fields (a formula, a label)."""


@functools.lru_cache(maxsize=None)
def _adapters(name: str) -> dict[str, TypeAdapter]:
    hints = typing.get_type_hints(ACTIONS[name])
    return {p: TypeAdapter(hints[p]) for p in inspect.signature(ACTIONS[name]).parameters if p in hints}


def _out_of_bounds(value: Any) -> str:
    """Why ``value`` (or a value in it) is too large for a script ("" when none is)."""
    if isinstance(value, str) and len(value) > MAX_TEXT:
        return f"a text is at most {MAX_TEXT:,} characters long, got {len(value):,}"
    if isinstance(value, (int, float)) and not isinstance(value, bool) and not abs(value) <= MAX_NUMBER:  # NaN too
        return f"numbers must be finite and at most {MAX_NUMBER:g} in size"
    if isinstance(value, (list, tuple)):
        return next((why for why in map(_out_of_bounds, value) if why), "")
    return ""


def check_arguments(name: str, args: dict[str, Any], what: str) -> dict[str, Any]:
    """A script action's arguments checked against the intent's types, strictly (the session
    model of a script is its methods' signatures): ``"0"`` is not an index, ``"abc"`` not a list
    of propositions, ``true`` not a number of loops; numbers are finite and at most
    :data:`MAX_NUMBER`, texts at most :data:`MAX_TEXT` long. Returns the validated arguments;
    raises ``SessionError`` at ``what``.

    >>> check_arguments("remove_sketch", {"index": "0"}, "action 1 (remove_sketch)")
    Traceback (most recent call last):
    ...
    eltlvis_web.session.intents.SessionError: action 1 (remove_sketch): index: must be a whole number, got '0'
    """
    adapters, out = _adapters(name), {}
    for key, value in args.items():
        adapter = adapters.get(key)
        if adapter is None:
            out[key] = value
            continue
        try:
            checked = adapter.validate_python(value, strict=True)
        except ValidationError as exc:
            kind = exc.errors()[0]["type"]
            want = {"int_type": "a whole number", "float_type": "a number", "string_type": "a text",
                    "list_type": "a list", "bool_type": "true or false"}.get(kind, exc.errors()[0]["msg"].lower())
            raise SessionError(what, key, f"must be {want}, got {str(value)[:40]!r}") from None
        why = _out_of_bounds(checked)
        if why:
            raise SessionError(what, key, why)
        out[key] = checked
    return out


def perform(
    session: IntentMachine, actions: list[dict[str, Any]], handlers: Mapping[str, Callable[..., Any]] | None = None
) -> None:
    """Do a script's actions on ``session`` in order; ``handlers[name](**arguments)``, when given,
    is done instead of the intent ``name`` (``eltlvis replay`` saves the roadmap elsewhere).

    Actions are counted from 1, as a person counts them in the file. An unknown intent or bad
    arguments raise ``SessionError`` at ``action N``; an intent that fails raises its error
    located as ``action N (name)`` (a ``NoPlanError`` stays one; a budget error keeps its
    ``budget: <kind>``).

    >>> from eltlvis_web.session import Session
    >>> perform(Session(), [{"do": "add_node", "x": 0, "y": 0}, {"do": "remove_node", "id": "q7"}])
    Traceback (most recent call last):
    ...
    eltlvis_web.session.intents.SessionError: action 2 (remove_node): node 'q7': no such node
    """
    handlers = handlers or {}
    for number, record in enumerate(actions, start=1):
        name = record.get("do")
        if not isinstance(name, str) or name not in ACTIONS:
            raise SessionError(f"action {number}", "do", f"unknown action {name!r}; known: {', '.join(sorted(ACTIONS))}")
        args = {k: v for k, v in record.items() if k != "do"}
        try:
            inspect.signature(ACTIONS[name]).bind(session, **args)
        except TypeError as exc:
            raise SessionError(f"action {number} ({name})", "", str(exc)) from None
        args = check_arguments(name, args, f"action {number} ({name})")
        try:
            handlers.get(name, getattr(session, name))(**args)
        except PlannerError as exc:
            what = f"action {number} ({name})"
            if isinstance(exc, NoPlanError):
                raise NoPlanError(exc.why, what) from exc
            if isinstance(exc, BudgetError):
                raise SessionError(what, f"budget: {exc.where}", exc.why) from exc
            raise SessionError(what, exc.where, exc.why or exc.what) from exc
