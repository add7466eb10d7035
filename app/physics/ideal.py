"""The ideal trajectory X_v (Fig. 9b): eq. 9 with eq. 8 integrated on its own in task space.

No arm, no joints: a point of inertia M_e under B_e, K_e and the same virtual
force rule (or the same ``[law]``: apf, cbf). e = X − X_v measures how exactly the arm realizes the designed
impedance. Same integrator as the plant (semi-implicit Euler, same substeps).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..mat2 import ZERO2, Vec2
from ..scenario.objects import ObjectState
from ..scenario.params import ControlParams
from .laws import other_law
from .several import combined
from .task_law import task_acceleration
from .task_law_nd import task_acceleration_nd


class TaskState(NamedTuple):
    """X_v, m and Ẋ_v, m/s, world frame."""

    x: Vec2
    xdot: Vec2


def ideal_step(
    state: TaskState,
    x_desired: Vec2,
    obj: ObjectState,
    params: ControlParams,
    dt: float,
    substeps: int = 1,
    f_ext: Vec2 = ZERO2,
    others: tuple = (),
) -> TaskState:
    """Advance X_v by ``dt``; the object, and F_ext (the measured contact force), held over the period
    as the controller sees them (``others``: objects 1 … n, joined by ``[virtual] combine``)."""
    (x0, x1), (v0, v1) = state
    h_sub = dt / substeps
    law = task_acceleration if params.law.kind == "vbic" else other_law
    if others:
        law = _with_others(others)
    for _ in range(substeps):
        a0, a1 = law((x0, x1), (v0, v1), x_desired, obj, params, f_ext).xddot
        v0, v1 = v0 + a0 * h_sub, v1 + a1 * h_sub
        x0, x1 = x0 + v0 * h_sub, x1 + v1 * h_sub
    return TaskState((x0, x1), (v0, v1))


def ideal_step_nd(
    state: TaskState,
    x_desired,
    obj: ObjectState,
    params: ControlParams,
    dt: float,
    substeps: int = 1,
    f_ext=None,
    others: tuple = (),
) -> TaskState:
    """``ideal_step`` for a task of any dimension d (``task_law_nd``; X_v, Ẋ_v tuples of d floats)."""
    x, v = np.array(state.x, dtype=float), np.array(state.xdot, dtype=float)
    h_sub = dt / substeps
    law = task_acceleration_nd if params.law.kind == "vbic" else other_law
    if others:
        law = _with_others(others)
    for _ in range(substeps):
        v = v + np.asarray(law(x, v, x_desired, obj, params, f_ext).xddot) * h_sub
        x = x + v * h_sub
    return TaskState(tuple(x.tolist()), tuple(v.tolist()))


def _with_others(others: tuple):
    """The law of eq. 9 seeing object 0 and ``others`` (``several.combined``), in the one-object signature."""
    return lambda x, xdot, x_desired, obj, params, f_ext: combined(x, xdot, x_desired, (obj, *others), params, f_ext)
