"""The *Objects* folder: add and remove objects (up to ``MAX_OBJECTS`` in all), and the chosen one's motion.

Object 0 is the LED (``[object]``, its own folder); objects 1 … n are the preset's ``[[objects]]`` and
those added here, each drawn in its own colour (``scene/objects_view.py``) with its own drag handle.
The dropdown chooses which of them the Motion controls below it edit: the same controls the LED's
folder has (``drag``, or an entry of ``MOTIONS`` with its keys). Callbacks only post events
(``events.py``): ``ObjectAdded``, ``ObjectRemoved(k)``, ``ObjectChosen(k)``, ``ObjectMotionEdited``.
"""

from __future__ import annotations

from dataclasses import dataclass

import viser

from ...scenario.motions import MOTIONS
from . import events as ev
from . import motion_modes
from .events import Post
from .motion_modes import DRAG
from .table_controls import RegistryPanel

__all__ = ["MAX_OBJECTS", "NONE", "ObjectsGui", "build_objects_folder", "label_of", "show_objects"]

MAX_OBJECTS = 4  # objects in all, the LED included (each extra one has a colour of ``colours``: OBJECT_1 … 3)
NONE = "(none: Add object)"  # the dropdown's one option while there is no object but the LED
_COLOUR_NAMES = ("blue", "green", "purple")  # colours.OBJECT_1, OBJECT_2, OBJECT_3


@dataclass
class ObjectsGui:
    """The folder's controls: what the objects are, the chosen one, Add and Remove, its motion."""

    summary: viser.GuiMarkdownHandle
    chosen: viser.GuiDropdownHandle  # "k: name" for k = 1 … n
    add: viser.GuiButtonHandle
    remove: viser.GuiButtonHandle
    motion: RegistryPanel  # "drag" or an entry of MOTIONS, with each motion's controls


def label_of(k: int, name: str) -> str:
    """The dropdown's option for object ``k`` ≥ 1 named ``name``."""
    return f"{k}: {name or f'object {k}'}"


def _index(handle: viser.GuiDropdownHandle) -> int:
    """The chosen object's number k (its option's place in the list, 1-based; 0: none chosen)."""
    options = tuple(handle.options)
    return options.index(handle.value) + 1 if handle.value in options and handle.value != NONE else 0


def build_objects_folder(gui: viser.GuiApi, post: Post) -> ObjectsGui:
    """The folder; its callbacks post the events above (the session checks each index)."""
    with gui.add_folder("Objects", expand_by_default=False):
        summary = gui.add_markdown("")
        chosen = gui.add_dropdown("Object", (NONE,), initial_value=NONE, hint="the object the controls below move")
        add = gui.add_button("Add object", icon=viser.Icon.PLUS, hint=f"at most {MAX_OBJECTS} in all")
        remove = gui.add_button("Remove object", icon=viser.Icon.TRASH, hint="the chosen object (the LED stays)")
        motion = RegistryPanel.add(gui, MOTIONS, "Its motion", post, ev.ObjectMotionEdited, extra=(DRAG,))
    chosen.on_update(lambda e: post(ev.ObjectChosen(_index(e.target))))
    add.on_click(lambda _: post(ev.ObjectAdded()))
    remove.on_click(lambda _: post(ev.ObjectRemoved(_index(chosen))))
    return ObjectsGui(summary, chosen, add, remove, motion)


def show_objects(h: ObjectsGui, names: list[str], chosen: int, mode: str, spec, dim: int) -> None:
    """The folder for objects 1 … n named ``names``: the dropdown on object ``chosen`` (0: none), its
    motion ``mode`` and values (``spec``, a ``MOTIONS`` entry), the motions a ``dim``-D task offers."""
    labels = [label_of(k, name) for k, name in enumerate(names, start=1)] or [NONE]
    if list(h.chosen.options) != labels:
        h.chosen.options = labels
    h.chosen.value = labels[chosen - 1] if chosen else NONE
    lines = [f"**{1 + len(names)} of at most {MAX_OBJECTS} objects.** Object 0: the LED (red, its own folder)."]
    for k, name in enumerate(names, start=1):
        lines.append(f"{label_of(k, name)} ({_COLOUR_NAMES[(k - 1) % 3]}): drag its arrows")
    h.summary.content = "  \n".join(lines)
    h.remove.disabled = not names
    h.motion.planar = dim == 2
    h.motion.dropdown.disabled = not names
    options = motion_modes.modes() if dim == 2 else tuple(dict.fromkeys((DRAG, getattr(spec, "motion", DRAG))))
    if tuple(h.motion.dropdown.options) != options:
        h.motion.dropdown.options = options
    if chosen and spec is not None:
        h.motion.show_values(spec)
        h.motion.dropdown.value = mode
        h.motion.show_entry(mode)
    else:
        h.motion.show_entry(NONE)  # (no entry of that name: every motion's controls hidden)
