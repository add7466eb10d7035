"""The designed end-point dynamics, eq. 9 with eq. 8's virtual force, solved for Ẍ.

Eq. 8's F_o contains dẌ_o = Ẍ_o − Ẍ: an algebraic loop. With ``a`` constant
(docs/design.md §2) it closes exactly:

    (M_e + M_o) Ẍ = M_e Ẍ_d + M_o Ẍ_o + F_ext − B_e dẊ − K_e dX
                    + B_o (Ẋ_o − Ẋ) + K_o dX_o                 (inside the sphere)
    M_e Ẍ = M_e Ẍ_d + F_ext − B_e dẊ − K_e dX                  (outside)

with X_d at rest (Ẋ_d = Ẍ_d = 0). Used by the controller (the arm's commanded
acceleration Ẍ*) and by the ideal trajectory X_v (Fig. 9b), so both realize
the same law.

The other readings (``[virtual] kinematics = "exact"``, ``injection = "literal"``,
a relative camera's frame) go through ``general_acceleration``; the default
path above stays as lean as it was.
"""

from __future__ import annotations

from typing import NamedTuple

from ..exceptions import SingularInertiaError
from ..mat2 import ZERO2, Mat2, Vec2, inv, madd
from ..scenario.params import ControlParams
from ..scenario.sensor import RelativeState, Seen
from .eq8 import IDENTITY, exact_rates
from .impedance import VirtualContact, virtual_contact

# Refuse (A + M_o Q) Ẍ = … when det(A + M_o Q) falls below this fraction of det(A) (A = M_e, or Λ).
SINGULAR_INERTIA = 0.02


class TaskAcceleration(NamedTuple):
    """Solution of eqs. 8-9 at one instant.

    xddot:       Ẍ, the end-point acceleration eq. 9 prescribes, m/s²
    f_virtual: F_o, virtual force from the object on the end-point, N (eq. 8)
    contact:   the sphere geometry and the impedance in force
    forces:    F_o,k per object with several objects (``several.combined``), else ()
    """

    xddot: Vec2
    f_virtual: Vec2
    contact: VirtualContact
    forces: tuple = ()


def task_acceleration(
    x: Vec2, xdot: Vec2, x_desired: Vec2, obj: Seen, params: ControlParams, f_ext: Vec2 = ZERO2
) -> TaskAcceleration:
    """Ẍ and F_o from eqs. 8-9 for the end-point state (X, Ẋ), X_d and the measured object.

    Written out in scalars (row-major ``Mat2``): this runs twice per 1 ms step.
    """
    if not params.plain or obj.__class__ is RelativeState:
        return general_acceleration(x, xdot, x_desired, obj, params, f_ext)
    contact = virtual_contact(x, obj.position, params)
    b, k = params.be, params.ke
    ex, ey = x[0] - x_desired[0], x[1] - x_desired[1]  # dX
    vx, vy = xdot  # dẊ (X_d at rest)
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


def _mv(m: Mat2, v: Vec2) -> Vec2:
    return (m[0] * v[0] + m[1] * v[1], m[2] * v[0] + m[3] * v[1])


def _mm(m: Mat2, n: Mat2) -> Mat2:
    return (m[0] * n[0] + m[1] * n[2], m[0] * n[1] + m[1] * n[3], m[2] * n[0] + m[3] * n[2], m[2] * n[1] + m[3] * n[3])


def _add(*vs: Vec2) -> Vec2:
    return (sum(v[0] for v in vs), sum(v[1] for v in vs))


def general_acceleration(
    x: Vec2,
    xdot: Vec2,
    x_desired: Vec2,
    obj: Seen,
    params: ControlParams,
    f_ext: Vec2 = ZERO2,
    inertia: Mat2 | None = None,
) -> TaskAcceleration:
    """Eqs. 8-9 under any reading. With dẊ_o = Q Ẋ_r, dẌ_o = Q Ẍ_r + c (Q = I, c = 0 for a constant,
    ``eq8.exact_rates`` for "exact") and R = F_ext − B_e dẊ − K_e dX:

        F_o = M_o (Q Ẍ_r + c) + B_o Q Ẋ_r + K_o dX_o
        A Ẍ = A M_e⁻¹ R + F_o,   A = M_e (eq. 9), or A = Λ = M_x for ``inertia`` = Λ: eq. 10 literal,
                                 τ_o = Jᵀ F_o gives Ẍ = M_e⁻¹ R + Λ⁻¹ F_o (X_v passes None: eq. 9)

    Object camera (Ẍ_r = Ẍ_o − Ẍ): (A + M_o Q) Ẍ = A M_e⁻¹ R + M_o (Q Ẍ_o + c) + B_o Q Ẋ_r + K_o dX_o,
    refused (SingularInertiaError) where det(A + M_o Q) < SINGULAR_INERTIA · det(A).
    Relative camera (``RelativeState``): X_r, Ẋ_r, Ẍ_r are measured, F_o is known, no loop.
    """
    relative = obj.__class__ is RelativeState
    if relative:
        x_r, xdot_r = obj.x_r, obj.xdot_r
    else:
        x_r = (obj.position[0] - x[0], obj.position[1] - x[1])
        xdot_r = (obj.velocity[0] - xdot[0], obj.velocity[1] - xdot[1])
    contact = virtual_contact(ZERO2, x_r, params)
    b, k = params.be, params.ke
    ex, ey = x[0] - x_desired[0], x[1] - x_desired[1]
    r_force = (
        f_ext[0] - b[0] * xdot[0] - b[1] * xdot[1] - k[0] * ex - k[1] * ey,
        f_ext[1] - b[2] * xdot[0] - b[3] * xdot[1] - k[2] * ex - k[3] * ey,
    )
    free = _mv(params.me_inv, r_force)  # M_e⁻¹ R: Ẍ without F_o
    if not contact.inside:
        return TaskAcceleration(free, ZERO2, contact)
    m = contact.M
    q, c = exact_rates(x_r, xdot_r, params.virtual.r) if params.virtual.kinematics == "exact" else (IDENTITY, ZERO2)
    f_known = _add(_mv(contact.B, _mv(q, xdot_r)), _mv(contact.K, contact.dx_o), _mv(m, c))
    a_mat = params.me if inertia is None else inertia
    mq = _mm(m, q)
    if relative:
        f_virtual = _add(f_known, _mv(mq, obj.xddot_r))
        return TaskAcceleration(_add(free, _mv(inv(a_mat), f_virtual)), f_virtual, contact)
    eff = madd(a_mat, mq)
    det, det_a = eff[0] * eff[3] - eff[1] * eff[2], a_mat[0] * a_mat[3] - a_mat[1] * a_mat[2]
    if not (det > SINGULAR_INERTIA * det_a and eff[0] + eff[3] > 0.0):
        raise SingularInertiaError(_singular_message(params, inertia is not None, eff, det_a, x_r))
    oa = obj.acceleration
    rhs = _add(_mv(a_mat, free), _mv(mq, oa), f_known)
    xddot = _mv(inv(eff), rhs)
    f_virtual = _add(_mv(mq, (oa[0] - xddot[0], oa[1] - xddot[1])), f_known)
    return TaskAcceleration(xddot, f_virtual, contact)


def effective_inertia(params: ControlParams, x_r: Vec2, depth_impedance: Mat2 | None = None) -> Mat2:
    """M_e + M_o Q: the inertia the loop (M_e + M_o Q) Ẍ = … divides by (Q = I for a constant a)."""
    m = params.mo_rot if depth_impedance is None else depth_impedance
    if params.virtual.kinematics != "exact":
        return madd(params.me, m)
    return madd(params.me, _mm(m, exact_rates(x_r, ZERO2, params.virtual.r).Q))


def _singular_message(params: ControlParams, literal: bool, eff: Mat2, det_a: float, x_r: Vec2) -> str:
    rho = (x_r[0] ** 2 + x_r[1] ** 2) ** 0.5
    name = "M_x + M_o Q (eq. 10 literal)" if literal else "M_e + M_o Q"
    if params.virtual.kinematics != "exact":
        name = name.replace(" Q", "")
    det = eff[0] * eff[3] - eff[1] * eff[2]
    return (
        f"virtual.kinematics = '{params.virtual.kinematics}': effective inertia {name} is singular "
        f"(det {det:.3g} vs {det_a:.3g} kg^2 without the object, |X_r| = {1e3 * rho:.1f} mm, "
        f"r/|X_r| = {params.virtual.r / max(rho, 1e-12):.2f}): "
        "the literal eq. 8 loses rank as the object nears the centre"
    )
