"""The control panel of a lab page, generated from its `LabSpec` in one client's GUI.

Top to bottom: the lab title and lecture section, the status line, the
simulation buttons (play / pause / reset / step), the preset box with the
preset in force and what to look for in it, the spec's actions, the "what to
try" tasks, one folder per `Param.group` with a slider, checkbox or dropdown per
parameter (labelled with the lecture's symbol and unit; a log-scale parameter is
its value in a text box above a slider over its decades), and the links (the
recorded run as CSV, the REST API, all labs). Nothing here is lab-specific.

When the session's shaped spec changes (another robot: q3..q6 go; another law:
its own gains), `Panel.respec` rebuilds the parameter folders in place.

`Panel` only builds widgets and forwards what the student does to a `PanelHost`
(the worker's hosted session); it never touches a Session.
"""

from __future__ import annotations

import html
import math
import time
from collections.abc import Callable, Mapping
from typing import Any, Protocol

from app.lab.spec import LabSpec, Param
from app.web.typeset import lecture_html

__all__ = ["Panel", "PanelHost", "param_label"]

TRANSPORT = ("Play", "Pause", "Reset", "Step")
SETTLE_S = 0.6  # a widget the student just moved is not overwritten for this long
NO_PRESET = "(choose a preset)"
LOG_STEPS = 200  # a log slider's steps over its whole range
#: places in the panel (viser orders widgets by an app-wide counter unless told; the
#: parameter folders keep their place when rebuilt)
ORDER_HEAD, ORDER_PRESET, ORDER_ACTIONS, ORDER_TASKS = 0.0, 10.0, 20.0, 50.0
ORDER_PARAMS, ORDER_LINKS = 100.0, 1000.0


class PanelHost(Protocol):
    """What a panel asks of the session behind it (all calls may raise ValueError)."""

    def gui_set(self, changes: Mapping[str, Any]) -> Mapping[str, Any]: ...
    def gui_transport(self, command: str) -> None: ...
    def gui_action(self, name: str) -> None: ...
    def gui_preset(self, name: str) -> Mapping[str, Any]: ...
    def gui_redraw(self) -> None: ...


def param_label(p: Param) -> str:
    """The widget label: the lecture's symbol, then the unit in brackets.

    >>> param_label(Param("T", "T", "s", 0.01, 1.0, 0.01, 0.1))
    'T [s]'
    >>> param_label(Param("ghost", "show ghost", "", 0, 1, 1, True, kind="bool"))
    'show ghost'
    """
    return f"{p.label} [{p.unit}]" if p.unit else p.label


def _hint(p: Param) -> str:
    extra = " Changing it rebuilds the model." if p.rebuild else ""
    rng = "" if p.kind in ("bool", "choice") else f" Range {p.min:g} to {p.max:g} {p.unit}."
    scale = " The slider runs over decades (log scale)." if p.scale == "log" else ""
    return (p.doc + rng + scale + extra).strip() or p.name


def _log_marks(p: Param) -> tuple[tuple[float, str], ...]:
    """Decade marks of a log slider, e.g. ((-6, '1e-6'), ..., (0, '1')).

    >>> _log_marks(Param("K", "K", "", 1e-6, 1.0, 0.0, 1e-3, scale="log"))
    ((-6, '1e-6'), (-4, '1e-4'), (-2, '0.01'), (0, '1'))
    """
    lo, hi = math.ceil(math.log10(p.min) - 1e-9), math.floor(math.log10(p.max) + 1e-9)
    every = max(1, math.ceil((hi - lo + 1) / 4))
    return tuple((k, f"{10.0 ** k:g}".replace("e-0", "e-").replace("e+0", "e"))
                 for k in range(lo, hi + 1, every))


class _Control:
    """The widget(s) of one parameter: ``show`` puts a session value in them,
    ``current`` reads the value they show."""

    def __init__(self, handles: list[Any], show: Callable[[Any], None],
                 current: Callable[[], Any]) -> None:
        self.handles = handles
        self.show = show
        self.current = current

    @property
    def touched(self) -> float:
        return max(h.update_timestamp for h in self.handles)


class Panel:
    """One client's control widgets for one lab; ``controls`` maps param name -> widgets."""

    def __init__(self, gui, spec: LabSpec, params: Mapping[str, Any], host: PanelHost,
                 notify: Callable[[str, str, str], None], csv_url: str) -> None:
        self.gui = gui
        self.spec = spec
        self.host = host
        self.notify = notify
        self.controls: dict[str, _Control] = {}
        self.folders: list[Any] = []
        self.status = None
        self.preset = None
        self.preset_note = None
        self.reload = None
        self._preset_shown: tuple[str | None, bool] | None = None
        self._shown: dict[int, str] = {}  # html last sent, by id of its handle
        self._build(params, csv_url)

    # ----------------------------------------------------------------- build
    def _build(self, params: Mapping[str, Any], csv_url: str) -> None:
        gui, spec = self.gui, self.spec
        gui.add_markdown(f"**{spec.title}**  \n*{spec.section}*", order=ORDER_HEAD)
        self.status = gui.add_html(_status_html(0.0, True, False, 1.0), order=ORDER_HEAD + 1)
        transport = gui.add_button_group("Simulation", TRANSPORT, order=ORDER_HEAD + 2,
                                         hint="Run in real time, hold, restart at t = 0, "
                                              "or advance 0.1 s while held.")
        transport.on_click(lambda ev: self._guard(self.host.gui_transport, ev.target.value)
                           if ev.client is not None else None)
        if spec.presets:
            self._preset_box()
        for k, a in enumerate(spec.actions):
            button = gui.add_button(a.label, hint=a.doc or None, order=ORDER_ACTIONS + k)
            button.on_click(lambda ev, name=a.name: self._guard(self.host.gui_action, name)
                            if ev.client is not None else None)
        if spec.tasks:
            with gui.add_folder("Try this", order=ORDER_TASKS):
                gui.add_markdown("\n".join(f"- {t}" for t in spec.tasks))
        self._params(params)
        gui.add_markdown(f"[Download the whole run since the last reset (CSV)]({csv_url}) · "
                         "[REST API](/docs) · [All labs](/)", order=ORDER_LINKS)

    def _preset_box(self) -> None:
        gui = self.gui
        names = (NO_PRESET, *(p.name for p in self.spec.presets))
        self.preset = gui.add_dropdown(
            "Preset", names, initial_value=NO_PRESET, order=ORDER_PRESET,
            hint="A situation from the lecture: every parameter at its default except the "
                 "preset's own values, then t = 0.")
        self.preset_note = gui.add_html("", order=ORDER_PRESET + 1)
        self.reload = gui.add_button("Load the preset again", visible=False,
                                     order=ORDER_PRESET + 2,
                                     hint="Back to the preset's values and t = 0.")

        def on_preset(ev) -> None:
            if ev.client is None or self.preset.value == NO_PRESET:
                return  # our own sync from the session, not the student
            self._guard(self.host.gui_preset, self.preset.value)

        self.preset.on_update(on_preset)
        self.reload.on_click(lambda ev: self._guard(self.host.gui_preset, self.preset.value)
                             if ev.client is not None and self.preset.value != NO_PRESET
                             else None)

    def _params(self, params: Mapping[str, Any]) -> None:
        groups: dict[str, list[Param]] = {}
        for p in self.spec.params:
            groups.setdefault(p.group or "Parameters", []).append(p)
        for k, (group, members) in enumerate(groups.items()):
            folder = self.gui.add_folder(group, order=ORDER_PARAMS + k)
            self.folders.append(folder)
            with folder:
                for p in members:
                    self.controls[p.name] = self._control(p, params.get(p.name, p.default))

    def respec(self, spec: LabSpec, params: Mapping[str, Any]) -> None:
        """The session's shaped spec changed: rebuild the parameter folders if their
        parameters did (names, labels, units, ranges)."""
        same = spec.params == self.spec.params
        self.spec = spec
        if same:
            return
        for f in self.folders:
            f.remove()
        self.folders.clear()
        self.controls.clear()
        self._params(params)

    def _control(self, p: Param, value: Any) -> _Control:
        gui = self.gui
        label, hint = param_label(p), _hint(p)
        if p.kind == "float" and p.scale == "log":
            return self._log_control(p, value, label, hint)
        if p.kind == "bool":
            h = gui.add_checkbox(label, bool(value), hint=hint)
        elif p.kind == "choice":
            h = gui.add_dropdown(label, tuple(p.options), initial_value=str(value), hint=hint)
        elif p.kind == "int":
            h = gui.add_slider(label, int(p.min), int(p.max), max(1, int(round(p.step))),
                               int(value), hint=hint)
        else:
            step = float(p.step) if p.step > 0 else (p.max - p.min) / 100.0
            h = gui.add_slider(label, float(p.min), float(p.max), step, float(value), hint=hint)

        def on_update(ev, name: str = p.name, handle=h) -> None:
            if ev.client is None:  # our own sync from the session, not the student
                return
            self._guard(self.host.gui_set, {name: handle.value})

        h.on_update(on_update)
        return _Control([h], lambda v, h=h: setattr(h, "value", v), lambda h=h: h.value)

    def _log_control(self, p: Param, value: Any, label: str, hint: str) -> _Control:
        """A text box with the value (typed exactly) over a slider of log10 of it."""
        gui = self.gui
        lo, hi = math.log10(p.min), math.log10(p.max)
        text = gui.add_text(label, f"{float(value):.4g}", hint=hint)
        slider = gui.add_slider("  log₁₀", lo, hi, (hi - lo) / LOG_STEPS,
                                min(max(math.log10(float(value)), lo), hi),
                                marks=tuple((float(k), t) for k, t in _log_marks(p)),
                                hint=hint)

        def from_text(ev) -> None:
            if ev.client is None:
                return
            try:
                v = float(text.value)
            except ValueError:
                self.notify("Not applied", f"{p.name}: expected a number in "
                                           f"[{p.min:g}, {p.max:g}] {p.unit}, got "
                                           f"{text.value[:40]!r}", "red")
                return
            self._guard(self.host.gui_set, {p.name: v})

        def from_slider(ev) -> None:
            if ev.client is None:
                return
            v = min(max(float(f"{10.0 ** slider.value:.4g}"), p.min), p.max)
            self._guard(self.host.gui_set, {p.name: v})

        text.on_update(from_text)
        slider.on_update(from_slider)
        shown = [float(value)]

        def show(v: Any) -> None:
            shown[0] = float(v)
            text.value = f"{float(v):.4g}"
            slider.value = min(max(math.log10(float(v)), lo), hi)

        return _Control([text, slider], show, lambda: shown[0])

    # ------------------------------------------------------------------ sync
    def _guard(self, fn: Callable[[Any], Any], arg: Any) -> None:
        try:
            fn(arg)
        except ValueError as exc:  # ParamError / SessionError: tell the student
            self.notify("Not applied", str(exc), "red")

    def sync(self, params: Mapping[str, Any], *, settle_s: float = SETTLE_S) -> None:
        """Show the session's values (after a REST change, a preset or a refused value).

        A widget changed in the last ``settle_s`` seconds is left alone: its callback
        may not have reached the session yet, and writing the old value back would
        undo what the student just did.
        """
        now = time.time()
        for name, c in self.controls.items():
            if name in params and c.current() != params[name] and now - c.touched > settle_s:
                c.show(params[name])

    def sync_preset(self, name: str | None, modified: bool) -> None:
        """Show the preset in force (the session's ``preset_name``) and whether a
        parameter changed since it was loaded."""
        if self.preset is None or self._preset_shown == (name, modified):
            return
        self._preset_shown = (name, modified)
        shown = name if name in self.preset.options else NO_PRESET
        if self.preset.value != shown:
            self.preset.value = shown
        note = ""
        if name is not None:
            text = next((p.text for p in self.spec.presets if p.name == name), "")
            state = " · <i>changed since: not the preset any more</i>" if modified else ""
            note = (f'<div style="font-size:12.5px;padding:0 2px 4px">Preset '
                    f'<b>{html.escape(name)}</b>{state}</div>')
            if text:
                note += lecture_html(text)
        self.preset_note.content = note
        self.reload.visible = bool(name is not None and modified)

    def content_updates(self, status: tuple[float, bool, bool, float]
                        ) -> list[tuple[Any, dict[str, str]]]:
        """(handle, {"content": html}) for the status line if it changed since it was
        last shown (and marks it shown): the view sends it as a GuiUpdateMessage,
        directly or through viser (the handle's own props are not kept in step)."""
        html = _status_html(*status)
        if self.status is None or self._shown.get(id(self.status)) == html:
            return []
        self._shown[id(self.status)] = html
        return [(self.status, {"content": html})]


def _status_html(t: float, playing: bool, paused: bool, rtf: float) -> str:
    if paused:
        state, color = "stopped (diverged): change a value or press Reset", "#c92a2a"
    elif playing:
        state, color = f"running, {rtf:.2f} x real time", "#2b8a3e"
    else:
        state, color = "held", "#868e96"
    return (f'<div style="font:13px sans-serif;padding:2px 10px">t = <b>{t:.2f} s</b> · '
            f'<span style="color:{color}">{state}</span></div>')
