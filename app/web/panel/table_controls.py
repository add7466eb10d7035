"""GUI controls made from a table's declared keys (``scenario.keys``), for any registry or section.

``add_controls`` puts one control per key that declares one; ``RegistryPanel`` is a
dropdown over a registry's entries (object motions, sensors) with each entry's
controls, only the chosen entry's visible. Callbacks only post ``event(None)`` (a control) or
``event(name)`` (the dropdown);
the loop reads the values back (``values``) and builds the entry (``starting`` +
``keys.with_gui_values``).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from functools import cache
from typing import Any

import numpy as np
import viser

from ...exceptions import VbicError
from ...scenario import keys
from ...scenario import preset as preset_io
from ...scenario.registry import Registry
from ...scenario.resources import preset_names

__all__ = ["RegistryPanel", "add_controls", "set_value", "show", "starting", "values"]

Post = Callable[[Any], None]  # events.Post (an event in, nothing out)
MakeEvent = Callable[[Any], Any]  # chosen entry name, or None for one of its controls → an event


def add_controls(gui: viser.GuiApi, cls: type, post: Post, event: MakeEvent) -> dict[str, Any]:
    """One control per key of ``cls`` that declares one (field name → handle), each posting ``event``."""
    handles = {}
    for name, spec in keys.keys(cls).items():
        control = spec.control
        if control is None:
            continue
        hint = spec.doc or None
        if isinstance(control, keys.Checkbox):
            handle = gui.add_checkbox(control.label, False, hint=hint)
        elif isinstance(control, keys.Dropdown):
            handle = gui.add_dropdown(control.label, spec.choices, hint=hint)
        else:
            handle = gui.add_slider(control.label, control.lo, control.hi, control.step, control.lo, hint=hint)
        handle.on_update(lambda _: post(event(None)))
        handles[name] = handle
    return handles


def show(handles: dict[str, Any], instance: Any) -> None:
    """Show ``instance``'s values in its controls (a slider widens to a value beyond its span)."""
    for name, value in keys.gui_values(instance).items():
        if name in handles:
            set_value(handles[name], value)


def values(handles: dict[str, Any]) -> dict[str, Any]:
    return {name: handle.value for name, handle in handles.items()}


def set_value(handle: Any, value: Any) -> None:
    if isinstance(handle, viser.GuiSliderHandle):
        handle.min = min(handle.min, value)
        handle.max = max(handle.max, value)
    handle.value = value


@dataclasses.dataclass
class RegistryPanel:
    """A dropdown over ``registry``'s entries (plus ``extra`` choices first) and each entry's controls."""

    registry: Registry
    dropdown: viser.GuiDropdownHandle
    controls: dict[str, dict[str, Any]]
    planar: bool = True  # False for a 3-D task: the planar-only controls (an angle from +x) hidden and unread

    @classmethod
    def add(
        cls, gui: viser.GuiApi, registry: Registry, label: str, post: Post, event: MakeEvent, extra=()
    ) -> RegistryPanel:
        options = (*extra, *registry.names)
        dropdown = gui.add_dropdown(label, options, initial_value=options[0])
        dropdown.on_update(lambda e: post(event(e.target.value)))
        controls = {name: add_controls(gui, entry, post, event) for name, entry in registry.entries.items()}
        panel = cls(registry, dropdown, controls)
        panel.show_entry(options[0])
        return panel

    def show_entry(self, name: str) -> None:
        """Only the controls of entry ``name`` visible."""
        for entry, handles in self.controls.items():
            usable = self._usable(entry, handles)
            for field, handle in handles.items():
                handle.visible = entry == name and field in usable

    def _usable(self, entry: str, handles: dict[str, Any]) -> dict[str, Any]:
        """The entry's controls that apply: all of them for a planar task, else those not planar-only."""
        if self.planar:
            return handles
        ctrls = keys.controls(self.registry.entries[entry])
        return {field: h for field, h in handles.items() if not isinstance(ctrls[field], keys.AngleSlider)}

    def show_values(self, current: Any) -> None:
        """Every entry's controls at the values it starts from (``starting``) given the preset's ``current``."""
        for name, handles in self.controls.items():
            show(handles, starting(self.registry, name, current))

    def build(self, name: str, current: Any, at: tuple[float, ...] | None = None) -> Any:
        """Entry ``name`` as its controls show it, from its starting values (placed ``at``, see ``starting``)."""
        shown = values(self._usable(name, self.controls[name]))
        return keys.with_gui_values(starting(self.registry, name, current, at), shown)


def starting(registry: Registry, name: str, current: Any, at: tuple[float, ...] | None = None) -> Any:
    """What entry ``name`` starts from: ``current`` (the preset's) if it is that entry, else the
    table of the shipped preset the registry names as its example, else the class's defaults; the
    latter two moved so that they start ``at`` (m from X(0): where the object is, so it does not
    jump), by shifting the key the registry names (``Registry.register``'s ``placed_by``) by
    ``at`` − X_o(0), when its points have as many coordinates."""
    if getattr(current, registry.selector, None) == name:
        return current
    example = registry.examples.get(name)
    if example:
        start = _example(registry.table, example, registry.selector, name)
        if start is None:  # no preset left to start from (their robot file refused): keep the current entry
            return current
    else:
        start = registry.entries[name]()
    key = registry.placed.get(name)
    if key is None or at is None or np.shape(getattr(start, key))[-1] != len(at):
        return start
    begins = start.build(np.zeros(len(at))).state(0.0).position  # X_o(0) − X(0) as the example has it
    return dataclasses.replace(start, **{key: np.asarray(getattr(start, key)) + (np.asarray(at) - begins)})


@cache
def _example(table: str, preset_name: str, selector: str, name: str) -> Any:
    """The example preset's table; if that preset does not load (e.g. its robot file is refused), the
    first shipped preset's whose table is entry ``name``; None if none is."""
    for candidate in (preset_name, *preset_names()):
        try:
            found = preset_io.load(candidate).base.table(table)
        except VbicError:
            continue
        if getattr(found, selector, None) == name:
            return found
    return None
