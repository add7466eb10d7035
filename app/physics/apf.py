"""Khatib's artificial potential field (1986), beside the paper's law: ``[law] kind = "apf"``.

The object repels the end-point through the potential of ρ = |X − X_o|, the distance to it:

    U(X) = ½ η (1/ρ − 1/ρ₀)²            for ρ < ρ₀,  0 beyond           (J; η in N m³, ρ, ρ₀ in m)
    F    = −∇U = η (1/ρ − 1/ρ₀) (1/ρ²) · (X − X_o)/ρ   = η (1/ρ − 1/ρ₀)(1/ρ²) · (−a)

with a = (X_o − X)/ρ the unit vector to the object (eq. 6's a): F points away from it and grows
without bound as ρ → 0. F is injected where the paper injects F_o (eq. 9 read in force), into the
same end-point impedance:

    M_e Ẍ + B_e dẊ + K_e dX = F_ext + F,   so  Ẍ = M_e⁻¹ (F_ext − B_e dẊ − K_e dX + F)

U depends on the object's position only: no Ẋ_o, Ẍ_o (no damping towards the object's motion, unlike
eq. 8's B_o, M_o). At rest against a fixed object the balance is K_e dX = F(X) (static, solved in
``tests/reference.py``). U plus ½ dXᵀ K_e dX can have a local minimum away from X_d that the arm
settles in (an object straight between X and X_d: the classic APF trap).
"""

from __future__ import annotations

import math

import numpy as np

from ..mat2 import ZERO22
from ..scenario.params import ControlParams
from .impedance import VirtualContact
from .task_law import TaskAcceleration
from .task_law_nd import square

__all__ = ["apf_acceleration", "apf_acceleration_nd", "apf_force", "potential"]


def potential(x, x_obj, eta: float, rho0: float) -> float:
    """U(X) = ½ η (1/ρ − 1/ρ₀)² for 0 < ρ < ρ₀, else 0 (J)."""
    rho = math.dist(x, x_obj)
    if rho >= rho0 or rho == 0.0:
        return 0.0
    return 0.5 * eta * (1.0 / rho - 1.0 / rho0) ** 2


def apf_force(x, x_obj, eta: float, rho0: float) -> tuple[float, ...]:
    """F = −∇U = η (1/ρ − 1/ρ₀)/ρ³ · (X − X_o) for 0 < ρ < ρ₀, else 0 (N; at ρ = 0 no direction: 0)."""
    rho = math.dist(x, x_obj)
    if rho >= rho0 or rho == 0.0:
        return (0.0,) * len(x)
    scale = eta * (1.0 / rho - 1.0 / rho0) / (rho * rho * rho)
    return tuple(scale * (xi - oi) for xi, oi in zip(x, x_obj))


def apf_acceleration(x, xdot, x_desired, obj, params: ControlParams, f_ext=None) -> TaskAcceleration:
    """Ẍ = M_e⁻¹ (F_ext − B_e dẊ − K_e dX + F) and F (the CSV's fo_*), for an end-point state and the
    object as seen (an ``ObjectState``, world frame). ``contact.inside``: ρ < ρ₀; ``dx_o``: from the
    ρ₀ level set (X + ρ₀ a) to the object inside, X_r outside; no virtual impedance (M, B, K zero)."""
    if len(x) == 2:
        return _planar(x, xdot, x_desired, obj.position, params, f_ext)
    return apf_acceleration_nd(x, xdot, x_desired, obj, params, f_ext)


def apf_acceleration_nd(x, xdot, x_desired, obj, params: ControlParams, f_ext=None) -> TaskAcceleration:
    """``apf_acceleration`` for any d in numpy (the 3-D arm; equal to the planar scalars for d = 2)."""
    law, d = params.law, len(x)
    force = apf_force(x, obj.position, law.eta, law.rho0)
    rest = -square(params, "be") @ np.asarray(xdot, float) - square(params, "ke") @ np.subtract(x, x_desired)
    rest += force
    if f_ext is not None:
        rest += f_ext
    xddot = tuple((square(params, "me_inv") @ rest).tolist())
    x_r = np.subtract(obj.position, x)
    rho = float(np.linalg.norm(x_r))
    inside = rho < law.rho0
    dx_o = x_r * (1.0 - law.rho0 / rho) if inside and rho > 0.0 else x_r  # outside: X_r, as eqs. 6-7's
    zero = ZERO22 if d == 2 else np.zeros((d, d))
    contact = VirtualContact(inside, tuple(dx_o.tolist()), max(law.rho0 - rho, 0.0), zero, zero, zero)
    return TaskAcceleration(xddot, force, contact)


def _planar(x, xdot, x_desired, x_obj, params: ControlParams, f_ext) -> TaskAcceleration:
    """``apf_acceleration`` for d = 2 in scalars (``mat2`` tuples; the 1 ms loop's fast path)."""
    b, k, mi, rho0 = params.be, params.ke, params.me_inv, params.law.rho0
    force = apf_force(x, x_obj, params.law.eta, rho0)
    ex, ey = x[0] - x_desired[0], x[1] - x_desired[1]
    vx, vy = xdot
    fx, fy = (0.0, 0.0) if f_ext is None else f_ext
    rx = fx + force[0] - b[0] * vx - b[1] * vy - k[0] * ex - k[1] * ey
    ry = fy + force[1] - b[2] * vx - b[3] * vy - k[2] * ex - k[3] * ey
    px, py = x_obj[0] - x[0], x_obj[1] - x[1]
    rho = math.hypot(px, py)
    inside = rho < rho0
    scale = 1.0 - rho0 / rho if inside and rho > 0.0 else 1.0
    contact = VirtualContact(inside, (px * scale, py * scale), max(rho0 - rho, 0.0), ZERO22, ZERO22, ZERO22)
    return TaskAcceleration((mi[0] * rx + mi[1] * ry, mi[2] * rx + mi[3] * ry), force, contact)
