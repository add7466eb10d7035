"""The control law of eqs. 3-5 and 10 for a task of any dimension d, in numpy (the 3-D arm).

The same torque as ``controller.control_torque`` (the planar fast path), for J (d, n):

    Λ = (J M⁻¹ Jᵀ)⁻¹,   τ₀ = −D_n θ̇ − K_n (θ − θ₀)
    τ = g + τ₀ + Jᵀ [ Λ (Ẍ* − J̇θ̇ + J M⁻¹ (h − τ₀)) − F_ext ]

with Ẍ* from eqs. 8-9 (``task_law_nd``). Near a singular posture (det Λ⁻¹ below
``SINGULAR_RATIO`` (tr Λ⁻¹)^d, the planar law's test for d = 2) Λ is the damped inverse
(Λ⁻¹ + ε tr(Λ⁻¹) I)⁻¹, ε = SINGULAR_RATIO. The link spheres
(``whole_arm``) are planar only: presets refuse them for d = 3.
"""

from __future__ import annotations

import numpy as np

from ..exceptions import ParameterError
from ..matn import inverse_and_det
from ..scenario.params import ControlParams
from ..scenario.sensor import Seen
from .controller import SINGULAR_RATIO, ControlOutput, posture_torque
from .laws import other_law
from .robot import TaskDynamics
from .several import combined
from .task_law_nd import task_acceleration_nd


def operational_inertia_nd(jac: np.ndarray, m_inv: np.ndarray) -> tuple[np.ndarray, np.ndarray, bool]:
    """Λ = (J M⁻¹ Jᵀ)⁻¹ (d, d) and M⁻¹Jᵀ (n, d); the damped inverse near singular postures."""
    m_inv_jt = np.dot(m_inv, jac.T)
    lam_inv = np.dot(jac, m_inv_jt)
    d = len(lam_inv)
    trace = float(np.trace(lam_inv))
    lam, det = inverse_and_det(lam_inv) if d == 3 else (np.linalg.inv(lam_inv), float(np.linalg.det(lam_inv)))
    near_singular = det < SINGULAR_RATIO * trace**d
    if near_singular:
        damped = lam_inv + SINGULAR_RATIO * trace * np.eye(d)
        lam = inverse_and_det(damped)[0] if d == 3 else np.linalg.inv(damped)
    return lam, m_inv_jt, near_singular


def control_torque_nd(
    dyn: TaskDynamics,
    q: np.ndarray,
    v: np.ndarray,
    x_desired,
    q_rest: np.ndarray,
    obj_measured: Seen,
    params: ControlParams,
    f_ext,
    tau_links: np.ndarray | None = None,
    links_in_nullspace: bool = True,
    others: tuple = (),
) -> ControlOutput:
    """τ of eq. 10 (plus τ_null) for the state (θ, θ̇) and the measured object (module doc)."""
    if tau_links is not None:
        raise ParameterError("whole_arm.enabled", f"the link spheres are planar only (this task has d = {params.dim})")
    lam, m_inv_jt, near_singular = operational_inertia_nd(dyn.jac, dyn.m_inv)
    law = task_acceleration_nd if params.law.kind == "vbic" else other_law  # [law]: apf, cbf beside eq. 9
    if others:  # objects 1 … n (``several``)
        task = combined(dyn.x_ee_world, dyn.xdot_ee_world, x_desired, (obj_measured, *others), params, f_ext)
    else:
        task = law(dyn.x_ee_world, dyn.xdot_ee_world, x_desired, obj_measured, params, f_ext)
    tau0 = posture_torque(params, q, v, q_rest)
    bias = np.dot(dyn.h if tau0 is None else dyn.h - tau0, m_inv_jt)  # J M⁻¹ (h − τ₀)
    f_cmd = np.dot(lam, np.asarray(task.xddot) - np.asarray(dyn.jdot_qdot) + bias) - np.asarray(f_ext, dtype=float)
    tau = np.dot(f_cmd, dyn.jac)
    if tau0 is not None:
        tau += tau0
    if dyn.g is not None:
        tau += dyn.g
    return ControlOutput(tau, task, near_singular)
