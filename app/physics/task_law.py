"""The designed end-point dynamics, eq. 9 with eq. 8's virtual force, solved for Ẍ.

Eq. 8's F_o contains dẌ_o = Ẍ_o − Ẍ: an algebraic loop. With ``a`` constant
(DESIGN §2) it closes exactly:

    (M_e + M_o) Ẍ = M_e Ẍ_d + M_o Ẍ_o + F_ext − B_e dẊ − K_e dX
                    + B_o (Ẋ_o − Ẋ) + K_o dX_o                 (inside the sphere)
    M_e Ẍ = M_e Ẍ_d + F_ext − B_e dẊ − K_e dX                  (outside)

with X_d at rest (Ẋ_d = Ẍ_d = 0). Used by the controller (the arm's commanded
acceleration Ẍ*) and by the ideal trajectory X_v (Fig. 9b), so both realize
the same law.
"""

from __future__ import annotations

from typing import NamedTuple

from ..mat2 import ZERO2, Vec2, inv, madd
from ..scenario.objects import ObjectState
from ..scenario.params import ControlParams
from .impedance import VirtualContact, virtual_contact


class TaskAcceleration(NamedTuple):
    """Solution of eqs. 8-9 at one instant.

    xdd:       Ẍ, the end-point acceleration eq. 9 prescribes, m/s²
    f_virtual: F_o, virtual force from the object on the end-point, N (eq. 8)
    contact:   the sphere geometry and the impedance in force
    """

    xdd: Vec2
    f_virtual: Vec2
    contact: VirtualContact


def task_acceleration(
    x: Vec2, xd: Vec2, x_desired: Vec2, obj: ObjectState, params: ControlParams, f_ext: Vec2 = ZERO2
) -> TaskAcceleration:
    """Ẍ and F_o from eqs. 8-9 for the end-point state (X, Ẋ), X_d and the measured object.

    Written out in scalars (row-major ``Mat2``): this runs twice per 1 ms step.
    """
    contact = virtual_contact(x, obj.position, params)
    b, k = params.be, params.ke
    ex, ey = x[0] - x_desired[0], x[1] - x_desired[1]  # dX
    vx, vy = xd  # dẊ (X_d at rest)
    rx = f_ext[0] - b[0] * vx - b[1] * vy - k[0] * ex - k[1] * ey  # F_ext − B_e dẊ − K_e dX
    ry = f_ext[1] - b[2] * vx - b[3] * vy - k[2] * ex - k[3] * ey
    if not contact.inside:
        mi = params.me_inv
        return TaskAcceleration((mi[0] * rx + mi[1] * ry, mi[2] * rx + mi[3] * ry), ZERO2, contact)
    m, b_o, k_o, (dx, dy) = contact.M, contact.B, contact.K, contact.dx_o
    (ovx, ovy), (oax, oay) = obj.velocity, obj.acceleration
    wx, wy = ovx - vx, ovy - vy  # dẊ_o = Ẋ_o − Ẋ  (a constant)
    fx = b_o[0] * wx + b_o[1] * wy + k_o[0] * dx + k_o[1] * dy  # B_o dẊ_o + K_o dX_o
    fy = b_o[2] * wx + b_o[3] * wy + k_o[2] * dx + k_o[3] * dy
    mi = params.m_total_inv if params.virtual.adaptive is None else inv(madd(params.me, m))
    sx = rx + m[0] * oax + m[1] * oay + fx  # … + M_o Ẍ_o
    sy = ry + m[2] * oax + m[3] * oay + fy
    ax, ay = mi[0] * sx + mi[1] * sy, mi[2] * sx + mi[3] * sy  # Ẍ = (M_e + M_o)⁻¹ (…)
    ux, uy = oax - ax, oay - ay  # dẌ_o = Ẍ_o − Ẍ
    f_virtual = (m[0] * ux + m[1] * uy + fx, m[2] * ux + m[3] * uy + fy)
    return TaskAcceleration((ax, ay), f_virtual, contact)
