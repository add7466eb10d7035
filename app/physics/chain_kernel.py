"""A serial arm of revolute joints, compiled: eq. 1's terms without Pinocchio, for whole runs in one call.

``Robot``'s Pinocchio model, packed once (``pack``) into arrays numba reads: per joint its placement
in the parent joint's frame (R_p, p_p), its axis a (unit, joint frame), its body's mass m, centre of
mass c (joint frame) and rotational inertia I_c about it; the tip frame's placement in its joint's
frame; gravity g₀ (world). Only serial chains of revolute joints (Pinocchio's RX, RY, RZ; the three
shipped arms) are packed: anything else gives None, and the run keeps Pinocchio (``compiled_run``).

At (θ, θ̇), all in the world frame (Newton-Euler, Craig's form):

    R_i = R_{i−1} R_p,i Rot(a_i, θ_i),   o_i = o_{i−1} + R_{i−1} p_p,i,   z_i = R_i a_i
    ω_i = ω_{i−1} + z_i θ̇_i,   ω̇_i = ω̇_{i−1} + z_i θ̈_i + ω_{i−1} × z_i θ̇_i
    a_o,i = a_o,i−1 + ω̇_{i−1} × (o_i − o_{i−1}) + ω_{i−1} × (ω_{i−1} × (o_i − o_{i−1}))   (a_o,base = −g₀ or 0)
    τ_i = z_i · N_i,  N_i = I_i ω̇_i + ω_i × I_i ω_i + (c_i − o_i) × m_i a_c,i + Σ_children (N_j + (o_j − o_i) × F_j)

so ``rnea`` (θ̈ = 0) gives C(θ, θ̇) θ̇ (and g(θ) with gravity on); the mass matrix from the bodies'
Jacobians, M_ij = Σ_{k ≥ max(i,j)} m_k (z_i × (c_k − o_i)) · (z_j × (c_k − o_j)) + z_iᵀ I_k z_j, and M⁻¹
by Cholesky; the tip's X, J (linear rows: z_i × (X − o_i)) and J̇θ̇ (the tip's classical acceleration
at θ̈ = 0, gravity off). ``tests/test_chain_kernel.py`` holds each equal to Pinocchio's to 1e-12.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin

__all__ = ["Chain", "Terms", "chain_origins", "pack", "terms"]

_AXES = {"JointModelRX": (1.0, 0.0, 0.0), "JointModelRY": (0.0, 1.0, 0.0), "JointModelRZ": (0.0, 0.0, 1.0)}


class Chain(NamedTuple):
    """The packed arm: geo (n + 1, 4, 3) rows 0-2 R_p, row 3 p_p (entry n: the tip in its joint's frame);
    axis (n, 3); body (n, 5, 3): [m, 0, 0], c, I_c; tip: the tip frame's joint (0-based); gravity (3,)
    with ``gravity_on`` (False for an arm in the horizontal plane: g(θ) ≡ 0)."""

    geo: np.ndarray
    axis: np.ndarray
    body: np.ndarray
    tip: int
    gravity: np.ndarray
    gravity_on: bool


def pack(robot) -> Chain | None:
    """``robot``'s model as a ``Chain``; None unless it is a serial chain of revolute joints."""
    model = robot.model
    n = model.njoints - 1
    if n != robot.nq or model.nv != robot.nq:
        return None
    shorts = [model.joints[j].shortname() for j in range(1, n + 1)]
    if any(s not in _AXES for s in shorts) or list(model.parents)[1:] != list(range(n)):
        return None
    if np.any(model.armature) or np.any(model.rotorInertia):
        return None
    geo, axis, body = np.zeros((n + 1, 4, 3)), np.zeros((n, 3)), np.zeros((n, 5, 3))
    for i in range(n):
        placement, inertia = model.jointPlacements[i + 1], model.inertias[i + 1]
        geo[i, :3], geo[i, 3] = placement.rotation, placement.translation
        axis[i] = _AXES[shorts[i]]
        body[i, 0, 0], body[i, 1], body[i, 2:] = inertia.mass, inertia.lever, inertia.inertia
    frame = model.frames[robot.tip_frame_id]
    geo[n, :3], geo[n, 3] = frame.placement.rotation, frame.placement.translation
    return Chain(geo, axis, body, int(frame.parentJoint) - 1, np.array(model.gravity.linear), not robot.gravity_free)


class Terms(NamedTuple):
    """Scratch and results of ``terms`` for an arm of n joints in a task of d: every array preallocated."""

    rot: np.ndarray  # (n, 3, 3) R_i
    org: np.ndarray  # (n, 3) o_i
    zax: np.ndarray  # (n, 3) z_i
    com: np.ndarray  # (n, 3) c_i, world
    iw: np.ndarray  # (n, 3, 3) I_i, world
    kin: np.ndarray  # (n, 5, 3) ω, ω̇, a_o, F, N of the last pass
    m: np.ndarray  # (n, n) M, then its Cholesky factor's scratch
    minv: np.ndarray  # (n, n) M⁻¹
    h: np.ndarray  # (n,) C θ̇
    g: np.ndarray  # (n,) g(θ)
    jac: np.ndarray  # (d, n) J, linear rows
    tip: np.ndarray  # (3, 3) X, Ẋ, J̇θ̇ (3-D; the task takes the first d)
    tmp: np.ndarray  # (n + 10, 3) scratch


def scratch(n: int, d: int) -> Terms:
    """Preallocated ``Terms`` for n joints and a task of dimension d."""
    return Terms(
        np.zeros((n, 3, 3)), np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3, 3)),
        np.zeros((n, 5, 3)), np.zeros((n, n)), np.zeros((n, n)), np.zeros(n), np.zeros(n), np.zeros((d, n)),
        np.zeros((3, 3)), np.zeros((n + 10, 3)),
    )  # fmt: skip


def _cross(a, b, out):
    x = a[1] * b[2] - a[2] * b[1]
    y = a[2] * b[0] - a[0] * b[2]
    z = a[0] * b[1] - a[1] * b[0]
    out[0], out[1], out[2] = x, y, z


def kinematics(geo, axis, body, q, rot, org, zax, com, iw, tmp):
    """R_i, o_i, z_i, c_i and I_i = R_i I_c Rᵢᵀ (world) of every joint at θ (module docstring); tmp (8, 3):
    scratch."""
    n = q.shape[0]
    a = tmp[:3]
    for i in range(n):
        for r in range(3):  # A = R_{i−1} R_p,i ; o_i = o_{i−1} + R_{i−1} p_p,i
            for c in range(3):
                if i == 0:
                    a[r, c] = geo[i, r, c]
                else:
                    t = 0.0
                    for k in range(3):
                        t += rot[i - 1, r, k] * geo[i, k, c]
                    a[r, c] = t
            if i == 0:
                org[i, r] = geo[i, 3, r]
            else:
                s = org[i - 1, r]
                for k in range(3):
                    s += rot[i - 1, r, k] * geo[i, 3, k]
                org[i, r] = s
        ax, ay, az = axis[i, 0], axis[i, 1], axis[i, 2]
        cq, sq = np.cos(q[i]), np.sin(q[i])
        vq = 1.0 - cq  # Rot(a, θ) = I cos θ + sin θ [a]× + (1 − cos θ) a aᵀ
        e = ((cq + ax * ax * vq, ax * ay * vq - az * sq, ax * az * vq + ay * sq),
             (ay * ax * vq + az * sq, cq + ay * ay * vq, ay * az * vq - ax * sq),
             (az * ax * vq - ay * sq, az * ay * vq + ax * sq, cq + az * az * vq))  # fmt: skip
        for r in range(3):
            zax[i, r] = a[r, 0] * ax + a[r, 1] * ay + a[r, 2] * az
            for c in range(3):
                rot[i, r, c] = a[r, 0] * e[0][c] + a[r, 1] * e[1][c] + a[r, 2] * e[2][c]
        for r in range(3):
            s = org[i, r]
            for k in range(3):
                s += rot[i, r, k] * body[i, 1, k]
            com[i, r] = s
        for r in range(3):  # I_i = R I_c Rᵀ, as (R I_c) Rᵀ
            for c in range(3):
                a[r, c] = rot[i, r, 0] * body[i, 2, c] + rot[i, r, 1] * body[i, 3, c] + rot[i, r, 2] * body[i, 4, c]
        for r in range(3):
            for c in range(3):
                iw[i, r, c] = a[r, 0] * rot[i, c, 0] + a[r, 1] * rot[i, c, 1] + a[r, 2] * rot[i, c, 2]


def rnea(body, org, zax, com, iw, v, acc, base_acc, kin, tau, tmp):
    """τ = M θ̈ + C θ̇ (+ g with base_acc = −g₀) by Newton-Euler in the world frame; kin (n, 5, 3) keeps
    each joint's ω, ω̇, a_o, F, N (module docstring); tmp (8, 3): scratch."""
    n = v.shape[0]
    t1, t2, t3, r = tmp[4], tmp[5], tmp[6], tmp[7]
    for i in range(n):
        w, wd, ao = kin[i, 0], kin[i, 1], kin[i, 2]
        if i == 0:
            for k in range(3):
                w[k] = zax[i, k] * v[i]
                wd[k] = zax[i, k] * acc[i]
                ao[k] = base_acc[k]
        else:
            wp, wdp, aop = kin[i - 1, 0], kin[i - 1, 1], kin[i - 1, 2]
            for k in range(3):
                r[k] = org[i, k] - org[i - 1, k]
                t1[k] = zax[i, k] * v[i]
            _cross(wp, t1, t2)
            for k in range(3):
                w[k] = wp[k] + t1[k]
                wd[k] = wdp[k] + zax[i, k] * acc[i] + t2[k]
            _cross(wdp, r, t1)
            _cross(wp, r, t2)
            _cross(wp, t2, t3)
            for k in range(3):
                ao[k] = aop[k] + t1[k] + t3[k]
        f, nn = kin[i, 3], kin[i, 4]
        for k in range(3):
            r[k] = com[i, k] - org[i, k]
        _cross(wd, r, t1)
        _cross(w, r, t2)
        _cross(w, t2, t3)
        mass = body[i, 0, 0]
        for k in range(3):
            f[k] = mass * (ao[k] + t1[k] + t3[k])
        for k in range(3):
            t1[k] = iw[i, k, 0] * w[0] + iw[i, k, 1] * w[1] + iw[i, k, 2] * w[2]
        _cross(w, t1, t2)
        _cross(r, f, t3)
        for k in range(3):
            nn[k] = iw[i, k, 0] * wd[0] + iw[i, k, 1] * wd[1] + iw[i, k, 2] * wd[2] + t2[k] + t3[k]
    for i in range(n - 1, -1, -1):
        f, nn = kin[i, 3], kin[i, 4]
        if i + 1 < n:
            fc, nc = kin[i + 1, 3], kin[i + 1, 4]
            for k in range(3):
                r[k] = org[i + 1, k] - org[i, k]
            _cross(r, fc, t1)
            for k in range(3):
                f[k] += fc[k]
                nn[k] += nc[k] + t1[k]
        tau[i] = zax[i, 0] * nn[0] + zax[i, 1] * nn[1] + zax[i, 2] * nn[2]


def mass_inverse(body, org, zax, com, iw, m, minv, tmp):
    """M (module docstring) into m, then M⁻¹ into minv by Cholesky (m is overwritten by its factor L);
    tmp (8, 3): scratch."""
    n = org.shape[0]
    ji, jj, r = tmp[4], tmp[5], tmp[6]
    for i in range(n):
        for j in range(i, n):
            s = 0.0
            for k in range(j, n):
                for c in range(3):
                    r[c] = com[k, c] - org[i, c]
                _cross(zax[i], r, ji)
                for c in range(3):
                    r[c] = com[k, c] - org[j, c]
                _cross(zax[j], r, jj)
                s += body[k, 0, 0] * (ji[0] * jj[0] + ji[1] * jj[1] + ji[2] * jj[2])
                for c in range(3):
                    s += zax[i, c] * (iw[k, c, 0] * zax[j, 0] + iw[k, c, 1] * zax[j, 1] + iw[k, c, 2] * zax[j, 2])
            m[i, j] = m[j, i] = s
    for j in range(n):  # M = L Lᵀ, L in the lower triangle of m
        s = m[j, j]
        for k in range(j):
            s -= m[j, k] * m[j, k]
        m[j, j] = np.sqrt(s)
        for i in range(j + 1, n):
            s = m[i, j]
            for k in range(j):
                s -= m[i, k] * m[j, k]
            m[i, j] = s / m[j, j]
    for j in range(n):  # L⁻¹ in minv's upper part transposed: solve L y = e_j, then Lᵀ x = y
        for i in range(n):
            s = 1.0 if i == j else 0.0
            for k in range(i):
                s -= m[i, k] * minv[k, j]
            minv[i, j] = s / m[i, i]
        for i in range(n - 1, -1, -1):
            s = minv[i, j]
            for k in range(i + 1, n):
                s -= m[k, i] * minv[k, j]
            minv[i, j] = s / m[i, i]


def terms(geo, axis, body, tip, gravity, gravity_on, q, v, rot, org, zax, com, iw, kin, m, minv, h, g, jac, xs, tmp):
    """Everything a step needs at (θ, θ̇): M⁻¹, h = C θ̇, g(θ) (0 with gravity off), J (d rows), and
    xs (3, 3): the tip's X, Ẋ = J θ̇ and J̇θ̇ (module docstring); tmp (n + 10, 3): scratch."""
    n, d = q.shape[0], jac.shape[0]
    kinematics(geo, axis, body, q, rot, org, zax, com, iw, tmp)
    mass_inverse(body, org, zax, com, iw, m, minv, tmp)
    zero, base = tmp[8 : 8 + n, 0], tmp[8 + n]
    for i in range(n):
        zero[i] = 0.0
    base[0] = base[1] = base[2] = 0.0
    rnea(body, org, zax, com, iw, v, zero, base, kin, h, tmp)
    x, xdot, jdqd = xs[0], xs[1], xs[2]
    t1, t2, t3, r = tmp[4], tmp[5], tmp[6], tmp[7]
    for k in range(3):  # X = o_t + R_t p_tip; r = X − o_t
        s = 0.0
        for c in range(3):
            s += rot[tip, k, c] * geo[n, 3, c]
        r[k] = s
        x[k] = org[tip, k] + s
    w, wd, ao = kin[tip, 0], kin[tip, 1], kin[tip, 2]  # J̇θ̇ = a_o + ω̇ × r + ω × (ω × r), at θ̈ = 0, no gravity
    _cross(wd, r, t1)
    _cross(w, r, t2)
    _cross(w, t2, t3)
    for k in range(3):
        jdqd[k] = ao[k] + t1[k] + t3[k]
        xdot[k] = 0.0
    for i in range(n):
        if i <= tip:
            for k in range(3):
                r[k] = x[k] - org[i, k]
            _cross(zax[i], r, t1)
        else:
            t1[0] = t1[1] = t1[2] = 0.0
        for k in range(d):
            jac[k, i] = t1[k]
        for k in range(3):
            xdot[k] += t1[k] * v[i]
    if gravity_on:
        for k in range(3):
            base[k] = -gravity[k]
        rnea(body, org, zax, com, iw, zero, zero, base, kin, g, tmp)
    else:
        for i in range(n):
            g[i] = 0.0


def origins(geo, axis, body, tip, q_rows, out):
    """The joint origins o_1 … o_n and the tip's X at each row of θ (N, n), world: out (N, n + 1, 3)."""
    n = q_rows.shape[1]
    rot, org, zax, com, iw = (
        np.empty((n, 3, 3)),
        np.empty((n, 3)),
        np.empty((n, 3)),
        np.empty((n, 3)),
        np.empty((n, 3, 3)),
    )
    tmp = np.empty((8, 3))
    for k in range(q_rows.shape[0]):
        kinematics(geo, axis, body, q_rows[k], rot, org, zax, com, iw, tmp)
        for i in range(n):
            for c in range(3):
                out[k, i, c] = org[i, c]
        for c in range(3):
            out[k, n, c] = (
                org[tip, c]
                + rot[tip, c, 0] * geo[n, 3, 0]
                + rot[tip, c, 1] * geo[n, 3, 1]
                + rot[tip, c, 2] * geo[n, 3, 2]
            )


_compiled = None
_origins = None


def chain_origins(chain: Chain, q_rows: np.ndarray) -> np.ndarray:
    """``origins`` compiled, for a run's θ rows: (N, n + 1, 3)."""
    global _origins
    if _origins is None:
        import numba

        kernel()
        _origins = numba.njit(cache=True)(origins)
    out = np.empty((len(q_rows), q_rows.shape[1] + 1, 3))
    _origins(chain.geo, chain.axis, chain.body, chain.tip, np.ascontiguousarray(q_rows, dtype=float), out)
    return out


def kernel():
    """``terms`` compiled by numba (its helpers first), built on first use; cached in the user's folder."""
    global _compiled
    if _compiled is None:
        from . import compile_cache

        compile_cache.configure()
        import numba

        for name in ("_cross", "kinematics", "rnea", "mass_inverse"):
            globals()[name] = numba.njit(cache=True)(globals()[name])
        _compiled = numba.njit(cache=True)(terms)
        globals()["terms"] = _compiled
    return _compiled


def python_terms(robot, q, v):
    """Pinocchio's values of what ``terms`` computes (for checks): M⁻¹, C θ̇, g, J (3 rows), X, Ẋ, J̇θ̇."""
    model, data, fid, world = robot.model, robot.data, robot.tip_frame_id, pin.LOCAL_WORLD_ALIGNED
    pin.forwardKinematics(model, data, q, v, np.zeros(robot.nq))
    x = pin.updateFramePlacement(model, data, fid).translation.copy()
    xdot = pin.getFrameVelocity(model, data, fid, world).linear.copy()
    jdqd = pin.getFrameClassicalAcceleration(model, data, fid, world).linear.copy()
    jac = pin.computeFrameJacobian(model, data, q, fid, world)[:3].copy()
    minv = pin.computeMinverse(model, data, q).copy()
    minv = np.triu(minv) + np.triu(minv, 1).T
    g = pin.computeGeneralizedGravity(model, data, q).copy()
    h = pin.nonLinearEffects(model, data, q, v) - g
    return minv, h, g, jac, x, xdot, jdqd
