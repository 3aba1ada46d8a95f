"""The docked control panel ("Panel"): its widgets, and what they show.

The panel holds no application state: every widget either calls one session intent through
``act`` or shows a part of the session's state in :meth:`Panel.refresh`. Values set from Python
fire the widgets' own callbacks with ``client=None``; those are ignored, so a refresh never loops
back into the session (docs/design/viser-notes.md).

What a student reads at a glance (docs/interface.md):

- an error stays in the panel, in red, right under the control that caused it, until an intent
  of that part succeeds or its cause changes (:data:`SECTION` says which part each intent
  belongs to); notifications (toasts) are only for success;
- an editor shows the current selection or nothing: with no node or edge selected its fields
  are hidden, never greyed with an old value; choices name LTLvis nodes by their labels;
- five tabs keep Plan and Run one click away in every mode: Edit, Plan & run, View, Files and
  Robots (:mod:`eltlvis_web.team_panel`); the panel's texts are :mod:`eltlvis_web.panel_text`'s.

>>> SECTION["plan"], SECTION["remove_sketch"], SECTION["load_map"]
('plan', 'sketch', 'files')
"""

from __future__ import annotations

import html
from pathlib import Path
from typing import Any, Callable

import viser

from eltlvis_web.markup import as_text
from eltlvis_web.panel_text import (HINTS, TERMS, breaches_text, edge_choices, error_html, from_user, legend_html,
                                    live_text, node_text, plan_text, run_text, set_values, sketch_list, spec_text,
                                    status_text)
from eltlvis_web.patterns_panel import PatternsControl
from eltlvis_web.scene import SceneView
from eltlvis_web.session import Session
from eltlvis_web.session.roadmap_mode import SPACING_RANGE
from eltlvis_web.team_panel import TeamControl
from planner.ltlvis import SLOTS, complete_label, next_choices
from planner.maps import default_spacing
from planner.maps.clearance import DEFAULT_CLEARANCE, roadmap_clearance

MODE_NAMES = {"roadmap": "Roadmap", "sketch": "Sketch", "ltl": "LTL"}
EPSILON = "ε"
PICK_EDGE = "(pick an edge)"
NO_SKETCH = "-"

SECTION: dict[str, str] = {
    **dict.fromkeys(("add_node", "move_node", "remove_node", "rename_node", "set_node_props", "set_start",
                     "toggle_edge", "auto_roadmap", "save_roadmap", "reset_roadmap", "set_clearance", "select"), "roadmap"),
    **dict.fromkeys(("begin_stroke", "extend_stroke", "end_stroke", "sketch", "remove_sketch",
                     "clear_sketches", "set_sketch_settings"), "sketch"),
    **dict.fromkeys(("add_spec_node", "move_spec_node", "set_spec_node", "remove_spec_node", "add_spec_edge",
                     "remove_spec_edge", "set_edge_ops", "select_spec_node", "select_spec_edge",
                     "default_spec", "drag"), "ltl"),
    "set_formula": "formula",
    "plan": "plan",
    "simulate": "run",
    **dict.fromkeys(("load_map", "upload_map", "upload"), "files"),
}
"""The part of the panel whose error line shows an intent's error (others: the top line)."""
LAYERS = {
    "map": "Map", "roadmap": "Roadmap", "sketches": "Sketches and samples p⁰", "bmp": "Best matching paths",
    "spec": "LTLvis graph", "plan": "Plan", "trail": "Robot trail",
}
"""The layer toggles of the View tab: scene layer → label."""

Act = Callable[..., Any]


def _op(value: str | None) -> str:
    return EPSILON if value is None else value


def _unop(text: str) -> str | None:
    return None if text == EPSILON else text


class Panel:
    """All widgets of the control panel, docked to the right (``view`` and ``drawn``, a robot's
    drawn radius, are for the Robots tab, which plays the team's run)."""

    def __init__(self, server: viser.ViserServer, session: Session, act: Act, maps: dict[str, Path],
                 actions: dict[str, Callable[..., Any]], view: SceneView, drawn: Callable[[float], float]) -> None:
        self.session = session
        self.actions = actions
        """The binding's buttons by name; ``actions["do"](client, intent, *args)`` does an intent at
        once (on the job thread) and returns its result or ``False``, where ``act`` queues it."""
        self.gui = gui = server.gui
        self.maps = dict(maps)
        self.refused_formula = ""
        """The typed formula the session refused, while the field still shows it."""
        gui.configure_theme(control_width="large", show_share_button=False, brand_color=(40, 70, 160))
        gui.main_panel.dock_right()
        gui.set_panel_label("E-LTLvis")

        self.mode = gui.add_dropdown("Mode", tuple(MODE_NAMES.values()), initial_value="Roadmap",
                                     hint="Roadmap: draw the robot's graph. Sketch: draw preferred paths. LTL: build the specification.")
        self.status = gui.add_markdown("")
        self.history = gui.add_button_group("Edit", ("Undo", "Redo"))
        self.errors: dict[str, Any] = {"top": gui.add_html("")}
        self.notice = gui.add_markdown("", visible=False)
        self.busy = gui.add_markdown("", visible=False)
        self.busy_bar = gui.add_progress_bar(0.0, animated=True, visible=False)
        self.cancel = gui.add_button("Cancel", color="red", visible=False, hint="stop the planning or other long work under way")
        self.tabs = gui.add_tab_group()

        with self.tabs.add_tab("Edit"):
            self.hint = gui.add_markdown("")
            with gui.add_folder("Roadmap") as self.roadmap_folder:
                self.selected = gui.add_markdown("")
                self.node_id = gui.add_text("Id", "", hint="letters, digits and _, starting with a letter")
                self.node_props = gui.add_text("Propositions", "", hint="the propositions true at this node, separated by spaces")
                self.apply_node = gui.add_button("Apply id and propositions")
                self.node_buttons = gui.add_button_group("Node", ("Make start", "Delete"))
                self.spacing = gui.add_number("Grid spacing (m)", 0.5, min=SPACING_RANGE[0], max=SPACING_RANGE[1], step=0.05,
                                              hint="at most this far from a node; starts at the auto roadmap's own "
                                                   "spacing for this map's free space")
                self.clearance = gui.add_number("Clearance (m)", DEFAULT_CLEARANCE, min=0.0, max=5.0, step=0.01,
                                                hint="the robot's radius (0.17 m) plus a margin: nodes and edges "
                                                     "closer to an obstacle are refused, or drawn red and left out of planning")
                self.breaches = gui.add_markdown("")
                self.auto = gui.add_button("Auto roadmap", hint="replace the roadmap by one that covers the free space")
                self.save = gui.add_button("Save roadmap", hint="save the roadmap now (it is also saved after each edit): "
                                                                "beside your map, or in your data folder for a bundled map")
                self.reset = gui.add_button("Reset to the bundled roadmap",
                                            hint="go back to the roadmap shipped with this map (undo brings your edits back)")
                self.errors["roadmap"] = gui.add_html("")

            with gui.add_folder("Sketch") as self.sketch_folder:
                self.distance = gui.add_slider("d_m (m)", 0.01, 2.0, 0.01, 0.2,
                                               hint="d_m: the spacing of the samples p⁰ along a stroke; 0.01 = automatic (half the median edge)")
                self.angle = gui.add_slider("θ_m (°)", 5, 90, 1, 30,
                                            hint="θ_m: where the stroke turns more than this, a sample is kept even closer than d_m")
                self.terms = gui.add_markdown(TERMS)
                self.sketch_list = gui.add_markdown("")
                self.sketch_pick = gui.add_dropdown("Sketch", (NO_SKETCH,))
                self.sketch_buttons = gui.add_button_group("Sketches", ("Delete", "Clear all"))
                self.errors["sketch"] = gui.add_html("")

            with gui.add_folder("LTL") as self.ltl_folder:
                self.spec_selected = gui.add_markdown("")
                self.spec_label = gui.add_text("Label", "", hint="a proposition such as q1, or a formula")
                self.spec_color = gui.add_dropdown("Colour", ("green", "red"))
                self.spec_buttons = gui.add_button_group("Graph node", ("Apply label", "Make start", "Delete"))
                self.edge_pick = gui.add_dropdown("Edge", (PICK_EDGE,))
                self.slots = {slot: gui.add_dropdown(slot.upper(), (EPSILON,)) for slot in SLOTS}
                self.edge_delete = gui.add_button("Delete edge")
                self.errors["ltl"] = gui.add_html("")
                self.default = gui.add_button("Default specification from the sketches")
                self.typed = gui.add_text("Typed formula", "", hint="e.g. G F q1 & G F q3 & G !q2; replaces the graph's formula")
                self.errors["formula"] = gui.add_html("")
                self.formula_buttons = gui.add_button_group("Formula", ("Use typed formula", "Use the graph"))
            self.patterns = PatternsControl(gui, session)

        with self.tabs.add_tab("Plan & run"):
            self.plan = gui.add_button("Plan", color="green", hint="the cheapest run that satisfies the specification and follows the sketches")
            self.errors["plan"] = gui.add_html("")
            self.plan_text = gui.add_markdown("No plan yet.")
            self.automaton = gui.add_html("")
            self.loops = gui.add_number("Loops", 2, min=1, max=100, step=1, hint="how many times the robot drives the suffix")
            self.speed = gui.add_slider("Speed ×", 0.25, 8.0, 0.25, 1.0)
            self.run = gui.add_button("Run robot", color="blue")
            self.errors["run"] = gui.add_html("")
            self.run_buttons = gui.add_button_group("Robot", ("Pause", "Resume", "Reset"))
            self.live = gui.add_button_group("Live", ("Run live", "Hold live", "End live"),
                                             hint="drive the specification live: click an edge to close or open its door, "
                                                  "click the map to drop a box, drag the robot to push it; "
                                                  "Run live again resumes a held live run")
            self.live_text = gui.add_markdown("")
            self.progress = gui.add_progress_bar(0.0)
            self.spec_progress = gui.add_html("")
            self.plot = gui.add_html("", visible=False)
            self.time = gui.add_slider("Time (s)", 0.0, 1.0, 0.05, 0.0, visible=False,
                                       hint="the time cursor of the speed plot: drag to scrub the run")
            self.run_text = gui.add_markdown("")

        with self.tabs.add_tab("View"):
            self.layers = {key: gui.add_checkbox(label, True) for key, label in LAYERS.items()}
            self.legend = gui.add_html(legend_html())

        with self.tabs.add_tab("Files"):
            self.map_pick = gui.add_dropdown("Open map", tuple(self.maps) or ("-",), hint="the bundled maps and every map uploaded")
            self.upload = gui.add_upload_button("Upload map", hint="a PNG/JPEG/PGM image, or a map_server YAML and then its image (≤ 20 MB)",
                                                mime_type="image/*,.pgm,.yaml,.yml")
            self.pending = gui.add_markdown("", visible=False)
            self.pending_cancel = gui.add_button("Cancel the YAML", visible=False)
            self.errors["files"] = gui.add_html("")
            self.download_session = gui.add_button("Download session", hint="everything you did, as a replayable eltlvis-session file")
            self.download_roadmap = gui.add_button("Download roadmap")
            self.export_picture = gui.add_button("Export picture", hint="the map with roadmap, sketches, graph, plan and robot trail as a PNG (what eltlvis replay draws)")

        with self.tabs.add_tab("Robots"):
            self.team = TeamControl(server, session, view, drawn, lambda: float(self.speed.value))

        self._bind(act, actions)

    # ------------------------------------------------------------------ errors

    def show_error(self, section: str, text: str) -> None:
        """Show ``text`` in the error line of ``section`` (see :data:`SECTION`); ``""`` clears it."""
        set_values(self.errors.get(section, self.errors["top"]), content=error_html(text))

    def show_notice(self, text: str) -> None:
        """A note that is not an error (a load warning, where the roadmap was saved)."""
        set_values(self.notice, content=f"<small>ℹ {as_text(text)}</small>" if text else "", visible=bool(text))

    def show_busy(self, text: str) -> None:
        """Say that long work is under way (an animated bar and ``text``); ``""`` hides both."""
        set_values(self.busy, content=f"**{as_text(text)}**" if text else "", visible=bool(text))
        set_values(self.busy_bar, value=100.0 if text else 0.0, visible=bool(text))

    def show_pending(self, yaml_name: str, image: str) -> None:
        """The map_server YAML ``yaml_name`` waiting for its ``image``, with its cancel button;
        ``""`` hides them."""
        text = f"**{as_text(yaml_name)}** waits for its image, **{as_text(image)}**: upload it now." if yaml_name else ""
        set_values(self.pending, content=text, visible=bool(text))
        set_values(self.pending_cancel, visible=bool(text))

    def error(self, section: str) -> str:
        """The error shown in ``section`` (HTML, its text's references read back), ``""`` when none."""
        return html.unescape(self.errors[section].content)

    # ------------------------------------------------------------------ callbacks

    def _bind(self, act: Act, actions: dict[str, Callable[[Any], None]]) -> None:
        s = self.session
        user = from_user

        self.mode.on_update(user(lambda e: act(e.client, s.set_mode, self.mode.value.lower())))
        self.history.on_click(user(lambda e: act(e.client, s.undo if self.history.value == "Undo" else s.redo)))
        self.apply_node.on_click(user(lambda e: self._apply_node(e.client, act)))
        self.node_buttons.on_click(user(lambda e: self._node_button(e.client, act)))
        self.auto.on_click(user(lambda e: actions["auto_roadmap"](e.client)))
        self.clearance.on_update(user(lambda e: act(e.client, s.set_clearance, float(self.clearance.value))))
        self.save.on_click(user(lambda e: act(e.client, s.save_roadmap)))
        self.reset.on_click(user(lambda e: act(e.client, s.reset_roadmap)))
        self.distance.on_update(user(lambda e: act(e.client, s.set_sketch_settings, *self._sketch_settings())))
        self.angle.on_update(user(lambda e: act(e.client, s.set_sketch_settings, *self._sketch_settings())))
        self.sketch_buttons.on_click(user(lambda e: self._sketch_button(e.client, act)))
        self.spec_buttons.on_click(user(lambda e: self._spec_button(e.client, act)))
        self.spec_color.on_update(user(lambda e: self._spec_color(e.client, act)))
        self.edge_pick.on_update(user(lambda e: self._pick_edge(e.client, act)))
        for slot in SLOTS:
            self.slots[slot].on_update(user(lambda e: self._set_slot(e.client, act)))
        self.edge_delete.on_click(user(lambda e: self._delete_edge(e.client, act)))
        self.patterns.bind(act, user)
        self.team.bind(act)
        self.default.on_click(user(lambda e: act(e.client, s.default_spec)))
        self.typed.on_update(user(lambda e: self._typed_changed()))
        self.formula_buttons.on_click(user(lambda e: self._formula_button(e.client, act)))
        self.plan.on_click(user(lambda e: actions["plan"](e.client)))
        self.cancel.on_click(user(lambda e: actions["cancel"](e.client)))
        self.run.on_click(user(lambda e: actions["run"](e.client)))
        self.run_buttons.on_click(user(lambda e: actions[self.run_buttons.value.lower()](e.client)))
        self.live.on_click(user(lambda e: actions["live"](e.client, self.live.value)))
        self.speed.on_update(user(lambda e: actions["speed"](e.client)))
        self.time.on_update(user(lambda e: actions["scrub"](e.client)))
        for handle in self.layers.values():
            handle.on_update(user(lambda e: actions["layers"](e.client)))
        self.map_pick.on_update(user(lambda e: act(e.client, s.load_map, str(self.maps[self.map_pick.value]))
                                     if self.map_pick.value in self.maps else None))
        self.upload.on_upload(user(lambda e: actions["upload"](e.client)))
        self.pending_cancel.on_click(user(lambda e: actions["cancel_yaml"](e.client)))
        self.download_session.on_click(user(lambda e: actions["download_session"](e.client)))
        self.download_roadmap.on_click(user(lambda e: actions["download_roadmap"](e.client)))
        self.export_picture.on_click(user(lambda e: actions["export_picture"](e.client)))

    def _sketch_settings(self) -> tuple[float | None, float]:
        distance = float(self.distance.value)
        return (None if distance <= 0.01 else distance), float(self.angle.value)

    def _apply_node(self, client: Any, act: Act) -> None:
        node = self.session.state.selected
        if node is None:
            return
        new_id = self.node_id.value.strip()
        props = self.node_props.value.replace(",", " ").split()
        s, do = self.session, self.actions["do"]

        def apply() -> None:
            with s.batch():
                if do(client, s.rename_node, node, new_id) is not False:
                    do(client, s.set_node_props, new_id, props)

        act(client, apply)

    def _node_button(self, client: Any, act: Act) -> None:
        node = self.session.state.selected
        if node is None:
            return
        if self.node_buttons.value == "Make start":
            act(client, self.session.set_start, node)
        else:
            act(client, self.session.remove_node, node)

    def _sketch_button(self, client: Any, act: Act) -> None:
        if self.sketch_buttons.value == "Clear all":
            act(client, self.session.clear_sketches)
        elif self.sketch_pick.value != NO_SKETCH:
            act(client, self.session.remove_sketch, int(self.sketch_pick.value.split()[1]) - 1)

    def _spec_node(self) -> str | None:
        sel = self.session.state.spec_selected
        return sel[1] if sel is not None and sel[0] == "node" else None

    def _spec_edge(self) -> tuple[str, str] | None:
        sel = self.session.state.spec_selected
        return sel[1] if sel is not None and sel[0] == "edge" else None

    def _spec_button(self, client: Any, act: Act) -> None:
        node = self._spec_node()
        if node is None:
            return
        which = self.spec_buttons.value
        if which == "Apply label":
            act(client, self.session.set_spec_node, node, self.spec_label.value)
        elif which == "Make start":
            act(client, self.session.set_spec_node, node, None, None, True)
        else:
            act(client, self.session.remove_spec_node, node)

    def _spec_color(self, client: Any, act: Act) -> None:
        node = self._spec_node()
        if node is not None:
            act(client, self.session.set_spec_node, node, None, self.spec_color.value)

    def edge_options(self) -> dict[str, tuple[str, str]]:
        """The Edge dropdown's choices (:func:`~eltlvis_web.panel_text.edge_choices`)."""
        return edge_choices(self.session.state.spec)

    def _pick_edge(self, client: Any, act: Act) -> None:
        edge = self.edge_options().get(self.edge_pick.value)
        if edge is not None:
            act(client, self.session.select_spec_edge, *edge)

    def _set_slot(self, client: Any, act: Act) -> None:
        """A slot changed: keep the earlier slots, fill later ones with the first allowed value."""
        edge = self._spec_edge()
        if edge is None:
            return
        label = complete_label([_unop(self.slots[name].value) for name in SLOTS])
        act(client, self.session.set_edge_ops, edge[0], edge[1], *label)

    def _delete_edge(self, client: Any, act: Act) -> None:
        edge = self._spec_edge()
        if edge is not None:
            act(client, self.session.remove_spec_edge, *edge)

    def _typed_changed(self) -> None:
        """Editing the typed formula: a refusal stays until the text is applied or restored."""
        if self.typed.value.strip() == self.session.state.formula_text:
            self.refused_formula = ""
            self.show_error("formula", "")

    def _formula_button(self, client: Any, act: Act) -> None:
        text = self.typed.value if self.formula_buttons.value == "Use typed formula" else ""

        def apply() -> None:
            if self.actions["do"](client, self.session.set_formula, text) is False:
                self.refused_formula = text.strip()
            else:
                if self.refused_formula:
                    self.show_error("plan", "")
                self.refused_formula = ""
                if not text:
                    set_values(self.typed, value="")

        act(client, apply)

    # ------------------------------------------------------------------ showing the state

    def refresh(self, changed: frozenset[str]) -> None:
        """Show what changed in the session (``changed`` as the session's events name it)."""
        s, st = self.session, self.session.state
        if changed & {"mode", "map"}:
            set_values(self.mode, value=MODE_NAMES[st.mode])
            set_values(self.hint, content=HINTS[st.mode])
            set_values(self.roadmap_folder, visible=st.mode == "roadmap")
            set_values(self.sketch_folder, visible=st.mode == "sketch")
            set_values(self.ltl_folder, visible=st.mode == "ltl")
        if changed & {"roadmap", "sketches", "spec", "formula_text", "map", "mode"}:
            set_values(self.status, content=status_text(s))
        if changed & {"roadmap", "selected", "mode"}:
            self._refresh_node()
        if changed & {"roadmap", "map"}:
            set_values(self.clearance, value=roadmap_clearance(st.roadmap))
            set_values(self.breaches, content=breaches_text(s.breaches))
        if changed & {"sketches", "distance", "angle_deg", "map"}:
            self._refresh_sketches()
        if changed & {"spec", "spec_selected", "mode", "formula_text", "map"}:
            self._refresh_spec()
        if changed & {"plan", "run"}:
            self._refresh_plan()
        if changed & {"live", "execution"}:
            self.refresh_live()
        self.patterns.refresh(changed)
        self.team.refresh(changed)
        if "map" in changed:
            self.refused_formula = ""
            for section in self.errors:
                if section != "files":
                    self.show_error(section, "")
            self._refresh_maps()
            if s.map is not None:
                set_values(self.spacing, value=default_spacing(s.map))

    def _refresh_maps(self) -> None:
        """The map list: the bundled maps and every map opened since (uploads stay in it)."""
        st = self.session.state
        if st.map_path is not None and st.map_path not in {str(p) for p in self.maps.values()}:
            name = Path(st.map_path).name
            while name in self.maps:
                name = "_" + name
            self.maps[name] = Path(st.map_path)
        options = tuple(self.maps) or ("-",)
        if tuple(self.map_pick.options) != options:
            self.map_pick.options = options
        name = next((k for k, p in self.maps.items() if str(p) == st.map_path), None)
        if name is not None:
            set_values(self.map_pick, value=name)

    def refresh_live(self) -> None:
        """The live run: where the robot is, why it stopped, each conjunct's status, the replans."""
        set_values(self.live_text, content=live_text(self.session.live))

    def _refresh_node(self) -> None:
        st = self.session.state
        node = st.roadmap.node(st.selected) if st.selected is not None and st.selected in st.roadmap.ids else None
        for handle in (self.node_id, self.node_props, self.apply_node, self.node_buttons):
            set_values(handle, visible=node is not None)
        set_values(self.selected, content=node_text(st))
        set_values(self.node_id, value=node.id if node is not None else "")
        set_values(self.node_props, value=" ".join(node.props) if node is not None else "")

    def _refresh_sketches(self) -> None:
        st = self.session.state
        set_values(self.sketch_list, content=sketch_list(st))
        options = tuple(f"Sketch {i + 1}" for i in range(len(st.sketches))) or (NO_SKETCH,)
        if tuple(self.sketch_pick.options) != options:
            self.sketch_pick.options = options
        if self.sketch_pick.value not in options:
            self.sketch_pick.value = options[-1]
        set_values(self.sketch_buttons, visible=bool(st.sketches))
        if st.distance is not None:
            set_values(self.distance, value=round(min(2.0, max(0.01, st.distance)), 2))
        set_values(self.angle, value=round(st.angle_deg))

    def _refresh_spec(self) -> None:
        st = self.session.state
        spec = st.spec
        node_id, edge = self._spec_node(), self._spec_edge()
        if spec is None or (node_id is not None and node_id not in {n.id for n in spec.nodes}):
            node_id = None
        if spec is None or (edge is not None and edge not in {(e.u, e.v) for e in spec.edges}):
            edge = None
        choices = self.edge_options()
        options = (PICK_EDGE, *choices)
        if tuple(self.edge_pick.options) != options:
            self.edge_pick.options = options
        set_values(self.spec_selected, content=spec_text(spec, node_id, edge))
        if node_id is not None:
            set_values(self.spec_label, value=spec.node(node_id).label)
            set_values(self.spec_color, value=spec.node(node_id).color)
        else:
            set_values(self.spec_label, value="")
        if edge is None:
            set_values(self.edge_pick, value=PICK_EDGE)
        else:
            label = spec.edge(*edge).label
            chosen = next(text for text, pair in choices.items() if pair == edge)
            set_values(self.edge_pick, value=chosen)
            for i, slot in enumerate(SLOTS):
                allowed = tuple(_op(c) for c in next_choices(label[:i])[slot])
                if tuple(self.slots[slot].options) != allowed:
                    self.slots[slot].options = allowed
                set_values(self.slots[slot], value=_op(label[i]))
        if not self.refused_formula and self.typed.value.strip() != st.formula_text:
            self.typed.value = st.formula_text
        for handle in (self.spec_label, self.spec_color, self.spec_buttons):
            set_values(handle, visible=node_id is not None)
        for handle in (*self.slots.values(), self.edge_delete):
            set_values(handle, visible=edge is not None)
        set_values(self.edge_pick, visible=len(options) > 1)

    def _refresh_plan(self) -> None:
        st = self.session.state
        plan = st.plan
        set_values(self.run, disabled=plan is None)
        set_values(self.plan_text, content=plan_text(plan))
        run = st.run if plan is not None else None
        set_values(self.run_text, content=run_text(run))
        for handle in (self.plot, self.time, self.run_buttons, self.progress):
            set_values(handle, visible=run is not None)
        if run is not None:
            set_values(self.time, max=round(max(float(run.trajectory[-1, 0]), 0.05), 2))
