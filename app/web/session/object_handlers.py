"""The Objects folder's events in a session: objects 1 … n added, removed, chosen, moved and dragged.

Object 0 is the LED (``[object]``: the session's ``motion_mode``, ``Handlers``); objects 1 … n are the
preset's ``[[objects]]`` and those *Add object* put in (at most ``MAX_OBJECTS`` in all), each one an
``ObjectEntry`` here (what it is and its motion mode) and an ``ObjectTrack`` in the simulation (sent to
the worker as a typed command: ``AddObject``, ``RemoveObject``, ``SetObjectMotion``, ``DragObject``).
Every index and mode an event carries is checked here: a bad one is refused with a one-line notice
naming it, and nothing is sent. A new object k starts at rest outside the virtual sphere, r + 0.1 m
from X(0) (k = 1: along −x; 2: −y; 3: +y), in *drag*: its handle moves it.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from ...run.factory import object_track
from ...scenario.motions import MOTIONS, Step
from ...scenario.object_set import ExtraObject
from ..panel import events as ev
from ..panel.motion_modes import DRAG, make_motion
from ..panel.objects_folder import MAX_OBJECTS, show_objects
from ..scene.objects_view import handle_dragged

__all__ = ["ObjectEntry", "ObjectHandlers", "Objects", "START_GAP"]

START_GAP = 0.1  # m: a new object starts this far outside the virtual sphere
_DIRECTIONS = ((-1.0, 0.0), (0.0, -1.0), (0.0, 1.0))  # where objects 1, 2, 3 start from X(0)


@dataclass(frozen=True)
class ObjectEntry:
    """Object k ≥ 1 as the session knows it: its ``[[objects]]`` entry (motion values, radius, name) and
    its motion mode (``drag`` or a ``MOTIONS`` name)."""

    extra: ExtraObject
    mode: str


@dataclass
class Objects:
    """A session's objects 1 … n (``entries[k - 1]``) and the one the folder shows (``chosen``; 0: none)."""

    entries: list[ObjectEntry] = field(default_factory=list)
    chosen: int = 0


class ObjectHandlers:
    """The Objects folder's half of ``Handlers`` (a mixin: the state is ``Session.objects``)."""

    def _load_objects(self) -> None:
        """Objects 1 … n as the case has them (its ``[[objects]]``), the first chosen."""
        self.objects.entries = [ObjectEntry(o, o.spec.motion) for o in self.case.objects]
        self.objects.chosen = 1 if self.objects.entries else 0

    def _show_objects(self) -> None:
        """The folder as the objects are now (written quietly: no events back)."""
        entries, k = self.objects.entries, self.objects.chosen
        entry = entries[k - 1] if k else None
        with self._quiet():
            spec, mode = (entry.extra.spec, entry.mode) if entry else (None, DRAG)
            show_objects(self.gui.objects, [e.extra.name for e in entries], k, mode, spec, self.dim)

    def _known(self, k: int, what: str) -> bool:
        """Object ``k`` exists (1 … n); else a notice naming it, and False."""
        n = len(self.objects.entries)
        if isinstance(k, int) and 1 <= k <= n:
            return True
        known = f"objects 1 … {n}" if n else "no object but the LED (object 0)"
        self.view.notify(f"Object not {what}", f"object {k!r}: there are {known}.")
        return False

    def _now_at(self, k: int) -> tuple[float, ...]:
        """Object k's true position now, m (the worker's last sample, else its motion here)."""
        s = self.last_sample
        if s is not None and len(s.objects) >= k:
            return tuple(float(c) for c in s.objects[k - 1].position)
        return tuple(float(c) for c in self.sim.objects[k - 1].motion.state(self.sim.t).position)

    def _redraw_objects(self) -> None:
        """The objects' nodes and handles again (one added or removed), and the folder."""
        self._object_nodes(fresh=False)  # (every event but a camera move draws a frame: ``_handle``)
        self._show_objects()

    def _on_object_added(self, _: ev.ObjectAdded) -> None:
        n = len(self.objects.entries)
        if 1 + n >= MAX_OBJECTS:
            more = MAX_OBJECTS - 1
            self.view.notify("Object not added", f"at most {MAX_OBJECTS} objects in all: the LED and {more} more.")
            return
        k, sim = n + 1, self.sim
        gap = sim.params.virtual.r + START_GAP
        offset = np.zeros(len(sim.x0_world))
        offset[:2] = np.multiply(_DIRECTIONS[n % len(_DIRECTIONS)], gap)
        extra = ExtraObject(Step(position=offset), name=f"object {k}")
        track = object_track(self.case, sim.x0_world, k, extra)
        track.motion = make_motion(DRAG, extra.spec, sim.x0_world, sim.t)  # at rest there, dragged
        sim.add_object(track)
        self.objects.entries.append(ObjectEntry(extra, DRAG))
        self.objects.chosen = k
        self._redraw_objects()

    def _on_object_removed(self, e: ev.ObjectRemoved) -> None:
        if not self._known(e.index, "removed"):
            return
        self.sim.remove_object(e.index)
        del self.objects.entries[e.index - 1]
        self.objects.chosen = min(e.index, len(self.objects.entries))
        self._redraw_objects()

    def _on_object_chosen(self, e: ev.ObjectChosen) -> None:
        if self._known(e.index, "chosen"):
            self.objects.chosen = e.index
            self._show_objects()

    def _on_object_motion(self, e: ev.ObjectMotionEdited) -> None:
        k = self.objects.chosen
        if not self._known(k, "moved"):
            return
        entry = self.objects.entries[k - 1]
        mode = entry.mode if e.mode is None else e.mode
        if mode not in (DRAG, *MOTIONS.names):
            self.view.notify("Object not moved", f"motion {mode!r}: not one of {', '.join((DRAG, *MOTIONS.names))}.")
            return
        sim, current = self.sim, self._now_at(k)
        at = tuple(c - x for c, x in zip(current, sim.x0_world))
        spec = entry.extra.spec if mode == DRAG else self.gui.objects.motion.build(mode, entry.extra.spec, at)
        sim.set_object_motion(k, make_motion(mode, spec, sim.x0_world, sim.t, current))
        self.objects.entries[k - 1] = ObjectEntry(dataclasses.replace(entry.extra, spec=spec), mode)
        with self._quiet():
            self.gui.objects.motion.show_entry(mode)

    def _on_object_drag(self, e: ev.ObjectDragged) -> None:
        if len(e.position) != self.dim or (e.grab is not None and e.grab <= self._grab_floor):
            return  # stale: from the scene before a switch (another arm, or a gesture begun before it)
        if not self._known(e.index, "dragged"):
            return
        k, entry = e.index, self.objects.entries[e.index - 1]
        if entry.mode != DRAG:  # a drag takes the object over where it is now
            self.sim.set_object_motion(k, make_motion(DRAG, entry.extra.spec, self.sim.x0_world, 0.0, self._now_at(k)))
            self.objects.entries[k - 1] = dataclasses.replace(entry, mode=DRAG)
            if self.objects.chosen == k:
                self._show_objects()
        handle_dragged(self.objects_view, k)
        self.sim.drag_object(k, e.position)
