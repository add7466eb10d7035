"""A control-barrier safety filter on the end-point impedance, beside the paper's law: ``[law] kind = "cbf"``.

The safe set is the outside of a ball of radius r_min about the object. With p = X − X_o:

    h  = |p|² − r_min²                  (h ≥ 0: safe)
    ḣ  = 2 pᵀ ṗ,   ḧ = 2 |ṗ|² + 2 pᵀ (Ẍ − Ẍ_o)          (ṗ = Ẋ − Ẋ_o, the object's Ẋ_o, Ẍ_o)

h has relative degree 2 in Ẍ, so the condition is second order (an exponential CBF):

    ḧ + (α₁ + α₂) ḣ + α₁ α₂ h ≥ 0,   i.e.   gᵀ Ẍ ≥ c   with   g = 2p,
    c = 2 pᵀ Ẍ_o − 2 |ṗ|² − (α₁ + α₂) ḣ − α₁ α₂ h

which keeps h ≥ 0 for all t if h(0) ≥ 0 and ḣ(0) + α₁ h(0) ≥ 0 (the roots −α₁, −α₂ of
s² + (α₁+α₂) s + α₁α₂ are the slowest rates at which h may approach 0).

The end-point impedance (eq. 2, no virtual force) commands Ẍ_imp = M_e⁻¹ (F_ext − B_e dẊ − K_e dX).
The filter changes it as little as possible (least squares in Ẍ) subject to the one constraint; with
one half-space the QP min |Ẍ − Ẍ_imp|² s.t. gᵀ Ẍ ≥ c has the closed form

    Ẍ = Ẍ_imp + max(0, c − gᵀ Ẍ_imp) / |g|² · g

so inactive (gᵀ Ẍ_imp ≥ c) it returns Ẍ_imp untouched. The force the filter adds, in the
impedance's terms, is F = M_e (Ẍ − Ẍ_imp) (the CSV's fo_*). At p = 0 (g = 0) no acceleration
can help and Ẍ_imp is returned.
"""

from __future__ import annotations

import math

import numpy as np

from ..mat2 import ZERO22
from ..scenario.params import ControlParams
from .impedance import VirtualContact
from .task_law import TaskAcceleration
from .task_law_nd import square

__all__ = ["barrier", "cbf_acceleration", "cbf_acceleration_nd", "filter_acceleration"]


def barrier(x, x_obj, r_min: float) -> float:
    """h = |X − X_o|² − r_min², m²."""
    p = np.subtract(x, x_obj)
    return float(p @ p) - r_min * r_min


def filter_acceleration(
    a_imp: np.ndarray, p: np.ndarray, pdot: np.ndarray, obj_acc: np.ndarray, r_min: float, a1: float, a2: float
) -> tuple[np.ndarray, bool]:
    """(Ẍ, active): the least change of ``a_imp`` with gᵀ Ẍ ≥ c (module docstring); active: it changed."""
    h = float(p @ p) - r_min * r_min
    hdot = 2.0 * float(p @ pdot)
    g = 2.0 * p
    c = 2.0 * float(p @ obj_acc) - 2.0 * float(pdot @ pdot) - (a1 + a2) * hdot - a1 * a2 * h
    shortfall = c - float(g @ a_imp)
    norm2 = float(g @ g)
    if shortfall <= 0.0 or norm2 == 0.0:
        return a_imp, False
    return a_imp + (shortfall / norm2) * g, True


def cbf_acceleration(x, xdot, x_desired, obj, params: ControlParams, f_ext=None) -> TaskAcceleration:
    """Ẍ of the filtered impedance and F = M_e (Ẍ − Ẍ_imp), for an end-point state and the object as seen
    (an ``ObjectState``, world frame). ``contact.inside``: the filter is active; ``dx_o``: from the
    r_min ball's surface (X + r_min a) to the object; no virtual impedance (M, B, K zero)."""
    if len(x) == 2:
        return _planar(x, xdot, x_desired, obj, params, f_ext)
    return cbf_acceleration_nd(x, xdot, x_desired, obj, params, f_ext)


def cbf_acceleration_nd(x, xdot, x_desired, obj, params: ControlParams, f_ext=None) -> TaskAcceleration:
    """``cbf_acceleration`` for any d in numpy (the 3-D arm; equal to the planar scalars for d = 2)."""
    law, d = params.law, len(x)
    x, xdot = np.asarray(x, float), np.asarray(xdot, float)
    rest = -square(params, "be") @ xdot - square(params, "ke") @ (x - np.asarray(x_desired, float))
    if f_ext is not None:
        rest += f_ext
    a_imp = square(params, "me_inv") @ rest
    p = x - np.asarray(obj.position, float)
    pdot = xdot - np.asarray(obj.velocity, float)
    xddot, active = filter_acceleration(
        a_imp, p, pdot, np.asarray(obj.acceleration, float), law.r_min, law.alpha1, law.alpha2
    )
    force = square(params, "me") @ (xddot - a_imp) if active else np.zeros(d)
    rho = float(np.linalg.norm(p))
    x_r = -p
    dx_o = x_r * (1.0 - law.r_min / rho) if active and rho > 0.0 else x_r
    zero = ZERO22 if d == 2 else np.zeros((d, d))
    contact = VirtualContact(active, tuple(dx_o.tolist()), max(law.r_min - rho, 0.0), zero, zero, zero)
    return TaskAcceleration(tuple(xddot.tolist()), tuple(force.tolist()), contact)


def _planar(x, xdot, x_desired, obj, params: ControlParams, f_ext) -> TaskAcceleration:
    """``cbf_acceleration`` for d = 2 in scalars (``mat2`` tuples; the 1 ms loop's fast path)."""
    law, b, k, mi, m = params.law, params.be, params.ke, params.me_inv, params.me
    ex, ey = x[0] - x_desired[0], x[1] - x_desired[1]
    vx, vy = xdot
    fx, fy = (0.0, 0.0) if f_ext is None else f_ext
    rx = fx - b[0] * vx - b[1] * vy - k[0] * ex - k[1] * ey
    ry = fy - b[2] * vx - b[3] * vy - k[2] * ex - k[3] * ey
    ax, ay = mi[0] * rx + mi[1] * ry, mi[2] * rx + mi[3] * ry  # Ẍ_imp
    (ox, oy), (ovx, ovy), (oax, oay) = obj
    px, py, qx, qy = x[0] - ox, x[1] - oy, vx - ovx, vy - ovy  # p, ṗ
    a1, a2, r_min = law.alpha1, law.alpha2, law.r_min
    h = px * px + py * py - r_min * r_min
    hdot = 2.0 * (px * qx + py * qy)
    c = 2.0 * (px * oax + py * oay) - 2.0 * (qx * qx + qy * qy) - (a1 + a2) * hdot - a1 * a2 * h
    shortfall = c - 2.0 * (px * ax + py * ay)  # c − gᵀ Ẍ_imp, g = 2p
    norm2 = 4.0 * (px * px + py * py)
    rho = math.sqrt(px * px + py * py)
    if shortfall <= 0.0 or norm2 == 0.0:
        contact = VirtualContact(False, (-px, -py), max(r_min - rho, 0.0), ZERO22, ZERO22, ZERO22)
        return TaskAcceleration((ax, ay), (0.0, 0.0), contact)
    lam = 2.0 * shortfall / norm2  # Ẍ − Ẍ_imp = (shortfall/|g|²) g = λ p
    dax, day = lam * px, lam * py
    force = (m[0] * dax + m[1] * day, m[2] * dax + m[3] * day)  # M_e (Ẍ − Ẍ_imp)
    scale = 1.0 - r_min / rho if rho > 0.0 else 1.0
    contact = VirtualContact(True, (-px * scale, -py * scale), max(r_min - rho, 0.0), ZERO22, ZERO22, ZERO22)
    return TaskAcceleration((ax + dax, ay + day), force, contact)
