"""How Ẋ_o, Ẍ_o reach the law when only measured positions arrive (``[sensor] estimator``).

Each estimator is fed the received frames (exposure instant t_k, measured
position p_k), in order, and answers the velocity and acceleration estimates
at t_k. Both work per axis, on tuples of the task space's d floats (2 planar, 3 in space).
"""

from __future__ import annotations

import math

Vec = tuple[float, ...]  # a position, velocity or acceleration: the task space's d floats


class DifferenceEstimator:
    """Backward differences of the received frames, h_k = t_k − t_{k−1}:

        v_k = (p_k − p_{k−1}) / h_k  ≈ Ẋ(t_k − dt_frame/2)      a_k = (v_k − v_{k−1}) / h_k  ≈ Ẍ(t_k − dt_frame)

    Started consistently: before the first frame the object is at rest (what frames exposed
    before the run show, ``vision``), so v_0 = 0, a_0 = 0 and the first difference's velocity
    v_1 comes with its acceleration a_1 = v_1 / h_1. Every acceleration is then the difference of
    the velocities given, Σ_{j ≤ k} a_j h_j = v_k: M_o Ẍ_o imparts no momentum that B_o Ẋ_o does not
    account for. (Starting a only at the third frame, a_2 = (v_2 − v_1)/h, left v_1 without its
    acceleration: a kick of M_o v_1 that the ±3 mm noise makes up to metres per second.)
    Noise of half-width n is amplified to ~n/dt_frame in v and ~n/h² in a: the reason for
    ``FilterEstimator``.
    """

    def __init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        self._t: float | None = None
        self._p: Vec = ()
        self._v: Vec = ()  # the object at rest before the first frame (zeros once the first frame says d)

    def update(self, t: float, p: Vec) -> tuple[Vec, Vec]:
        if self._t is None or t <= self._t:
            self._t, self._p = t, p
            self._v = self._v or (0.0,) * len(p)
            return (0.0,) * len(p), (0.0,) * len(p)
        dt_frame = t - self._t
        v = tuple((p[i] - self._p[i]) / dt_frame for i in range(len(p)))
        a = tuple((v[i] - self._v[i]) / dt_frame for i in range(len(p)))
        self._t, self._p, self._v = t, p, v
        return v, a


class FilterEstimator:
    """A critically damped second-order state-variable filter, ω = 2π·cutoff, per axis:

        p̂'' = ω² (p − p̂) − 2ω p̂'        Ẋ ≈ p̂',   Ẍ ≈ p̂''

    i.e. p̂ = H(s) p, Ẋ ≈ s H(s) p, Ẍ ≈ s² H(s) p with H(s) = ω² / (s + ω)².
    Between frames the input is the straight line from the previous position to
    the new one (known when the new frame arrives), and the state is advanced
    exactly: with slope g = (p_k − p_{k−1}) / dt_frame, e = p̂ − p, the shifted state
    (e + 2g/ω, p̂' − g) obeys the unforced filter, whose flow over dt_frame is
    e^{−ωh} [[1 + ωh, dt_frame], [−ω²h, 1 − ωh]]. The first frame starts the filter at rest on it.
    """

    def __init__(self, cutoff_hz: float) -> None:
        self.omega = 2.0 * math.pi * cutoff_hz
        self.reset()

    def reset(self) -> None:
        self._t: float | None = None
        self._p: Vec = ()  # the previous frame's position
        self._ph: list[float] = []  # p̂
        self._vh: list[float] = []  # p̂'

    def update(self, t: float, p: Vec) -> tuple[Vec, Vec]:
        w = self.omega
        if self._t is None or t <= self._t:
            self._t, self._p, self._ph, self._vh = t, p, list(p), [0.0] * len(p)
            return (0.0,) * len(p), (0.0,) * len(p)
        dt_frame = t - self._t
        decay = math.exp(-w * dt_frame)
        acc = [0.0] * len(p)
        for i in range(len(p)):
            g = (p[i] - self._p[i]) / dt_frame
            e, v = self._ph[i] - self._p[i] + 2.0 * g / w, self._vh[i] - g
            e, v = (
                decay * ((1.0 + w * dt_frame) * e + dt_frame * v),
                decay * (-w * w * dt_frame * e + (1.0 - w * dt_frame) * v),
            )
            e, v = e - 2.0 * g / w, v + g
            self._ph[i], self._vh[i] = p[i] + e, v
            acc[i] = -w * w * e - 2.0 * w * v
        self._t, self._p = t, p
        return tuple(self._vh), tuple(acc)
