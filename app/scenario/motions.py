"""The ``[object]`` table's motions: one registry entry each (keys, GUI controls, constructor).

Positions are relative to the initial end-point X(0), with d entries (the robot's task dimension:
2, or 3 for a spatial arm; a vector key's default is padded with zeros); ``build(x0_world)`` gives the
world-frame ``Motion`` of ``objects``. The GUI starts a motion a preset does not
use from the shipped preset named in ``examples`` (Fig. 5's step, Fig. 4's
oscillation, Fig. 10's path), so no value is written twice.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..mat2 import FrozenArrays
from .keys import AngleSlider, Checkbox, Slider, key
from .objects import Motion, OscillateMotion, PathMotion, StepMotion, vec
from .registry import Registry

MOTIONS = Registry("object", "motion")


@dataclass(frozen=True, kw_only=True)
class Step(FrozenArrays):
    """The object sits at ``position`` (m from X(0)) from t = 0: a step input (Figs. 5, 9)."""

    position: np.ndarray = key("vector", doc="m, from X(0)")

    def build(self, x0_world) -> Motion:
        return StepMotion(vec(np.add(x0_world, self.position)))


@dataclass(frozen=True, kw_only=True)
class Oscillate(FrozenArrays):
    """X_o(t) = X(0) + center + amplitude sin(2π t / period + phase) u, u = direction / |direction| (Figs. 4, 6)."""

    center: np.ndarray = key("vector", (0.0, 0.0), doc="m, from X(0)")
    amplitude: float = key("float", lo=0.0, hi=5.0, control=Slider("Amplitude (m)", 0.0, 0.6, 0.01), doc="m")
    period: float = key("float", lo=0.0, hi=3600.0, lo_open=True, control=Slider("Period (s)", 0.2, 10.0, 0.1))
    direction: np.ndarray = key("vector", (1.0, 0.0), nonzero=True, control=AngleSlider("Direction (deg from x)"))
    phase_deg: float = key("float", 0.0, lo=-360.0, hi=360.0, doc="deg")

    def build(self, x0_world) -> Motion:
        return OscillateMotion(
            vec(np.add(x0_world, self.center)),
            self.amplitude,
            self.period,
            vec(self.direction),
            math.radians(self.phase_deg),
        )


@dataclass(frozen=True, kw_only=True)
class Path(FrozenArrays):
    """Piecewise-linear through ``waypoints`` (m from X(0)) at ``speed``, closed when ``loop`` (Fig. 10)."""

    waypoints: np.ndarray = key("points", doc="m, from X(0)")
    speed: float = key("float", 0.2, lo=0.0, hi=10.0, lo_open=True, control=Slider("Speed (m/s)", 0.01, 1.0, 0.01))
    loop: bool = key("bool", True, control=Checkbox("Loop"))

    def build(self, x0_world) -> Motion:
        return PathMotion(tuple(vec(np.add(x0_world, p)) for p in self.waypoints), self.speed, self.loop)


MOTIONS.register("step", Step, example="fig5")
MOTIONS.register("oscillate", Oscillate, example="fig4", placed_by="center")
MOTIONS.register("path", Path, example="fig10", placed_by="waypoints")
