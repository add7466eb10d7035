"""The LED's motion in the app: ``drag`` (the gizmo) or any entry of ``MOTIONS``.

``drag`` follows the gizmo (``DraggedObject``); every registered motion starts
from the preset's own values when the preset has that motion, else from its
registry example (``table_controls.starting``), with the Object folder's
controls applied. Timed motions start at the moment they are chosen (``Delayed``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ...mat2 import Vec2
from ...scenario.motions import MOTIONS
from ...scenario.objects import DraggedObject, Motion, ObjectState, states

__all__ = ["DRAG", "Delayed", "make_motion", "modes"]

DRAG = "drag"


def modes() -> tuple[str, ...]:
    return (DRAG, *MOTIONS.names)


@dataclass(frozen=True)
class Delayed:
    """A motion started at ``t0``: ``state(t) = motion.state(t − t0)``."""

    motion: Motion
    t0: float

    def state(self, t: float) -> ObjectState:
        return self.motion.state(t - self.t0)

    def states(self, times: np.ndarray) -> np.ndarray:
        """``state`` at each of ``times``, (N, 3, d): the motion's own (``objects.states``), ``t0`` later."""
        return states(self.motion, np.asarray(times, dtype=float) - self.t0, len(self.motion.state(0.0).position))


def make_motion(mode: str, spec: Any, x0_world: Vec2, t_now: float, start: Vec2 | None = None) -> Motion:
    """The motion for ``mode``: ``spec`` (a MOTIONS entry) started now, or for ``drag`` a dragged LED
    starting at ``start`` (default: where ``spec`` puts the object at t = 0)."""
    if mode == DRAG:
        return DraggedObject(start if start is not None else spec.build(x0_world).state(0.0).position)
    return Delayed(spec.build(x0_world), t_now)
