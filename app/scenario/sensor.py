"""The one place the object's measured state passes before the controller sees it.

The paper measures the LED with a PSD camera (Sec. V, ±3 mm error); its
conclusion worries about video-rate sampling and delay. A sensor maps the true
``ObjectState`` at time t (and the end-point's own state, for a camera that
sees X_r) to what the controller sees. ``PerfectSensor`` is the paper's
simulation (Sec. IV); ``vision.VisionSensor`` adds frame rate, latency, noise,
dropout and derivative estimators (the ``[sensor]`` preset table).

What the controller sees is either an ``ObjectState`` (world frame: the law
forms X_r = X_o − X, dẊ_o, dẌ_o with the arm's current Ẋ, Ẍ, docs/design.md §2), or a
``RelativeState``: X_r, Ẋ_r, Ẍ_r as a camera looking at X_r delivered them
(delayed, estimated), which the law uses as they are — so the camera's delay
enters the loop.

The ``[sensor]`` table selects a sensor from ``SENSORS`` by ``model`` (absent, or
without ``model``: "vision", whose defaults are the perfect sensor). An entry is a
frozen dataclass declaring its keys (``keys.key``) whose ``build(dt)`` returns a
fresh ``ObjectSensor`` for a run with control period dt.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple, Protocol

from .estimators import Vec
from .objects import ObjectState
from .registry import Registry

SENSORS = Registry("sensor", "model", absent="vision", default="vision")


class RelativeState(NamedTuple):
    """X_r = X_o − X (m), Ẋ_r (m/s), Ẍ_r (m/s²) as measured by a camera that sees X_r."""

    x_r: Vec
    xdot_r: Vec
    xddot_r: Vec


Seen = ObjectState | RelativeState


class ObjectSensor(Protocol):
    def measure(self, true_state: ObjectState, t: float, x_ee: Vec, xdot_ee: Vec) -> Seen: ...

    def reset(self) -> None: ...


@dataclass(frozen=True, kw_only=True)
class PerfectSensor:
    """Measures exactly what is there, with no delay (stateless: it is its own sensor)."""

    def build(self, dt: float) -> ObjectSensor:
        return self

    def measure(self, true_state: ObjectState, t: float, x_ee: Vec, xdot_ee: Vec) -> Seen:
        return true_state

    def reset(self) -> None:
        pass


def seen_position(seen: Seen, x_ee: Vec) -> Vec:
    """Where the controller believes the object is, world frame, m (the CSV's xo_meas, yo_meas)."""
    if seen.__class__ is RelativeState:
        return tuple(x + c for x, c in zip(x_ee, seen.x_r))
    return seen.position


SENSORS.register("perfect", PerfectSensor)
