"""What one rendered frame of a live session shows: a ``Snapshot``, small and picklable, sent by its worker.

``LivePhysics.snapshot`` makes one; the viser process's session mirrors it (``linked_simulation``) and
draws it (``session/frame.py``).
"""

from __future__ import annotations

from typing import NamedTuple

from ...physics.plant import JointState
from ...run.step_sample import StepSample

__all__ = ["Snapshot"]


class Snapshot(NamedTuple):
    """One frame's state of a live simulation.

    epoch:     the number of resets applied (a view ignores snapshots from before its last reset)
    t, steps:  simulated time, s, and control steps since the reset
    joints:    θ, θ̇ at t
    bodies:    (link name, (x, y, z), yaw, (w, x, y, z) or None) of every body, world frame, for
               drawing (the quaternion is the full rotation of a 3-D arm's link; a planar one's is its yaw)
    x_obj:     the object's true position at t, m (d floats)
    samples:   samples for the live plots since the previous snapshot (HISTORY_HZ)
    last:      the last step's sample (None before the first step or after a divergence)
    playing, speed, rtf: pacing (RTF = simulated s / wall s over the last window)
    error, error_count: the last divergence or failure, and how many there were
    contact_peak: the largest |F_c| of the current or last touch, N (over plant substeps)
    contact_run_peak: the largest |F_c| since the reset, N
    lag:       how late its worker has lately run its sessions, s (``worker.Lateness``; 0 in-process)
    """

    epoch: int
    t: float
    steps: int
    joints: JointState
    bodies: tuple[tuple[str, tuple[float, float, float], float, tuple[float, ...] | None], ...]
    x_obj: tuple[float, ...]
    samples: tuple[StepSample, ...]
    last: StepSample | None
    playing: bool
    speed: float
    rtf: float
    error: str | None
    error_count: int
    contact_peak: float = 0.0
    lag: float = 0.0
    contact_run_peak: float = 0.0
