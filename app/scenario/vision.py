"""A vision sensor in the loop: the paper's PSD camera (Sec. V) and its conclusion's worries.

A frame is exposed at k / rate and reaches the controller ``latency`` later;
between frames the last one is held. Exposures and arrivals are read on the
control clock: a frame is taken at the first control step at or after its
instant and used from the first step at or after its arrival (so a latency
is a pure delay of whole control periods). Each frame's position carries a
uniform error in [−noise, noise] per axis (reproducible per ``seed``); a frame
is lost with probability ``dropout`` (the last one is held; the first is
never lost). Until the first frame arrives the controller sees what a frame
exposed before the run shows: the state at rest, the arm at X(0) with Ẋ = Ẍ = 0
and the object as at t = 0 (at the first frame's measured position).

``estimator`` says how Ẋ_o, Ẍ_o reach the law: "true" — the exact velocity
and acceleration at the exposure instant (delayed with the position);
"difference", "filter" — estimated from the received positions alone
(``estimators``).

``measures`` = "object": the camera sees X_o (the arm's own Ẋ, Ẍ close eq. 8's
loop at the control instant, docs/design.md §2). "relative": it sees X_r = X_o − X, so
X_r, Ẋ_r, Ẍ_r reach the law delayed (``RelativeState``) and the delay acts on
the arm's own motion: for a fixed object, eq. 9 becomes
M_e Ẍ + B_e Ẋ + K_e dX = −(M_o s² + B_o s + K_o) X e^{−sτ}. With "true", Ẍ_r at
the exposure instant uses the arm's mean acceleration over the control step
that followed it; a frame used at its own exposure step closes the loop as
the "object" camera does (nothing has happened yet to delay).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from ..exceptions import ParameterError
from .estimators import DifferenceEstimator, FilterEstimator, Vec
from .keys import Dropdown, IntSlider, Slider, key
from .objects import ObjectState
from .sensor import SENSORS, ObjectSensor, PerfectSensor, RelativeState, Seen
from .sensor_kinds import KINDS, SOUND_SPEED

ESTIMATORS = ("true", "difference", "filter")
MEASURES = ("object", "relative")
OCCLUDERS = ("objects", "arm")  # what may hide an object from the camera (``[sensor] occluders``)


@dataclass(frozen=True)
class RateSlider(Slider):
    """The frame rate's slider: 0 stands for "a frame every control step" (rate = None)."""

    def to_gui(self, value: float | None) -> float:
        return 0.0 if value is None else float(value)

    def from_gui(self, value: float) -> float | None:
        return None if value <= 0.0 else float(value)


@dataclass(frozen=True, kw_only=True)
class SensorSpec:
    """The ``[sensor]`` table (docs/design.md §4).

    rate:      frames per second, Hz; None = a frame every control step
    latency:   exposure → controller, s
    noise:     half-width of the uniform position error per axis, m (the paper's PSD camera: 0.003)
    seed:      the noise and dropout are reproducible per seed
    dropout:   probability that a frame is lost, in [0, 1)
    estimator: "true" | "difference" | "filter" (how Ẋ_o, Ẍ_o are obtained)
    cutoff:    the filter's corner frequency, Hz
    measures:  "object" (sees X_o) | "relative" (sees X_r = X_o − X)
    camera:    where the camera is, m from X(0) (d entries); None: it sees through everything
    occluders: what hides an object from the camera: "objects" (the other objects), "arm" (its links)
    hold:      how long the last measurement of a hidden object is kept, s (then it counts for nothing)
    arm_radius: the links' capsule radius when "arm" occludes, m
    kind:      a real sensor's profile ("camera", "magnetic", "ultrasonic": ``sensor_kinds``), or None
    noise_per_m: the noise's growth with the range |X_o − S| from the sensor S (``camera``, else X(0)), m/m
    time_of_flight: each frame is later by the range / 343 m/s (an ultrasonic beacon's flight time)
    """

    rate: float | None = key(
        "float",
        None,
        lo=0.0,
        hi=1e6,
        lo_open=True,
        doc="Hz",
        control=RateSlider("frame rate (Hz, 0 = every step)", 0.0, 1000.0, 5.0),
    )
    latency: float = key("float", 0.0, lo=0.0, hi=10.0, control=Slider("latency (s)", 0.0, 0.2, 0.005))
    noise: float = key("float", 0.0, lo=0.0, hi=1.0, control=Slider("noise (m, +-)", 0.0, 0.01, 0.0005))
    seed: int = key("int", 0, lo=0.0, hi=2.0**63, control=IntSlider("noise seed", 0.0, 100.0, 1.0))
    dropout: float = key("float", 0.0, lo=0.0, hi=0.99, control=Slider("dropout (-)", 0.0, 0.9, 0.05))
    estimator: str = key("str", "true", choices=ESTIMATORS, control=Dropdown("estimator"))
    cutoff: float = key("float", 20.0, lo=0.0, hi=1e5, lo_open=True, control=Slider("cutoff (Hz)", 1.0, 100.0, 1.0))
    measures: str = key("str", "object", choices=MEASURES, control=Dropdown("measures"))
    camera: tuple[float, ...] | None = key("vector", None, doc="m, from X(0)")
    occluders: tuple[str, ...] = key("names", ("objects",))
    hold: float = key("float", 0.0, lo=0.0, hi=10.0, doc="s")
    arm_radius: float = key("float", 0.03, lo=0.0, hi=1.0, doc="m")
    kind: str | None = key("str", None, choices=KINDS)
    noise_per_m: float = key("float", 0.0, lo=0.0, hi=1.0, doc="m per m of range")
    time_of_flight: bool = key("bool", False)

    def __post_init__(self) -> None:
        if self.camera is not None:
            object.__setattr__(self, "camera", tuple(float(c) for c in self.camera))
        unknown = [name for name in self.occluders if name not in OCCLUDERS]
        if unknown:
            raise ParameterError("sensor.occluders", f"'{unknown[0]}' is not one of {', '.join(OCCLUDERS)}")

    def build(self, dt: float) -> ObjectSensor:
        return build_sensor(self, dt)

    @property
    def perfect(self) -> bool:
        """Every step, no delay, no noise, no loss, true derivatives of X_o: the paper's simulation."""
        return (
            self.rate is None
            and self.latency == 0.0
            and self.noise == 0.0
            and self.dropout == 0.0
            and self.estimator == "true"
            and self.measures == "object"
            and self.noise_per_m == 0.0
            and not self.time_of_flight
        )


def build_sensor(spec: SensorSpec, dt: float) -> ObjectSensor:
    """The sensor for a simulation with control period ``dt`` (PerfectSensor when nothing is imperfect)."""
    return PerfectSensor() if spec.perfect else VisionSensor(spec, dt)


class VisionSensor:
    """Frames of X_o (or X_r) at ``rate``, ``latency`` late, noisy, lossy; see the module doc."""

    def __init__(self, spec: SensorSpec, dt: float) -> None:
        self.spec, self.dt = spec, dt
        self.origin: Vec | None = None  # the sensor's place S, world (``place``): the range |X_o − S|
        self._eps = 1e-6 * dt
        self._relative = spec.measures == "relative"
        self._estimator = {
            "difference": DifferenceEstimator,
            "filter": lambda: FilterEstimator(spec.cutoff),
            "true": lambda: None,
        }[spec.estimator]()
        self.reset()

    def place(self, origin) -> None:
        """Where the sensor is, world, m: ranges for ``noise_per_m`` and ``time_of_flight``."""
        self.origin = tuple(float(c) for c in origin)

    def reset(self) -> None:
        self._rng = np.random.default_rng(self.spec.seed)
        self._in_flight: deque[list] = deque()  # frames in flight: [arrival, exposure, p, v, a]
        self._k = 0  # index of the next frame (rate set)
        self._frame: list | None = None  # the newest received frame
        self._derivs: tuple[Vec, Vec] | None = None  # estimator output for it
        self._pending: tuple[list, Vec] | None = None  # relative "true": (frame, Ẋ at exposure)
        if self._estimator is not None:
            self._estimator.reset()

    def measure(self, true_state: ObjectState, t: float, x_ee: Vec, xdot_ee: Vec) -> Seen:
        if self._pending is not None:  # Ẍ_r(t_e) = Ẍ_o(t_e) − Ẍ(t_e), Ẍ(t_e) = (Ẋ(t_e + dt) − Ẋ(t_e)) / dt
            frame, xdot_then = self._pending
            frame[4] = tuple(a - (x1 - x0) / self.dt for a, x1, x0 in zip(frame[4], xdot_ee, xdot_then))
            self._pending = None
        rate = self.spec.rate
        if rate is None or t >= self._k / rate - self._eps:
            self._expose(true_state, t, x_ee, xdot_ee)
            if rate is not None:
                self._k = math.floor(t * rate + 1e-6) + 1
        queue = self._in_flight
        while queue and t >= queue[0][0] - self._eps:
            self._receive(queue.popleft())
        if self._frame is None:  # nothing has arrived yet: a frame exposed before the run
            self._frame, self._derivs = self._before_the_run(queue[0]), None
        return self._output(true_state, t, x_ee, xdot_ee)

    def _expose(self, true_state: ObjectState, t: float, x_ee: Vec, xdot_ee: Vec) -> None:
        p, v = tuple(true_state.position), tuple(true_state.velocity)
        if self._relative:
            p, v = tuple(a - b for a, b in zip(p, x_ee)), tuple(a - b for a, b in zip(v, xdot_ee))
        noise, late = self.spec.noise, self.spec.latency
        if self.origin is not None and (self.spec.noise_per_m or self.spec.time_of_flight):
            reach = math.dist(true_state.position, self.origin)  # the range from the sensor, m
            noise += self.spec.noise_per_m * reach
            late += reach / SOUND_SPEED if self.spec.time_of_flight else 0.0
        if noise:  # (one draw per axis)
            p = tuple(a + e for a, e in zip(p, self._rng.uniform(-noise, noise, len(p)).tolist()))
        lost = self.spec.dropout and self._rng.random() < self.spec.dropout and (self._in_flight or self._frame)
        if lost:
            return
        frame = [t + late, t, p, v, tuple(true_state.acceleration)]
        if self._relative and self._estimator is None:
            self._pending = (frame, xdot_ee)
        self._in_flight.append(frame)

    def _before_the_run(self, first: list) -> list:
        """A frame exposed at t < 0, of the state at rest: the first frame's position and the
        object's rates at t = 0, with the arm still (a relative camera's Ẍ_r = Ẍ_o, not the arm's
        own first-step acceleration, which the first frame's Ẍ_r is given one step later)."""
        _, _, p, v, a = first
        return [0.0, -self.spec.latency, p, v, tuple(a)]

    def _receive(self, frame: list) -> None:
        self._frame = frame
        self._derivs = None if self._estimator is None else self._estimator.update(frame[1], frame[2])

    def _output(self, true_state: ObjectState, t: float, x_ee: Vec, xdot_ee: Vec) -> Seen:
        _, exposure, p, v, a = self._frame
        if self._estimator is not None:
            v, a = self._derivs or ((0.0,) * len(p), (0.0,) * len(p))
        elif self._relative and t - exposure < self._eps:  # used at its own exposure: close the loop now
            return ObjectState(tuple(x + c for x, c in zip(x_ee, p)), tuple(x + c for x, c in zip(xdot_ee, v)), a)
        if self._relative:
            return RelativeState(p, v, a)
        return ObjectState(p, v, a)


SENSORS.register("vision", SensorSpec)
