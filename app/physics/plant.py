"""The arm itself: eq. 1 with joint friction, integrated by semi-implicit Euler.

The controller's torque is held over the control period (zero-order hold) and
the plant may take ``substeps`` shorter steps within it, as a real sampled
controller would see (Fig. 9's 2.6 ms sampling).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from .robot import Robot

Load = Callable[[np.ndarray, np.ndarray, float], "np.ndarray | None"]


class JointState(NamedTuple):
    """θ, rad (n,) and θ̇, rad/s (n,)."""

    q: np.ndarray
    v: np.ndarray


def plant_step(
    robot: Robot,
    state: JointState,
    tau: np.ndarray,
    dt: float,
    substeps: int = 1,
    tau_ext: np.ndarray | None = None,
    load: Load | None = None,
) -> JointState:
    """Advance eq. 1 by ``dt`` with τ held: v ← v + θ̈ h_sub, θ ← θ + v h_sub, h_sub = dt / substeps.

    tau_ext: Jᵀ F_ext, the external force mapped to joints, held (None: none).
    load:    an external joint torque re-evaluated at every substep, ``load(θ, θ̇, s)`` at the
             substep's offset s into the period (a contact, ``physics.contact.ContactLoad``).
    """
    q, v = state
    tau_total = tau if tau_ext is None else tau + tau_ext
    h_sub = dt / substeps
    for i in range(substeps):
        tau_i = tau_total
        if load is not None:
            extra = load(q, v, i * h_sub)
            if extra is not None:
                tau_i = tau_total + extra
        v = v + robot.forward_dynamics(q, v, tau_i) * h_sub
        q = q + v * h_sub
    return JointState(q, v)
