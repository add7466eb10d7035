"""Eq. 8 taken literally: the rates of dX_o = X_r − r a(X_r) with a's own derivatives.

With ρ = |X_r|, a = X_r / ρ and P = I − a aᵀ (the projection across a):

    ȧ = P Ẋ_r / ρ,   ρ̇ = a · Ẋ_r
    dẊ_o = Ẋ_r − r ȧ = Q Ẋ_r,                 Q = I − (r/ρ) P
    dẌ_o = Ẍ_r − r ä = Q Ẍ_r + c,             c = (r/ρ) (2 ȧ ρ̇ + a (ȧ · Ẋ_r))

(ä = P Ẍ_r / ρ − (2 ȧ ρ̇ + a (ȧ · Ẋ_r)) / ρ, by differentiating ȧ = P Ẋ_r / ρ.)
Q keeps a (eigenvalue 1) and scales the tangent by 1 − r/ρ < 0 inside the
sphere, so the effective inertia M_e + M_o Q of the closed loop
(M_e + M_o Q) Ẍ = … loses rank where M_o (r/ρ − 1) reaches M_e. At ρ = 0
(a = 0, eq. 7) dX_o = X_r: Q = I, c = 0.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from ..mat2 import ZERO2, Mat2, Vec2

IDENTITY: Mat2 = (1.0, 0.0, 0.0, 1.0)


class Eq8Rates(NamedTuple):
    """Q (dẊ_o = Q Ẋ_r) and c (dẌ_o = Q Ẍ_r + c), for X_r, Ẋ_r at one instant."""

    Q: Mat2
    c: Vec2


def exact_rates(x_r: Vec2, xdot_r: Vec2, r: float) -> Eq8Rates:
    rho = math.hypot(x_r[0], x_r[1])
    if rho == 0.0:
        return Eq8Rates(IDENTITY, ZERO2)
    ax, ay = x_r[0] / rho, x_r[1] / rho
    k = r / rho
    p00, p01, p11 = 1.0 - ax * ax, -ax * ay, 1.0 - ay * ay  # P = I − a aᵀ
    vx, vy = xdot_r
    adx, ady = (p00 * vx + p01 * vy) / rho, (p01 * vx + p11 * vy) / rho  # ȧ
    rho_dot = ax * vx + ay * vy
    ad_v = adx * vx + ady * vy
    c = (k * (2.0 * adx * rho_dot + ax * ad_v), k * (2.0 * ady * rho_dot + ay * ad_v))
    return Eq8Rates((1.0 - k * p00, -k * p01, -k * p01, 1.0 - k * p11), c)
