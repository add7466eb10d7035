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

Substeps. The controller samples F_ext every dt and holds its torque; the arm in between is a
continuous body on a stiff spring. Plant and controller stepping together (one substep) would
hold the contact force too, and that lockstep hides the sampled loop's physics: the held force
lags F_c by dt/2 on average, a negative damping of k_c dt/2 (10 N s/m at 2e4 N/m and 1 ms) on the
end-point that eq. 9 makes as light as M_e. So near contact the plant takes n substeps with
ω h_sub ≤ 0.01, ω = √(k_c/m), m the lighter of M_e and the arm's own λ_min(Λ): 15 substeps at
2e4 N/m with M_e = 1 kg, where the bounce's energy has converged to about 1 % (the substep count
halved or doubled moves it by ~1 %). Measured (tests/test_contact.py): an undamped bounce gains
energy (+19 % at 2e4 N/m; exp(2πζ) = +25 % with ζ = (k_c dt/2)/(2√(k_c M_e))), c_c = 5 N s/m
still gains, c_c = 20 N s/m loses: dissipative once c_c > k_c dt/2. Far from contact the plant
takes its usual steps, so a run with contact off costs what it did.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ..mat2 import ZERO2, Vec2
from ..scenario.contact import ContactParams
from ..scenario.objects import Motion
from .robot import Robot

OMEGA_H_MAX = 0.01  # ω h_sub per plant substep near contact
SUBSTEPS_MAX = 100  # at most this many plant substeps per control period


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


def lightest_task_inertia(jac: np.ndarray, m_inv: np.ndarray) -> float:
    """λ_min(Λ), kg: 1 / the largest eigenvalue of Λ⁻¹ = J M⁻¹ Jᵀ (the arm's lightest direction)."""
    inv_lam = np.dot(jac, np.dot(m_inv, jac.T))
    p, q, s = float(inv_lam[0, 0]), 0.5 * float(inv_lam[0, 1] + inv_lam[1, 0]), float(inv_lam[1, 1])
    return 1.0 / (0.5 * (p + s) + math.hypot(0.5 * (p - s), q))


def substeps_for(params: ContactParams, mass: float, dt: float) -> int:
    """n with ω h_sub ≤ OMEGA_H_MAX and c_c h_sub / m ≤ OMEGA_H_MAX, h_sub = dt/n, ω = √(k_c/m).

    mass: m, the lightest inertia the contact meets, kg (min of M_e and λ_min(Λ): see above).
    """
    rate = max(math.sqrt(params.stiffness / mass), params.damping / mass)  # 1/s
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
