"""The one place the object's measured state passes before the controller sees it.

The paper measures the LED with a PSD camera (Sec. V, ±3 mm error); its
conclusion worries about video-rate sampling and delay. A sensor maps the true
``ObjectState`` at time t to the measured one. ``PerfectSensor`` is the
paper's simulation (Sec. IV); a vision model (frame rate, latency, noise)
implements the same ``measure``.
"""

from __future__ import annotations

from typing import Protocol

from .objects import ObjectState


class ObjectSensor(Protocol):
    def measure(self, true_state: ObjectState, t: float) -> ObjectState: ...

    def reset(self) -> None: ...


class PerfectSensor:
    """Measures exactly what is there, with no delay."""

    def measure(self, true_state: ObjectState, t: float) -> ObjectState:
        return true_state

    def reset(self) -> None:
        pass
