"""Eqs. 6-9 and 21-23, compiled: the law of ``task_law_nd.general_acceleration_nd`` for any d, every reading.

One numba function, ``law``, on arrays (X ∈ R^d, d = 2 or 3): constant a or eq. 8 taken literally
(``exact``), an object camera (the algebraic loop (A + M_o Q) Ẍ = …, solved by Gaussian elimination
with partial pivoting: numba's ``np.linalg`` would need SciPy) or a relative one (F_o known), eq. 9's
A = M_e or eq. 10's literal A = Λ, the constant impedance R(φ) M_o … or the adaptive one of eqs.
21-23 (R(φ) Tᵀ diag(·) T). The formulas, term by term, are the numpy reference's (its docstring);
``tests/test_law_forms.py`` holds the two equal to 1e-12 on random states. ``acceleration`` packs a
``ControlParams`` and a reading for it and returns the reference's ``TaskAcceleration``; a singular
effective inertia falls back to the reference, which raises the error that names it.
"""

from __future__ import annotations

import math

import numpy as np

from . import compile_cache
from .impedance import VirtualContact
from .task_law import SINGULAR_INERTIA, TaskAcceleration

__all__ = ["Packed", "acceleration", "free_into", "law", "law_into", "pack", "terms_into"]

OUTSIDE, INSIDE, SINGULAR = 0, 1, 2  # info[0]; info[1]: the depth r − |X_r| inside


def _solve(a, b, out, m, y):
    """out = a⁻¹ b by Gaussian elimination with partial pivoting, in the scratch m (d, d) and y (d) (a, b
    untouched); returns det(a)."""
    n = b.shape[0]
    for i in range(n):
        y[i] = b[i]
        for j in range(n):
            m[i, j] = a[i, j]
    det = 1.0
    for c in range(n):
        p = c
        for i in range(c + 1, n):
            if abs(m[i, c]) > abs(m[p, c]):
                p = i
        if p != c:
            det = -det
            for j in range(n):
                m[c, j], m[p, j] = m[p, j], m[c, j]
            y[c], y[p] = y[p], y[c]
        det *= m[c, c]
        if m[c, c] == 0.0:
            return 0.0
        for i in range(c + 1, n):
            f = m[i, c] / m[c, c]
            for j in range(c, n):
                m[i, j] -= f * m[c, j]
            y[i] -= f * y[c]
    for i in range(n - 1, -1, -1):
        s = y[i]
        for j in range(i + 1, n):
            s -= m[i, j] * out[j]
        out[i] = s / m[i, i]
    return det


def terms_into(x_r, v_r, dist, dist2, r, mats, exact, adaptive, gains, dx_o, c, mo, bo, ko, q, qv, tv, y):
    """One object inside the sphere (0 ≤ |X_r| = dist < r, dist2 = |X_r|²): dX_o (eq. 7), M_o, B_o, K_o
    (R(φ)-turned, or eqs. 21-23 from the depth), and eq. 8's dẊ_o = Q Ẋ_r, dẌ_o = Q Ẍ_r + c (Q = I, c = 0
    for a constant a); qv, tv, y: scratch. Returns the depth r − dist."""
    d = x_r.shape[0]
    scale = 1.0 - r / dist if dist > 0.0 else 0.0
    for i in range(d):
        dx_o[i] = x_r[i] * scale
    depth = r - dist
    if adaptive:  # eqs. 21-23 per eigen-direction, back to the world as R(φ) Tᵀ diag(·) T
        rot, t = mats[8], mats[9]
        tm, tb, tk = qv, tv, y
        for i in range(d):
            tm[i] = depth / r * gains[3, i]
            tb[i] = 2.0 * gains[4, i] * gains[5, i] * (gains[0, i] + tm[i]) - gains[1, i]
            tk[i] = gains[4, i] ** 2 * (gains[0, i] + tm[i]) - gains[2, i]
        for i in range(d):
            for j in range(d):
                sm = sb = sk = 0.0
                for k in range(d):
                    rt = 0.0  # (R(φ) Tᵀ)[i, k]
                    for m in range(d):
                        rt += rot[i, m] * t[k, m]
                    w = rt * t[k, j]
                    sm += w * tm[k]
                    sb += w * tb[k]
                    sk += w * tk[k]
                mo[i, j], bo[i, j], ko[i, j] = sm, sb, sk
    else:
        for i in range(d):
            for j in range(d):
                mo[i, j], bo[i, j], ko[i, j] = mats[4, i, j], mats[5, i, j], mats[6, i, j]
    for i in range(d):
        c[i] = 0.0
        for j in range(d):
            q[i, j] = 1.0 if i == j else 0.0
    if exact and dist > 0.0:  # eq. 8 literally (``eq8``): Q = I − (r/ρ) P, c = (r/ρ)(2 ȧ ρ̇ + a (ȧ · Ẋ_r))
        kk = r / dist
        rho_dot = ad_v = 0.0
        for i in range(d):
            rho_dot += x_r[i] / dist * v_r[i]
        for i in range(d):  # ȧ = P Ẋ_r / ρ, into qv
            s = 0.0
            for j in range(d):
                s += ((1.0 if i == j else 0.0) - x_r[i] * x_r[j] / dist2) * v_r[j]
            qv[i] = s / dist
        for i in range(d):
            ad_v += qv[i] * v_r[i]
        for i in range(d):
            for j in range(d):
                q[i, j] = (1.0 if i == j else 0.0) - kk * ((1.0 if i == j else 0.0) - x_r[i] * x_r[j] / dist2)
            c[i] = kk * (2.0 * qv[i] * rho_dot + x_r[i] / dist * ad_v)
    return depth


def free_into(x, xdot, xd, f_ext, me_inv, be, ke, rest, free):
    """The end-point's own impedance without an object: rest ← R = F_ext − B_e Ẋ − K_e (X − X_d) and
    free ← M_e⁻¹ R (eq. 9 with F_o = 0)."""
    d = x.shape[0]
    for i in range(d):
        s = f_ext[i]
        for j in range(d):
            s -= be[i, j] * xdot[j] + ke[i, j] * (x[j] - xd[j])
        rest[i] = s
    for i in range(d):
        s = 0.0
        for j in range(d):
            s += me_inv[i, j] * rest[j]
        free[i] = s


def law(x, xdot, xd, f_ext, seen_x, seen_v, seen_a, relative, mats, r, exact, adaptive, gains, out, info):
    """``law_into`` with its scratch allocated (module docstring)."""
    d = x.shape[0]
    vec, mat = np.empty((12, d)), np.empty((6, d, d))
    law_into(x, xdot, xd, f_ext, seen_x, seen_v, seen_a, relative, mats, r, exact, adaptive, gains, out, info, vec, mat)


def law_into(
    x, xdot, xd, f_ext, seen_x, seen_v, seen_a, relative, mats, r, exact, adaptive, gains, out, info, vec, mat
):
    """Eqs. 6-9 (module docstring). seen_*: the object's X_o, Ẋ_o, Ẍ_o (object camera) or X_r, Ẋ_r, Ẍ_r
    (``relative``); mats (11, d, d): M_e, M_e⁻¹, B_e, K_e, R(φ)M_o, R(φ)B_o, R(φ)K_o, A (M_e or Λ), R(φ),
    T, and spare; gains (6, d): M̃_e, B̃_e, K̃_e (diagonals in T's basis), M_max, ω_n, ζ (adaptive).
    Writes out (6, d): Ẍ, F_o, dX_o and the diagonals of the impedance used (M_o, B_o, K_o: zero
    outside), and info: [OUTSIDE/INSIDE/SINGULAR, depth]. vec (12, d), mat (6, d, d): scratch (rows of
    each), no other temporaries."""
    d = x.shape[0]
    me_inv, be, ke, a_mat = mats[1], mats[2], mats[3], mats[7]
    x_r, v_r, rest, free, dx_o, c, f_known, rhs, xddot, y, qv, tv = (
        vec[0], vec[1], vec[2], vec[3], vec[4], vec[5], vec[6], vec[7], vec[8], vec[9], vec[10], vec[11]
    )  # fmt: skip
    dist2 = 0.0
    for i in range(d):
        x_r[i] = seen_x[i] if relative else seen_x[i] - x[i]
        v_r[i] = seen_v[i] if relative else seen_v[i] - xdot[i]
        dist2 += x_r[i] * x_r[i]
    free_into(x, xdot, xd, f_ext, me_inv, be, ke, rest, free)
    for i in range(d):
        out[0, i], out[1, i], out[2, i] = free[i], 0.0, x_r[i]
        out[3, i] = out[4, i] = out[5, i] = 0.0
    info[0], info[1] = OUTSIDE, 0.0
    dist = math.sqrt(dist2)
    if dist >= r:
        return
    mo, bo, ko, q, mq, scratch = mat[0], mat[1], mat[2], mat[3], mat[4], mat[5]
    depth = terms_into(x_r, v_r, dist, dist2, r, mats, exact, adaptive, gains, dx_o, c, mo, bo, ko, q, qv, tv, y)
    for i in range(d):  # M_o Q; Q Ẋ_r
        s = 0.0
        for j in range(d):
            mqij = 0.0
            for k in range(d):
                mqij += mo[i, k] * q[k, j]
            mq[i, j] = mqij
            s += q[i, j] * v_r[j]
        tv[i] = s
    for i in range(d):  # F_known = B_o Q Ẋ_r + K_o dX_o + M_o c
        s = 0.0
        for j in range(d):
            s += bo[i, j] * tv[j] + ko[i, j] * dx_o[j] + mo[i, j] * c[j]
        f_known[i] = s
    info[1] = depth
    for i in range(d):
        out[2, i] = dx_o[i]
        out[3, i], out[4, i], out[5, i] = mo[i, i], bo[i, i], ko[i, i]
    if relative:
        for i in range(d):
            s = f_known[i]
            for j in range(d):
                s += mq[i, j] * seen_a[j]
            rhs[i] = s  # F_o, known
        _solve(a_mat, rhs, xddot, scratch, y)
        for i in range(d):
            out[0, i], out[1, i] = free[i] + xddot[i], rhs[i]
        info[0] = INSIDE
        return
    eff = q  # (Q is no longer needed: A + M_o Q in its place)
    trace = 0.0
    for i in range(d):
        s = f_known[i]
        for j in range(d):
            eff[i, j] = a_mat[i, j] + mq[i, j]
            s += a_mat[i, j] * free[j] + mq[i, j] * seen_a[j]
        rhs[i] = s
        trace += eff[i, i]
    det = _solve(eff, rhs, xddot, scratch, y)
    det_a = _solve(a_mat, rhs, tv, scratch, y)
    if not (det > SINGULAR_INERTIA * det_a and trace > 0.0):
        info[0] = SINGULAR
        return
    for i in range(d):
        s = f_known[i]
        for j in range(d):
            s += mq[i, j] * (seen_a[j] - xddot[j])
        out[0, i], out[1, i] = xddot[i], s
    info[0] = INSIDE


_compiled = None


def kernel():
    """``law`` compiled by numba (cached in the user's cache folder), built on first use."""
    global _compiled
    if _compiled is None:
        compile_cache.configure()
        import numba

        globals()["_solve"] = numba.njit(cache=True)(_solve)
        globals()["terms_into"] = numba.njit(cache=True)(terms_into)
        globals()["free_into"] = numba.njit(cache=True)(free_into)
        globals()["law_into"] = numba.njit(cache=True)(law_into)
        _compiled = numba.njit(cache=True)(law)
        globals()["law"] = _compiled  # (what a compiled caller, ``planar_kernel``, resolves it to)
    return _compiled


class Packed:
    """A ``ControlParams`` as the kernel's arrays (built once per parameter set)."""

    def __init__(self, params) -> None:
        from .task_law_nd import square

        d = params.dim
        self.d = d
        mats = np.zeros((11, d, d))
        for i, name in enumerate(("me", "me_inv", "be", "ke", "mo_rot", "bo_rot", "ko_rot")):
            mats[i] = square(params, name)
        mats[7] = mats[0]
        mats[8] = square(params, "rot")
        t = np.eye(d) if params.eigvecs is None else np.array(params.eigvecs, dtype=float).reshape(d, d)
        mats[9] = t
        self.mats = mats
        self.gains = np.zeros((6, d))
        self.adaptive = params.virtual.adaptive is not None
        if self.adaptive:
            g = params.virtual.adaptive
            for i, m in enumerate((params.endpoint.M, params.endpoint.B, params.endpoint.K)):
                self.gains[i] = np.diag(t @ np.asarray(m, dtype=float) @ t.T)
            self.gains[3], self.gains[4], self.gains[5] = g.m_max, g.omega_n, g.zeta
        self.r = float(params.virtual.r)
        self.exact = params.virtual.kinematics == "exact"


def pack(params) -> Packed:
    return Packed(params)


def acceleration(x, xdot, x_desired, obj, params, f_ext=None, inertia=None, packed: Packed | None = None):
    """``general_acceleration_nd`` through the compiled ``law`` (same arguments, same result)."""
    from ..scenario.sensor import RelativeState
    from .task_law_nd import general_acceleration_nd

    p = packed or Packed(params)
    d = p.d
    relative = obj.__class__ is RelativeState
    if relative:
        seen = (obj.x_r, obj.xdot_r, obj.xddot_r)
    else:
        seen = (obj.position, obj.velocity, obj.acceleration)
    mats = p.mats
    if inertia is not None:
        mats = mats.copy()
        mats[7] = np.asarray(inertia, dtype=float).reshape(d, d)
    out, info = np.zeros((6, d)), np.zeros(2)
    arr = [np.ascontiguousarray(v, dtype=float) for v in (x, xdot, x_desired, np.zeros(d) if f_ext is None else f_ext)]
    seen = [np.ascontiguousarray(v, dtype=float) for v in seen]
    kernel()(*arr, *seen, relative, mats, p.r, p.exact, p.adaptive, p.gains, out, info)
    if info[0] == SINGULAR:
        return general_acceleration_nd(x, xdot, x_desired, obj, params, f_ext, inertia)  # raises the named error
    inside = info[0] == INSIDE
    diagonals = (tuple(out[i].tolist()) for i in (3, 4, 5))  # (the diagonals: what a step's sample records)
    contact = VirtualContact(inside, tuple(out[2].tolist()), float(info[1]), *diagonals)
    return TaskAcceleration(tuple(out[0].tolist()), tuple(out[1].tolist()), contact)
