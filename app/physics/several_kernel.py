"""Eqs. 6-9 with several objects, compiled for the whole-run loop: ``several.combined`` on arrays.

The objects' X_o, Ẋ_o, Ẍ_o at every step (an object camera's, world frame) come as one array; at step
k each object j has |X_r,j| (``dists[j]``). With at most one inside the sphere (or ``nearest``: only
the nearest inside counts) it is the single-object law of that object (object 0 when none is inside),
``law_kernel.law_into`` itself. With two or more (``combine = "sum"``) the loop closes over all of them,
as ``several``'s module docstring writes it:

    (A + Σ_k M_o,k Q_k) Ẍ = A M_e⁻¹ R + Σ_k [M_o,k (Q_k Ẍ_o,k + c_k) + B_o,k Q_k Ẋ_r,k + K_o,k dX_o,k]

with each object's M_o,k, B_o,k, K_o,k, Q_k, c_k, dX_o,k from ``law_kernel.terms_into``; F_o = Σ_k F_o,k
= Σ_k [M_o,k (Q_k Ẍ_o,k + c_k) + …] − (Σ_k M_o,k Q_k) Ẍ; dX_o and the depth of the nearest object; the
impedance's diagonals summed. ``tests/test_compiled_run.py`` holds two-objects' run equal to the
stepped one (``several``'s numpy form).
"""

from __future__ import annotations

import math

from . import law_kernel
from .task_law import SINGULAR_INERTIA

__all__ = ["combined_into"]


def combined_into(x, xdot, xd, f_ext, objs, k, nearest, mats, r, exact, adaptive, gains, out, info, vec, mat, dists):
    """Ẍ, F_o … into out (6, d) and info as ``law_kernel.law_into`` writes them, for the objects ``objs``
    (K, N, 3, d) at step k (module docstring); dists (K,) ← |X_r,j|. vec (12, d), mat (6, d, d): scratch."""
    nk, d = objs.shape[0], x.shape[0]
    count, first, near_j, near_d = 0, -1, -1, math.inf
    for j in range(nk):
        s = 0.0
        for i in range(d):
            e = objs[j, k, 0, i] - x[i]
            s += e * e
        dists[j] = math.sqrt(s)
        if dists[j] < r:
            count += 1
            if first < 0:
                first = j
            if dists[j] < near_d:
                near_j, near_d = j, dists[j]
    if nearest and count > 0:
        count, first = 1, near_j
    if count <= 1:
        j = first if count == 1 else 0
        law_kernel.law_into(
            x, xdot, xd, f_ext, objs[j, k, 0], objs[j, k, 1], objs[j, k, 2], False, mats, r, exact, adaptive, gains,
            out, info, vec, mat,
        )  # fmt: skip
        return
    me_inv, be, ke, a_mat = mats[1], mats[2], mats[3], mats[7]
    x_r, v_r, rest, free, dx_o, c, f_known, rhs, xddot, y, qv, tv = (
        vec[0], vec[1], vec[2], vec[3], vec[4], vec[5], vec[6], vec[7], vec[8], vec[9], vec[10], vec[11]
    )  # fmt: skip
    mo, bo, ko, q, lhs, scratch = mat[0], mat[1], mat[2], mat[3], mat[4], mat[5]
    law_kernel.free_into(x, xdot, xd, f_ext, me_inv, be, ke, rest, free)
    for i in range(d):
        s = 0.0
        for j in range(d):
            s += a_mat[i, j] * free[j]
            lhs[i, j] = a_mat[i, j]
        rhs[i] = s
        out[1, i] = out[3, i] = out[4, i] = out[5, i] = 0.0  # (out[1]: Σ_k of the known terms, for now)
    for j in range(nk):
        if not dists[j] < r:
            continue
        dist2 = 0.0
        for i in range(d):
            x_r[i] = objs[j, k, 0, i] - x[i]
            v_r[i] = objs[j, k, 1, i] - xdot[i]
            dist2 += x_r[i] * x_r[i]
        law_kernel.terms_into(x_r, v_r, dists[j], dist2, r, mats, exact, adaptive, gains, dx_o, c, mo, bo, ko, q, qv,
                              tv, y)  # fmt: skip
        for i in range(d):  # Q Ẋ_r
            s = 0.0
            for m in range(d):
                s += q[i, m] * v_r[m]
            tv[i] = s
        for i in range(d):
            s = 0.0
            for m in range(d):
                mq = 0.0  # (M_o Q)[i, m]
                for n in range(d):
                    mq += mo[i, n] * q[n, m]
                lhs[i, m] += mq
                scratch[i, m] = mq
                s += bo[i, m] * tv[m] + ko[i, m] * dx_o[m] + mo[i, m] * c[m]
            f_known[i] = s
        for i in range(d):
            s = f_known[i]
            for m in range(d):
                s += scratch[i, m] * objs[j, k, 2, m]
            rhs[i] += s
            out[1, i] += s
            out[3, i] += mo[i, i]
            out[4, i] += bo[i, i]
            out[5, i] += ko[i, i]
    trace = 0.0
    for i in range(d):
        trace += lhs[i, i]
    det = law_kernel._solve(lhs, rhs, xddot, scratch, y)
    det_a = law_kernel._solve(a_mat, rhs, tv, scratch, y)
    if not (det > SINGULAR_INERTIA * det_a and trace > 0.0):
        info[0] = law_kernel.SINGULAR
        return
    for i in range(d):  # F_o = Σ_k known − (A + Σ_k M_o,k Q_k − A) Ẍ
        s = out[1, i]
        for m in range(d):
            s -= (lhs[i, m] - a_mat[i, m]) * xddot[m]
        out[1, i] = s
        out[0, i] = xddot[i]
    rho = dists[near_j]
    scale = 1.0 - r / rho if rho > 0.0 else 0.0
    for i in range(d):
        out[2, i] = (objs[near_j, k, 0, i] - x[i]) * scale
    info[0], info[1] = law_kernel.INSIDE, r - rho


_compiled = None


def kernel():
    """``combined_into`` compiled by numba (its parts first; cached in the user's folder), built on first use."""
    global _compiled
    if _compiled is None:
        import numba

        law_kernel.kernel()
        _compiled = numba.njit(cache=True)(combined_into)
        globals()["combined_into"] = _compiled  # (what a compiled caller, ``run_kernel``, resolves it to)
    return _compiled
