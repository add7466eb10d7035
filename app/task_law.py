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

from .impedance import VirtualContact, virtual_contact
from .mat2 import ZERO2, Vec2, add, inv, madd, mv, sub
from .objects import ObjectState
from .params import ControlParams


class TaskAcceleration(NamedTuple):
    """Solution of eqs. 8-9 at one instant.

    xdd:       Ẍ, the end-point acceleration eq. 9 prescribes, m/s²
    f_virtual: F_o, virtual force from the object on the end-point, N (eq. 8)
    contact:   the sphere geometry and the impedance in force
    """

    xdd: Vec2
    f_virtual: Vec2
    contact: VirtualContact


def task_acceleration(x: Vec2, xd: Vec2, x_desired: Vec2, obj: ObjectState, params: ControlParams,
                      f_ext: Vec2 = ZERO2) -> TaskAcceleration:
    """Ẍ and F_o from eqs. 8-9 for the end-point state (X, Ẋ), X_d and the measured object."""
    contact = virtual_contact(x, obj.position, params)
    bx, kx = mv(params.be, xd), mv(params.ke, sub(x, x_desired))
    rhs = (f_ext[0] - bx[0] - kx[0], f_ext[1] - bx[1] - kx[1])
    if not contact.inside:
        return TaskAcceleration(mv(params.me_inv, rhs), ZERO2, contact)
    f_known = add(mv(contact.B, sub(obj.velocity, xd)), mv(contact.K, contact.dx_o))
    m_total_inv = params.m_total_inv if params.virtual.adaptive is None else inv(madd(params.me, contact.M))
    xdd = mv(m_total_inv, add(add(rhs, mv(contact.M, obj.acceleration)), f_known))
    f_virtual = add(mv(contact.M, sub(obj.acceleration, xdd)), f_known)
    return TaskAcceleration(xdd, f_virtual, contact)
