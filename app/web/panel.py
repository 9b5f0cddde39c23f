"""The side panel of a lab page, generated from its `LabSpec` in one client's GUI.

Top to bottom: the lab title and lecture section, the simulation buttons
(play / pause / reset / step, presets, the spec's actions), the lecture
text with the equation in play (and the CSV download), one folder per
`Param.group` with a slider, checkbox or dropdown per parameter (labelled
with the lecture's symbol and unit), the live plots and the live numbers.
Nothing here is lab-specific.

`Panel` only builds widgets and forwards what the student does to a
`PanelHost` (the worker's hosted session); it never touches a Session.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from typing import Any, Protocol

from app.lab.spec import LabSpec, Param

__all__ = ["Panel", "PanelHost", "param_label"]

TRANSPORT = ("Play", "Pause", "Reset", "Step")
SETTLE_S = 0.6  # a widget the student just moved is not overwritten for this long
NO_PRESET = "(choose a preset)"


class PanelHost(Protocol):
    """What a panel asks of the session behind it (all calls may raise ValueError)."""

    def gui_set(self, changes: Mapping[str, Any]) -> Mapping[str, Any]: ...
    def gui_transport(self, command: str) -> None: ...
    def gui_action(self, name: str) -> None: ...
    def gui_preset(self, name: str) -> Mapping[str, Any]: ...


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
    return (p.doc + rng + extra).strip() or p.name


class Panel:
    """One client's widgets for one lab; ``controls`` maps param name -> handle."""

    def __init__(self, gui, spec: LabSpec, params: Mapping[str, Any], host: PanelHost,
                 notify: Callable[[str, str, str], None], csv_url: str) -> None:
        self.gui = gui
        self.spec = spec
        self.host = host
        self.notify = notify
        self.controls: dict[str, Any] = {}
        self.plot_folder = None
        self.numbers = None
        self.status = None
        self._shown: dict[int, str] = {}  # html last sent, by id of its handle
        self._build(params, csv_url)

    # ----------------------------------------------------------------- build
    def _build(self, params: Mapping[str, Any], csv_url: str) -> None:
        gui, spec = self.gui, self.spec
        gui.add_markdown(f"**{spec.title}**  \n*{spec.section}*")
        self.status = gui.add_html(_status_html(0.0, True, False, 1.0))
        transport = gui.add_button_group("Simulation", TRANSPORT,
                                         hint="Run in real time, hold, restart at t = 0, "
                                              "or advance 0.1 s while held.")
        transport.on_click(lambda ev: self._guard(self.host.gui_transport, ev.target.value)
                           if ev.client is not None else None)
        if spec.presets:
            names = (NO_PRESET, *(p.name for p in spec.presets))
            preset = gui.add_dropdown("Preset", names, initial_value=NO_PRESET,
                                      hint="Load a set of parameter values from the lecture.")

            def on_preset(ev) -> None:
                if ev.client is None or preset.value == NO_PRESET:
                    return
                self._guard(self.host.gui_preset, preset.value)
                preset.value = NO_PRESET

            preset.on_update(on_preset)
        for a in spec.actions:
            button = gui.add_button(a.label, hint=a.doc or None)
            button.on_click(lambda ev, name=a.name: self._guard(self.host.gui_action, name)
                            if ev.client is not None else None)

        with gui.add_folder("Lecture"):
            gui.add_markdown(spec.text or spec.summary)
            gui.add_markdown(f"[Download the recorded signals (CSV)]({csv_url}) · "
                             "[REST API](/docs) · [All labs](/)")

        groups: dict[str, list[Param]] = {}
        for p in spec.params:
            groups.setdefault(p.group or "Parameters", []).append(p)
        for group, members in groups.items():
            with gui.add_folder(group):
                for p in members:
                    self.controls[p.name] = self._control(p, params.get(p.name, p.default))

        if spec.plots:
            self.plot_folder = gui.add_folder("Plots")
        with gui.add_folder("Live numbers"):
            self.numbers = gui.add_html("")

    def _control(self, p: Param, value: Any):
        gui = self.gui
        label, hint = param_label(p), _hint(p)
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
        return h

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
        for name, h in self.controls.items():
            if name in params and h.value != params[name] and now - h.update_timestamp > settle_s:
                h.value = params[name]

    def content_updates(self, numbers: str, status: tuple[float, bool, bool, float]
                        ) -> list[tuple[Any, dict[str, str]]]:
        """(handle, {"content": html}) for the status line and the live numbers that
        changed since they were last shown (and marks them shown): the view sends them
        as GuiUpdateMessages, directly or through viser (the handles' own props are not
        kept in step, as for the plots' data)."""
        out = []
        for handle, html in ((self.status, _status_html(*status)), (self.numbers, numbers)):
            if handle is not None and self._shown.get(id(handle)) != html:
                self._shown[id(handle)] = html
                out.append((handle, {"content": html}))
        return out


def _status_html(t: float, playing: bool, paused: bool, rtf: float) -> str:
    if paused:
        state, color = "stopped (diverged: press Reset)", "#c92a2a"
    elif playing:
        state, color = f"running, {rtf:.2f} x real time", "#2b8a3e"
    else:
        state, color = "held", "#868e96"
    return (f'<div style="font:13px sans-serif;padding:2px 0">t = <b>{t:.2f} s</b> · '
            f'<span style="color:{color}">{state}</span></div>')
