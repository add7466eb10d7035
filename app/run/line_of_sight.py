"""Occlusion in a run: which objects the camera sees at each control step, and what the
controller keeps of a hidden one (``[sensor] camera``, ``occluders``, ``hold``; docs/design.md §2).

At each control instant the true positions decide (``physics.occlusion.seen_flags``): object k is
seen when nothing among the occluders lies across the segment camera → X_o,k. A seen object's
measurement (the sensor's, with its rate, latency and noise) reaches the law; a hidden one's last
measurement is kept for ``hold`` s, and after that the object contributes nothing (no F_o,k, no
link-sphere force): the occluder, which the camera does see, is what the virtual impedance answers.
Object 0 (``[object]``, the LED) has the radius ``LED_RADIUS`` as an occluder.
"""

from __future__ import annotations

from ..physics.occlusion import seen_flags
from ..physics.whole_arm import chain_positions
from ..scenario.object_set import DEFAULT_RADIUS
from ..scenario.sensor_kinds import needs_line_of_sight

__all__ = ["LED_RADIUS", "Sight", "sight_for"]

LED_RADIUS = DEFAULT_RADIUS  # m: object 0's size as an occluder
_EPS = 1e-9  # s


class Sight:
    """The camera (world, m), what occludes, the hold (s); the last seen measurement of each object."""

    def __init__(self, camera, radii, objects: bool, arm: bool, hold: float, arm_radius: float) -> None:
        self.camera, self.radii = tuple(camera), tuple(radii)
        self.objects, self.arm, self.hold, self.arm_radius = objects, arm, hold, arm_radius
        self.reset()

    def resized(self, radii) -> Sight:
        """The same camera, occluders and hold for objects of ``radii`` (one added or removed), m; its
        memory of hidden objects starts empty."""
        return Sight(self.camera, radii, self.objects, self.arm, self.hold, self.arm_radius)

    def reset(self) -> None:
        self._last: list = [None] * len(self.radii)
        self._since: list[float] = [0.0] * len(self.radii)

    def flags(self, robot, q, positions) -> tuple[bool, ...]:
        """Seen (True) or hidden, per object, for the arm at θ = ``q`` and the true ``positions``."""
        links = ()
        if self.arm:
            chain = chain_positions(robot, q).tolist()
            links = tuple(zip(chain[:-1], chain[1:]))
        radii = self.radii if self.objects else (0.0,) * len(self.radii)
        return seen_flags(self.camera, positions, radii, links, self.arm_radius)

    def keep(self, t: float, flags, measured) -> list:
        """What the controller has of each object: its measurement when seen, the last one for
        ``hold`` s after it was hidden, else None (it contributes nothing)."""
        out = []
        for k, (seen, state) in enumerate(zip(flags, measured)):
            if seen:
                self._last[k], self._since[k] = state, t
                out.append(state)
            elif self._last[k] is not None and t - self._since[k] <= self.hold + _EPS:
                out.append(self._last[k])
            else:
                out.append(None)
        return out


def sight_for(spec, x0_world, radii) -> Sight | None:
    """The run's ``Sight`` from a ``[sensor]`` entry (None: no camera position, nothing occludes)."""
    camera = getattr(spec, "camera", None)
    if camera is None or not needs_line_of_sight(spec):  # a magnetic tracker sees through everything
        return None
    world = tuple(float(x) + float(c) for x, c in zip(x0_world, camera))
    occluders = spec.occluders
    return Sight(world, radii, "objects" in occluders, "arm" in occluders, spec.hold, spec.arm_radius)
