"""Which frame a camera that sees X_r hands the law at each step, worked out before a compiled run.

``vision.VisionSensor`` exposes a frame at the first control step at or after each k / rate (every
step without a rate), draws its position error (uniform in [−w, w] per axis, w = noise +
noise_per_m · |X_o − S|) and then, with ``dropout``, whether it is lost (never the first), from one
seeded Generator in that order; the frame arrives latency (+ |X_o − S| / 343 m/s with
``time_of_flight``) later and is used from the first step at or after its arrival; before the
first arrives the law sees a frame exposed before the run. None of that depends on the arm: only
the frame's X_r = X_o − X + e, Ẋ_r and, with the "true" estimator, Ẍ_r = Ẍ_o − (Ẋ(t_e + dt) − Ẋ(t_e))/dt
do, and the loop forms those from X, Ẋ at the exposure step (``run_kernel``). So the schedule is
replayed here with the sensor's own comparisons and draws: for each step, the exposure step of the
frame in use (−1: the one before the run; the step itself: a frame used at its own exposure, which
closes the loop as an object camera does), and each exposure's error.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from ..scenario.sensor_kinds import SOUND_SPEED

__all__ = ["BEFORE_THE_RUN", "schedule"]

BEFORE_THE_RUN = -1  # the frame in use is the one exposed before the run


def schedule(sensor, positions: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """(frames (N,) int, errors (N, d)) for a ``VisionSensor`` that sees X_r, from X_o at each of N steps:
    frames[k] the exposure step of the frame the law reads at step k (module docstring), errors[j]
    the position error drawn for the frame exposed at step j (0 at other steps)."""
    spec, origin, eps = sensor.spec, sensor.origin, 1e-6 * dt
    rows, d = positions.shape
    rng = np.random.default_rng(spec.seed)
    frames, errors = np.empty(rows, dtype=np.int64), np.zeros((rows, d))
    ranged = origin is not None and (spec.noise_per_m or spec.time_of_flight)
    queue: deque = deque()
    current, next_frame = None, 0
    for k, position in enumerate(positions.tolist()):
        t = k * dt
        if spec.rate is None or t >= next_frame / spec.rate - eps:
            width, late = spec.noise, spec.latency
            if ranged:
                reach = math.dist(position, origin)
                width += spec.noise_per_m * reach
                late += reach / SOUND_SPEED if spec.time_of_flight else 0.0
            if width:
                errors[k] = rng.uniform(-width, width, d)
            lost = spec.dropout and rng.random() < spec.dropout and (queue or current is not None)
            if not lost:
                queue.append((t + late, k))
            if spec.rate is not None:
                next_frame = math.floor(t * spec.rate + 1e-6) + 1
        while queue and t >= queue[0][0] - eps:
            current = queue.popleft()[1]
        if current is None:
            current = BEFORE_THE_RUN
        own = current == BEFORE_THE_RUN and t + spec.latency < eps  # (exposed at −latency = 0: closes the loop)
        frames[k] = k if own else current
    return frames, errors
