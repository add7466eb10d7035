"""Real contact beside the virtual sphere: a penalty force between the object and the end-effector.

Two balls (object + end-effector radii ρ) touch when |X − X_o| < ρ. With the
normal n = (X − X_o)/|X − X_o| (object → end-point), the penetration
δ = ρ − |X − X_o| and its rate δ̇ = −nᵀ(Ẋ − Ẋ_o), the force on the end-point is

    F_c = f n,   f = k_c δ + sat(c_c δ̇, k_c δ)    (δ > 0; F_c = 0 apart)

sat(u, m) clips u to [−m, m]: a Kelvin-Voigt spring-damper whose damping force
never exceeds the spring force. So f ∈ [0, 2 k_c δ]: the contact only pushes
(no pulling on separation), f → 0 as δ → 0 whatever the speed (continuous at
touch, no impulse), and the damping force always opposes δ̇, so its power
−sat(c_c δ̇) δ̇ ≤ 0: the contact stores ½ k_c δ² and can only dissipate.

The arm feels it through Jᵀ F_c in eq. 1 (``ContactLoad``, evaluated at every
plant substep); the controller reads F_ext = F_c at the sample instant (an
ideal force sensor), so eq. 9 with F_ext is the paper's impedance on contact.

Substeps: at a 1 ms control period a stiff contact on a light arm is a fast
spring (ω = √(k_c/λ_min(Λ)), ≈ 130 rad/s for 2e4 N/m on planar4). Near or in
contact the plant takes h_sub = dt/n with ω h_sub ≤ 0.1 (and c_c h_sub/λ_min ≤ 0.1), so the
semi-implicit Euler integration keeps the contact energy to a fraction of a
percent (tests/test_contact.py measures it); far from contact it takes the
usual steps, so a run with contact off costs what it did.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ..mat2 import ZERO2, Vec2
from ..scenario.contact import ContactParams
from ..scenario.objects import Motion
from .robot import Robot

OMEGA_H_MAX = 0.1  # ω h per substep near contact
SUBSTEPS_MAX = 64  # at most this many plant substeps per control period


class ContactForce(NamedTuple):
    """F_c on the end-point, N (world), and the penetration δ = ρ − |X − X_o|, m (≤ 0 apart)."""

    force: Vec2
    penetration: float


def contact_force(x: Vec2, xdot: Vec2, x_obj: Vec2, xdot_obj: Vec2, params: ContactParams) -> ContactForce:
    """F_c for the end-point (X, Ẋ) and the object (X_o, Ẋ_o); zero apart (and at |X − X_o| = 0)."""
    dx, dy = x[0] - x_obj[0], x[1] - x_obj[1]
    dist = math.hypot(dx, dy)
    penetration = params.radius - dist
    if penetration <= 0.0 or dist == 0.0:  # centres coincide: n undefined (as a = 0 in eq. 7)
        return ContactForce(ZERO2, penetration)
    nx, ny = dx / dist, dy / dist
    rate = -((xdot[0] - xdot_obj[0]) * nx + (xdot[1] - xdot_obj[1]) * ny)  # δ̇
    spring = params.stiffness * penetration
    damping = min(spring, max(-spring, params.damping * rate))
    f = spring + damping
    return ContactForce((f * nx, f * ny), penetration)


def near(x: Vec2, xdot: Vec2, x_obj: Vec2, xdot_obj: Vec2, params: ContactParams, dt: float) -> bool:
    """Whether the balls may touch within the next period (gap ≤ twice the relative travel + 0.1 mm)."""
    gap = math.hypot(x[0] - x_obj[0], x[1] - x_obj[1]) - params.radius
    speed = math.hypot(xdot[0] - xdot_obj[0], xdot[1] - xdot_obj[1])
    return gap <= 2.0 * speed * dt + 1e-4


def substeps_for(params: ContactParams, jac: np.ndarray, m_inv: np.ndarray, dt: float) -> int:
    """n with ω h_sub ≤ 0.1 and c_c h_sub / m ≤ 0.1, h_sub = dt/n, for the arm's lightest task inertia m = λ_min(Λ)."""
    inv_lam = np.dot(jac, np.dot(m_inv, jac.T))  # Λ⁻¹ = J M⁻¹ Jᵀ; its largest eigenvalue is 1/λ_min(Λ)
    p, q, s = float(inv_lam[0, 0]), 0.5 * float(inv_lam[0, 1] + inv_lam[1, 0]), float(inv_lam[1, 1])
    inv_m = 0.5 * (p + s) + math.hypot(0.5 * (p - s), q)
    rate = max(math.sqrt(params.stiffness * inv_m), params.damping * inv_m)  # 1/s
    return min(SUBSTEPS_MAX, max(1, math.ceil(rate * dt / OMEGA_H_MAX - 1e-9)))


class ContactLoad:
    """Jᵀ F_c at a plant substep: the tip's state from (θ, θ̇), the object's from its motion at t0 + s.

    Called by ``plant.plant_step`` with the substep's offset s into the period; keeps the
    largest |F_c| it saw (``peak``), which the 1 ms samples may miss.
    """

    def __init__(self, robot: Robot, motion: Motion, t0: float, params: ContactParams) -> None:
        self.robot, self.motion, self.t0, self.params = robot, motion, t0, params
        self.peak = 0.0

    def __call__(self, q: np.ndarray, v: np.ndarray, s: float) -> np.ndarray | None:
        x, jac = self.robot.tip_jacobian(q)
        xdot = np.dot(jac, v).tolist()
        obj = self.motion.state(self.t0 + s)
        force = contact_force(x, (xdot[0], xdot[1]), obj.position, obj.velocity, self.params).force
        if force == ZERO2:
            return None
        self.peak = max(self.peak, math.hypot(*force))
        return np.dot(force, jac)
