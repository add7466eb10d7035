"""Virtual sphere and virtual impedance between end-point and object, eqs. 6-8, 21-23.

Pure functions of positions and parameters (``mat2`` float tuples). The paper's
analysis (eqs. 13-14) treats the unit vector ``a`` as constant over a step; so
do we (docs/design.md §2): ``dẊ_o = Ẋ_o − Ẋ``, ``dẌ_o = Ẍ_o − Ẍ``, with ``a``
recomputed from the positions every step.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ..mat2 import ZERO22, Mat2, Vec2, flat
from ..scenario.params import ControlParams


class VirtualContact(NamedTuple):
    """Geometry and impedance of the object against the sphere at one instant.

    inside: |X_r| < r, the object is in the virtual sphere (eq. 8's case)
    dx_o:   dX_o = X_r − r a, sphere surface → object, m (eqs. 6-7); X_r = X_o − X outside
    depth:  |dX_o| = r − |X_r| inside, m; 0 outside
    M, B, K: the virtual impedance in force: R(φ)M_o … or eqs. 21-23; zero outside
    """

    inside: bool
    dx_o: Vec2
    depth: float
    M: Mat2
    B: Mat2
    K: Mat2


def virtual_contact(x_ee: Vec2, x_obj: Vec2, params: ControlParams) -> VirtualContact:
    """Eqs. 6-7 (and 21-23 in adaptive mode) for the end-point X and the object X_o."""
    r = params.virtual.r
    rx, ry = x_obj[0] - x_ee[0], x_obj[1] - x_ee[1]
    dist = math.hypot(rx, ry)
    if dist >= r:
        return VirtualContact(False, (rx, ry), 0.0, ZERO22, ZERO22, ZERO22)
    scale = 1.0 - r / dist if dist > 0.0 else 0.0  # a = 0 at the centre (eq. 7): dX_o = X_r = 0
    dx_o = (rx * scale, ry * scale)
    if params.virtual.adaptive is None:
        return VirtualContact(True, dx_o, r - dist, params.mo_rot, params.bo_rot, params.ko_rot)
    return VirtualContact(True, dx_o, r - dist, *adaptive_impedance(r - dist, params))


def adaptive_impedance(depth: float, params: ControlParams) -> tuple[Mat2, Mat2, Mat2]:
    """Eqs. 21-23 per eigen-direction i for an object ``depth`` = |dX_o| inside the surface:

        M̃_o = |dX_o| / r · M_max                 (23)
        B̃_o = 2 ω_n ζ (M̃_e + M̃_o) − B̃_e         (21)
        K̃_o = ω_n² (M̃_e + M̃_o) − K̃_e            (22)

    then M_o = Tᵀ M̃_o T … (eqs. 18-20), each multiplied by R(φ) like the constant impedance.
    With T = I (diagonal M_e, B_e, K_e) the tilde values are the diagonals.
    """
    if params.eigvecs is not None:
        return _adaptive_in_eigenbasis(depth, params)
    gains, r = params.virtual.adaptive, params.virtual.r
    me, be, ke, rot = params.me, params.be, params.ke, params.rot
    m0 = depth / r * gains.m_max[0]
    m1 = depth / r * gains.m_max[1]
    w0, w1 = gains.omega_n[0], gains.omega_n[1]
    b0 = 2.0 * w0 * gains.zeta[0] * (me[0] + m0) - be[0]
    b1 = 2.0 * w1 * gains.zeta[1] * (me[3] + m1) - be[3]
    k0 = w0 * w0 * (me[0] + m0) - ke[0]
    k1 = w1 * w1 * (me[3] + m1) - ke[3]
    scaled = lambda p, q: (rot[0] * p, rot[1] * q, rot[2] * p, rot[3] * q)  # R(φ) · diag(p, q)
    return scaled(m0, m1), scaled(b0, b1), scaled(k0, k1)


def _adaptive_in_eigenbasis(depth: float, params: ControlParams) -> tuple[Mat2, Mat2, Mat2]:
    """Eqs. 15-23 with T ≠ I: M̃_e = diag(T M_e Tᵀ) …, the virtual matrices Tᵀ M̃_o T …, then R(φ)."""
    gains, r = params.virtual.adaptive, params.virtual.r
    t = np.array(params.eigvecs).reshape(2, 2)
    rot = np.array(params.rot).reshape(2, 2)
    tilde = lambda m: np.diag(t @ m @ t.T)
    m_e, b_e, k_e = tilde(params.endpoint.M), tilde(params.endpoint.B), tilde(params.endpoint.K)
    m_o = depth / r * gains.m_max
    b_o = 2.0 * gains.omega_n * gains.zeta * (m_e + m_o) - b_e
    k_o = gains.omega_n**2 * (m_e + m_o) - k_e
    back = lambda d: flat(rot @ t.T @ np.diag(d) @ t)
    return back(m_o), back(b_o), back(k_o)
