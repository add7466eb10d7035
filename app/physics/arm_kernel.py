"""One control + plant + X_v step of any arm (task dimension d, gravity or not), compiled by numba.

``planar_kernel`` for d = 2 and g ≡ 0, generalized: the same one-ABA algebra (its docstring), fed
by the Pinocchio calls at the step's state (θ, θ̇) and g(θ):

    θ̈_h = ABA(θ, θ̇, 0) = −M⁻¹ (C θ̇ + g),   a_h = J θ̈_h + J̇ θ̇
    Ẍ* − J̇θ̇ + J M⁻¹ (h − τ₀) = Ẍ* − a_h − J M⁻¹ g + J M⁻¹ w,   w = D_f θ̇ − τ₀,  h = C θ̇ + D_f θ̇
    F_cmd = Λ (…),  Λ = (J M⁻¹ Jᵀ)⁻¹ (damped near a singular posture: det Λ⁻¹ < ε (tr Λ⁻¹)^d)
    θ̈ = θ̈_h + M⁻¹ g + M⁻¹ Jᵀ F_cmd − M⁻¹ w     (τ = Jᵀ F_cmd + τ₀ + g: the gravity cancels)

the law Ẍ* through ``law_kernel.law`` (the one compiled form), and X_v by eq. 9 against the true
object, semi-implicit Euler as the plant. Results equal the pure path's (``controller_nd``,
``plant``, ``ideal``) to rounding: ``tests/test_arm_kernel.py`` on the Panda.
"""

from __future__ import annotations

import numpy as np

from . import law_kernel
from .controller import SINGULAR_RATIO
from .planar_kernel import DAMPING, DT, FRICTION, STIFFNESS, R

__all__ = ["kernel", "step"]


def _inverse(a):
    n = a.shape[0]
    out = np.empty((n, n))
    e, col, y, scratch = np.zeros(n), np.empty(n), np.empty(n), np.empty((n, n))
    det = 0.0
    for j in range(n):
        e[:] = 0.0
        e[j] = 1.0
        det = law_kernel._solve(a, e, col, scratch, y)
        out[:, j] = col
    return out, det


def step(q, v, qdd_h, minv, jac, acc_h, x_tip, g, task, prm, mats, gains, exact, adaptive, rows, joints):
    """One step (module docstring); d = len(x_tip), J = jac[:d]. task (6, d): X_o, Ẋ_o, Ẍ_o, X_v, Ẋ_v, X_d.
    rows (9, d) ← X, Ẋ, F_o, diag M_o, B_o, K_o, X_v and Ẋ_v after the step, and [inside, near singular,
    singular M_e + M_o Q] (then nothing else is valid: the pure path raises); joints (2, n) ← θ, θ̇ after.
    (Few arguments: numba checks each one's type at every call.)"""
    p, ov, oa, xi, xv, xd = task[0], task[1], task[2], task[3], task[4], task[5]
    flags, xi_new, xv_new, q_new, v_new = rows[8], rows[6], rows[7], joints[0], joints[1]
    n, d = q.shape[0], x_tip.shape[0]
    dt = prm[DT]
    xdot = np.zeros(d)
    for k in range(d):
        for i in range(n):
            xdot[k] += jac[k, i] * v[i]
    w = np.empty(n)
    for i in range(n):
        w[i] = prm[FRICTION + i] * v[i] + prm[DAMPING] * v[i] + prm[STIFFNESS] * (q[i] - prm[FRICTION + n + i])
    mjt, mw, mg = np.zeros((n, d)), np.zeros(n), np.zeros(n)
    for i in range(n):
        for j in range(n):
            for k in range(d):
                mjt[i, k] += minv[i, j] * jac[k, j]
            mw[i] += minv[i, j] * w[j]
            mg[i] += minv[i, j] * g[j]
    lam_inv = np.zeros((d, d))
    bias = np.zeros(d)  # J M⁻¹ w − J M⁻¹ g − a_h
    for k in range(d):
        for i in range(n):
            for m in range(d):
                lam_inv[k, m] += jac[k, i] * mjt[i, m]
            bias[k] += jac[k, i] * (mw[i] - mg[i])
        bias[k] -= acc_h[k]
    trace = 0.0
    for k in range(d):
        trace += lam_inv[k, k]
    lam, det = _inverse(lam_inv)
    near = det < SINGULAR_RATIO * trace**d
    if near:
        for k in range(d):
            lam_inv[k, k] += SINGULAR_RATIO * trace
        lam, det = _inverse(lam_inv)
    res, info = np.empty((6, d)), np.empty(2)
    zero = np.zeros(d)
    law_kernel.law(x_tip, xdot, xd, zero, p, ov, oa, False, mats, prm[R], exact, adaptive, gains, res, info)
    flags[0], flags[1], flags[2] = 1.0 if info[0] == law_kernel.INSIDE else 0.0, 1.0 if near else 0.0, 0.0
    if info[0] == law_kernel.SINGULAR:
        flags[2] = 1.0
        return
    c = np.empty(d)
    for k in range(d):
        c[k] = res[0, k] + bias[k]
    f = np.zeros(d)
    for k in range(d):
        for m in range(d):
            f[k] += lam[k, m] * c[m]
    for i in range(n):
        acc = qdd_h[i] + mg[i] - mw[i]
        for k in range(d):
            acc += mjt[i, k] * f[k]
        vi = v[i] + acc * dt
        v_new[i] = vi
        q_new[i] = q[i] + vi * dt
    for k in range(d):
        rows[0, k], rows[1, k], rows[2, k] = x_tip[k], xdot[k], res[1, k]
        rows[3, k], rows[4, k], rows[5, k] = res[3, k], res[4, k], res[5, k]
    law_kernel.law(xi, xv, xd, zero, p, ov, oa, False, mats, prm[R], exact, adaptive, gains, res, info)
    if info[0] == law_kernel.SINGULAR:
        flags[2] = 1.0
        return
    for k in range(d):
        xv_new[k] = xv[k] + res[0, k] * dt
        xi_new[k] = xi[k] + xv_new[k] * dt


_compiled = None


def kernel():
    """``step`` compiled by numba (cached in the user's cache folder, ``compile_cache``), built on first use."""
    global _compiled, _inverse
    if _compiled is None:
        import numba

        law_kernel.kernel()
        _inverse = numba.njit(cache=True)(_inverse)
        _compiled = numba.njit(cache=True)(step)
    return _compiled
