"""Object motions X_o(t) (the LED of the paper), world frame, as tuples of d floats (``mat2.Vec2``
for the planar arms, d = 3 for a spatial one; the planar case keeps its scalar code).

Each motion answers ``state(t)`` with position, velocity and acceleration; the
controller never reads these directly but through ``vbic_demo.scenario.sensor``.
``DraggedObject`` follows a target set by the user (the web app's LED) through a
critically damped filter, so a drag has finite velocity and acceleration.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field
from typing import NamedTuple, Protocol

import numpy as np

from ..exceptions import ParameterError
from ..mat2 import ZERO2, Vec2


class ObjectState(NamedTuple):
    """X_o (m), Ẋ_o (m/s), Ẍ_o (m/s²) in the world frame."""

    position: Vec2
    velocity: Vec2
    acceleration: Vec2


def vec(v) -> tuple[float, ...]:
    """A task-space vector of any dimension d as a tuple of floats."""
    return tuple(float(c) for c in v)


def at_rest(position) -> ObjectState:
    zero = (0.0,) * len(position)
    return ObjectState(vec(position), zero, zero)


class Motion(Protocol):
    def state(self, t: float) -> ObjectState: ...


def states(motion: Motion, times: np.ndarray, d: int) -> np.ndarray:
    """X_o, Ẋ_o, Ẍ_o at each of ``times`` as one (N, 3, d) array: the motion's own ``states`` (the same
    formulas as ``state`` on arrays) where it has one, else ``state`` at each time."""
    own = getattr(motion, "states", None)
    if own is not None:
        return own(np.asarray(times, dtype=float))
    out = np.empty((len(times), 3, d))
    for k, t in enumerate(np.asarray(times, dtype=float).tolist()):
        out[k] = motion.state(t)
    return out


@dataclass(frozen=True)
class StepMotion:
    """The object sits at ``position`` from t = 0 (Figs. 5, 9: a step input)."""

    position: Vec2

    def __post_init__(self) -> None:
        _finite("object.position", *self.position)

    def state(self, t: float) -> ObjectState:
        zero = ZERO2 if len(self.position) == 2 else (0.0,) * len(self.position)
        return ObjectState(self.position, zero, zero)

    def states(self, times: np.ndarray) -> np.ndarray:
        out = np.zeros((len(times), 3, len(self.position)))
        out[:, 0] = self.position
        return out


def _finite(key: str, *values: float) -> None:
    """The one check of every motion's numbers, whether from a preset, ``--set`` or a slider."""
    if not all(math.isfinite(v) for v in values):
        raise ParameterError(key, "must be finite")


@dataclass(frozen=True)
class OscillateMotion:
    """X_o(t) = c + A sin(2π t / T + φ₀) u, u = direction / |direction| (Figs. 4, 6)."""

    center: Vec2
    amplitude: float
    period: float
    direction: Vec2
    phase_rad: float = 0.0

    def __post_init__(self) -> None:
        _finite("object.center", *self.center)
        _finite("object.direction", *self.direction)
        _finite("object.phase_deg", self.phase_rad)
        if not (math.isfinite(self.period) and self.period > 0.0):
            raise ParameterError("object.period", f"must be a finite number of seconds > 0, got {self.period}")
        if not (math.isfinite(self.amplitude) and self.amplitude >= 0.0):
            raise ParameterError("object.amplitude", f"must be a finite length >= 0 m, got {self.amplitude}")
        if math.hypot(*self.direction) == 0.0:
            raise ParameterError("object.direction", f"must not be {[0] * len(self.direction)}")

    def state(self, t: float) -> ObjectState:
        if len(self.center) != 2:
            return self._state_nd(t)
        w = 2.0 * math.pi / self.period
        norm = math.hypot(*self.direction)
        ux, uy = self.direction[0] / norm, self.direction[1] / norm
        a = self.amplitude
        s, c = math.sin(w * t + self.phase_rad), math.cos(w * t + self.phase_rad)
        return ObjectState(
            (self.center[0] + a * s * ux, self.center[1] + a * s * uy),
            (a * w * c * ux, a * w * c * uy),
            (-a * w * w * s * ux, -a * w * w * s * uy),
        )

    def states(self, times: np.ndarray) -> np.ndarray:
        """``state`` at each of ``times``, (N, 3, d) (term by term the same products)."""
        w, a = 2.0 * math.pi / self.period, self.amplitude
        norm = math.hypot(*self.direction)
        u = np.array([d / norm for d in self.direction])
        phase = w * times + self.phase_rad
        s, c = np.sin(phase), np.cos(phase)
        out = np.empty((len(times), 3, len(u)))
        out[:, 0] = np.asarray(self.center) + (a * s)[:, None] * u
        out[:, 1] = (a * w * c)[:, None] * u
        out[:, 2] = (-a * w * w * s)[:, None] * u
        return out

    def _state_nd(self, t: float) -> ObjectState:
        w, a = 2.0 * math.pi / self.period, self.amplitude
        norm = math.hypot(*self.direction)
        s, c = math.sin(w * t + self.phase_rad), math.cos(w * t + self.phase_rad)
        u = [d / norm for d in self.direction]
        return ObjectState(
            tuple(p + a * s * ui for p, ui in zip(self.center, u)),
            tuple(a * w * c * ui for ui in u),
            tuple(-a * w * w * s * ui for ui in u),
        )


@dataclass(frozen=True)
class PathMotion:
    """Piecewise-linear path through ``waypoints`` at constant ``speed`` (Fig. 10's hand-held LED).

    With ``loop`` the path closes back to the first waypoint and repeats; without,
    the object stops at the last one. Acceleration is zero along each segment.
    """

    waypoints: tuple[Vec2, ...]
    speed: float
    loop: bool = True
    _starts: list[float] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        _finite("object.waypoints", *(c for p in self.waypoints for c in p))
        if not (math.isfinite(self.speed) and self.speed > 0.0):
            raise ParameterError("object.speed", f"must be a finite speed > 0 m/s, got {self.speed}")
        points = list(self.waypoints) + ([self.waypoints[0]] if self.loop else [])
        lengths = [math.dist(p, q) for p, q in zip(points, points[1:])]
        object.__setattr__(self, "_points", points)
        object.__setattr__(self, "_starts", [0.0, *np.cumsum(lengths).tolist()])

    def state(self, t: float) -> ObjectState:
        points, starts = self._points, self._starts
        total, s = starts[-1], self.speed * t
        if total <= 0.0 or (not self.loop and s >= total):
            return at_rest(points[-1])
        s %= total
        i = min(bisect.bisect_right(starts, s) - 1, len(points) - 2)
        length = starts[i + 1] - starts[i]
        if length <= 0.0:
            return at_rest(points[i])
        if len(points[i]) != 2:
            f, p, q = (s - starts[i]) / length, points[i], points[i + 1]
            return ObjectState(
                tuple(a + (b - a) * f for a, b in zip(p, q)),
                tuple((b - a) / length * self.speed for a, b in zip(p, q)),
                (0.0,) * len(p),
            )
        (x0, y0), (x1, y1) = points[i], points[i + 1]
        ux, uy = (x1 - x0) / length, (y1 - y0) / length
        f = s - starts[i]
        return ObjectState((x0 + ux * f, y0 + uy * f), (ux * self.speed, uy * self.speed), ZERO2)

    def states(self, times: np.ndarray) -> np.ndarray:
        """``state`` at each of ``times``, (N, 3, d) (the same formulas on arrays)."""
        return _path_states(self, times)


def _path_states(path: PathMotion, times: np.ndarray) -> np.ndarray:
    """``PathMotion.state`` at each of ``times``, (N, 3, d)."""
    points, starts = np.array(path._points, dtype=float), np.array(path._starts)
    n, d = len(times), points.shape[1]
    out = np.zeros((n, 3, d))
    total, s = starts[-1], path.speed * times
    if total <= 0.0:
        out[:, 0] = points[-1]
        return out
    stopped = np.zeros(n, dtype=bool) if path.loop else s >= total
    s = np.mod(s, total)
    i = np.minimum(np.searchsorted(starts, s, side="right") - 1, len(points) - 2)
    length = starts[i + 1] - starts[i]
    p, q = points[i], points[i + 1]
    moving = length > 0.0
    safe = np.where(moving, length, 1.0)[:, None]
    if d != 2:
        f = ((s - starts[i]) / safe[:, 0])[:, None]
        out[:, 0] = p + (q - p) * f
        out[:, 1] = (q - p) / safe * path.speed
    else:
        u = (q - p) / safe
        f = (s - starts[i])[:, None]
        out[:, 0] = p + u * f
        out[:, 1] = u * path.speed
    rest = ~moving
    out[rest, 0], out[rest, 1] = p[rest], 0.0
    out[stopped, 0], out[stopped, 1] = points[-1], 0.0
    return out


class DraggedObject:
    """An object the user moves: X_o follows ``target`` as  Ẍ_o = ω² (target − X_o) − 2 ω Ẋ_o.

    A critically damped filter (ω in rad/s), so that a jump of the target gives a
    smooth X_o with bounded Ẋ_o, Ẍ_o, as a hand moving the LED would. Mutable:
    owned by the loop; ``state(t)`` integrates (semi-implicit Euler) up to ``t``.
    """

    def __init__(self, position, omega: float = 25.0, dt_max: float = 0.001) -> None:
        self.omega, self.dt_max = omega, dt_max
        self.place(position)

    def place(self, position) -> None:
        """Teleport (a click on the plane = a step input): the object sits there at rest."""
        self.target = vec(position)
        self._state = at_rest(position)
        self._t: float | None = None

    def state(self, t: float) -> ObjectState:
        if self._t is None or t < self._t:
            self._t = t
        if len(self.target) != 2:
            return self._state_nd(t)
        while t - self._t > 1e-12:
            dt_step = min(self.dt_max, t - self._t)
            (px, py), (vx, vy), _ = self._state
            w = self.omega
            ax = w * w * (self.target[0] - px) - 2.0 * w * vx
            ay = w * w * (self.target[1] - py) - 2.0 * w * vy
            vx, vy = vx + ax * dt_step, vy + ay * dt_step
            self._state = ObjectState((px + vx * dt_step, py + vy * dt_step), (vx, vy), (ax, ay))
            self._t += dt_step
        return self._state

    def _state_nd(self, t: float) -> ObjectState:
        """``state`` for d ≠ 2 (numpy; the same filter per axis)."""
        w = self.omega
        p, v, _ = (np.array(c, dtype=float) for c in self._state)
        target, a = np.array(self.target), np.zeros(len(self.target))
        while t - self._t > 1e-12:
            dt_step = min(self.dt_max, t - self._t)
            a = w * w * (target - p) - 2.0 * w * v
            v = v + a * dt_step
            p = p + v * dt_step
            self._state = ObjectState(tuple(p.tolist()), tuple(v.tolist()), tuple(a.tolist()))
            self._t += dt_step
        return self._state
