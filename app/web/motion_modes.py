"""The LED's motion in the app: the four modes of the Object folder, built from the preset.

``drag`` follows the gizmo (``DraggedObject``); ``step``, ``oscillate`` and ``path``
use the preset's own numbers when the preset has that motion, else defaults
like Fig. 4's. Timed motions start at the moment they are chosen (``Delayed``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..mat2 import Vec2
from ..scenario.objects import DraggedObject, Motion, ObjectState, OscillateMotion, PathMotion, StepMotion
from ..scenario.preset import ObjectSpec

MODES = ("drag", "step", "oscillate", "path")
DEFAULT_STEP = (0.15, 0.0)  # m from X(0), as Fig. 5
DEFAULT_CENTER = (0.45, 0.0)  # m from X(0), as our Fig. 4
DEFAULT_PATH = ((0.0, 0.3), (0.0, 0.12), (0.12, 0.12), (0.12, -0.12), (-0.12, -0.12), (-0.12, 0.12), (0.0, 0.12))
DEFAULT_SPEED = 0.1  # m/s


class Delayed:
    """A motion started at ``t0``: ``state(t) = motion.state(t − t0)``."""

    def __init__(self, motion: Motion, t0: float) -> None:
        self.motion, self.t0 = motion, t0

    def state(self, t: float) -> ObjectState:
        return self.motion.state(t - self.t0)


@dataclass(frozen=True)
class Oscillation:
    """The Object folder's oscillation sliders: amplitude (m), period (s), direction (deg from x)."""

    amplitude: float
    period: float
    direction_deg: float


def _at(x0: np.ndarray, offset) -> Vec2:
    p = x0 + np.asarray(offset, dtype=float)
    return (float(p[0]), float(p[1]))


def make_motion(
    mode: str, spec: ObjectSpec, x0_world: Vec2, t_now: float, oscillation: Oscillation, start: Vec2 | None = None
) -> Motion:
    """The motion for ``mode``; ``start`` is where a dragged LED begins (default: the preset's X_o(0))."""
    x0 = np.asarray(x0_world, dtype=float)
    if mode == "drag":
        return DraggedObject(start if start is not None else spec.build(x0).state(0.0).position)
    if mode == "step":
        return StepMotion(_at(x0, spec.position if spec.motion == "step" else DEFAULT_STEP))
    if mode == "oscillate":
        own = spec.motion == "oscillate"
        angle = math.radians(oscillation.direction_deg)
        return Delayed(
            OscillateMotion(
                _at(x0, spec.center if own else DEFAULT_CENTER),
                oscillation.amplitude,
                max(oscillation.period, 0.2),
                (math.cos(angle), math.sin(angle)),
                math.radians(spec.phase_deg) if own else math.pi / 2,
            ),
            t_now,
        )
    own = spec.motion == "path"
    points = tuple(_at(x0, p) for p in (spec.waypoints if own else DEFAULT_PATH))
    return Delayed(PathMotion(points, spec.speed if own else DEFAULT_SPEED), t_now)
