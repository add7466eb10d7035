"""Vision-based impedance control law, eqs. 3-5 and 10, as one pure function.

With the model exact (M̂ = M, ĥ = h, ĝ = g), Λ = M_x = (J M⁻¹ Jᵀ)⁻¹ and
J̄ = M⁻¹ Jᵀ Λ (eq. 5's generalized inverse), the torque

    τ = Jᵀ [ Λ (Ẍ* − J̇θ̇) − F_ext ] + (J̄ J)ᵀ h + g + τ_null             (3-5, 10)

with Ẍ* from eqs. 8-9 (``task_law``; ``[law]`` apf or cbf: ``laws.other_law``) makes the arm's end-point obey eq. 9.
τ_null = (I − Jᵀ J̄ᵀ) τ₀, τ₀ = −D_n θ̇ − K_n (θ − θ₀), adds posture damping
without touching the task dynamics. Collecting terms (J̄ᵀ = Λ J M⁻¹):

    τ = g + τ₀ + Jᵀ [ Λ (Ẍ* − J̇θ̇ + J M⁻¹ (h − τ₀)) − F_ext ]

which is what ``control_torque`` evaluates (one 2-vector through Jᵀ).

``[virtual] injection = "literal"`` reads eq. 10 as printed, τ_o = Jᵀ F_o: then
the end-point obeys M_e Ẍ + B_e dẊ + K_e dX = F_ext + M_e Λ⁻¹ F_o (a posture-
dependent weight instead of eq. 9); ``task_law.general_acceleration`` with
A = Λ gives that Ẍ, and the same torque formula realizes it.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..mat2 import Mat2, Vec2, inv
from ..scenario.params import ControlParams
from ..scenario.sensor import Seen
from .laws import other_law
from .robot import TaskDynamics
from .several import combined
from .task_law import TaskAcceleration, general_acceleration, task_acceleration

# Damped inverse when λ_min/λ_max of Λ⁻¹ = J M⁻¹ Jᵀ drops below this (σ_min/σ_max of J ≈ 3e-3).
SINGULAR_RATIO = 1e-5


class ControlOutput(NamedTuple):
    """One evaluation of the control law.

    tau:           joint torque τ, N m (n,)
    task:          Ẍ* (commanded end-point acceleration), F_o and the sphere contact
    near_singular: Λ was computed with a damped inverse (the arm is near a singular posture)
    """

    tau: np.ndarray
    task: TaskAcceleration
    near_singular: bool


def operational_inertia(jac: np.ndarray, m_inv: np.ndarray) -> tuple[Mat2, np.ndarray, bool]:
    """Λ = (J M⁻¹ Jᵀ)⁻¹ and M⁻¹Jᵀ; a damped inverse (Λ⁻¹ + ε tr(Λ⁻¹) I)⁻¹ near singular postures."""
    m_inv_jt = np.dot(m_inv, jac.T)  # np.dot: ~0.5 µs on these sizes, `@` ~0.9-1.7 µs
    (p, q), (r, s) = np.dot(jac, m_inv_jt).tolist()
    trace = p + s
    near_singular = p * s - q * r < SINGULAR_RATIO * trace * trace
    if near_singular:
        p, s = p + SINGULAR_RATIO * trace, s + SINGULAR_RATIO * trace
    return inv((p, q, r, s)), m_inv_jt, near_singular


def posture_torque(params: ControlParams, q: np.ndarray, v: np.ndarray, q_rest: np.ndarray) -> np.ndarray | None:
    """τ₀ = −D_n θ̇ − K_n (θ − θ₀), the torque τ_null projects (None when the null space is off)."""
    nullspace = params.nullspace
    if not nullspace.active:
        return None
    tau0 = -nullspace.damping * v
    if nullspace.stiffness:
        tau0 -= nullspace.stiffness * (q - q_rest)
    return tau0


def control_torque(
    dyn: TaskDynamics,
    q: np.ndarray,
    v: np.ndarray,
    x_desired: Vec2,
    q_rest: np.ndarray,
    obj_measured: Seen,
    params: ControlParams,
    f_ext: Vec2,
    tau_links: np.ndarray | None = None,
    links_in_nullspace: bool = True,
    others: tuple = (),
) -> ControlOutput:
    """τ of eq. 10 (plus τ_null) for the state (θ, θ̇) and the measured object (``others``: objects
    1 … n as measured, joined by ``[virtual] combine``: ``several.combined``).

    x_desired: X_d, world, m; q_rest: θ₀ for the null-space stiffness; f_ext: F_ext, N.
    tau_links: Σ J_kᵀ F_k of the link spheres (``whole_arm``), joined to τ₀ (projected by
    (I − Jᵀ J̄ᵀ)) when ``links_in_nullspace``, else added to τ as it is.
    """
    lam, m_inv_jt, near_singular = operational_inertia(dyn.jac, dyn.m_inv)
    if others:
        literal = not params.plain and params.virtual.injection != "eq9"
        objs = (obj_measured, *others)
        task = combined(dyn.x_ee_world, dyn.xdot_ee_world, x_desired, objs, params, f_ext, lam if literal else None)
    elif params.law.kind != "vbic":  # APF or CBF beside the paper's law: their own Ẍ* (``laws``)
        task = other_law(dyn.x_ee_world, dyn.xdot_ee_world, x_desired, obj_measured, params, f_ext)
    elif params.plain or params.virtual.injection == "eq9":
        task = task_acceleration(dyn.x_ee_world, dyn.xdot_ee_world, x_desired, obj_measured, params, f_ext)
    else:  # eq. 10 literal: τ_o = Jᵀ F_o
        task = general_acceleration(dyn.x_ee_world, dyn.xdot_ee_world, x_desired, obj_measured, params, f_ext, lam)
    tau0 = posture_torque(params, q, v, q_rest)
    if tau_links is not None and links_in_nullspace:
        tau0 = tau_links if tau0 is None else tau0 + tau_links
    bias = np.dot(dyn.h if tau0 is None else dyn.h - tau0, m_inv_jt).tolist()
    ax = task.xddot[0] - dyn.jdot_qdot[0] + bias[0]
    ay = task.xddot[1] - dyn.jdot_qdot[1] + bias[1]
    f_cmd = np.array((lam[0] * ax + lam[1] * ay - f_ext[0], lam[2] * ax + lam[3] * ay - f_ext[1]))
    tau = np.dot(f_cmd, dyn.jac)
    if tau0 is not None:
        tau += tau0
    if dyn.g is not None:
        tau += dyn.g
    if tau_links is not None and not links_in_nullspace:
        tau += tau_links
    return ControlOutput(tau, task, near_singular)
