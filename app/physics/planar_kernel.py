"""One control + plant + X_v step of a planar arm, compiled by numba, its law ``law_kernel``'s.

The pure path (``Robot.task_dynamics`` → ``controller.control_torque`` → ``plant_step``,
``ideal_step``) spends ~25 µs of a step in the interpreter (numpy calls on 2-vectors, tuples,
named results) around ~4 µs of Pinocchio. For the paper's law under any of its readings (constant
a or eq. 8 literal, eq. 9 or eq. 10 literal injection, constant or adaptive impedance) with a
perfect sensor, no contact, no link spheres, one plant substep and g ≡ 0, this module does the same
algebra in one compiled call, the law through the one compiled form (``law_kernel.law``; the APF and
CBF beside it through ``avoid_kernel``), fed by the Pinocchio calls at the step's state (θ, θ̇):

    θ̈_h = ABA(θ, θ̇, 0) = −M⁻¹ n(θ, θ̇)             (n: Coriolis/centrifugal, g ≡ 0)
    a_h = J θ̈_h + J̇ θ̇                              (the tip's classical acceleration then)

With w = D_f θ̇ − τ₀ (joint friction minus the null-space torque) the law's
Ẍ* − J̇θ̇ + J M⁻¹ (h − τ₀) (``controller`` docstring, h = n + D_f θ̇) is Ẍ* − a_h + J M⁻¹ w,
and because ABA is linear in τ the plant's θ̈ = M⁻¹ (τ − D_f θ̇ − n) at the same state is

    θ̈ = θ̈_h + M⁻¹ Jᵀ F_cmd − M⁻¹ w,   τ = Jᵀ F_cmd + τ₀

so one ABA serves the law and the plant. Results equal the pure path's to rounding
(``tests/test_planar_kernel.py``). numba is imported on the first compiled step only (~0.5 s: not at
launch); without it the pure path runs. Compiled once into the user's cache folder
(``compile_cache``), the first time with one line saying so; loaded from there afterwards.
"""

from __future__ import annotations

import importlib.util

import numpy as np

from . import avoid_kernel, compile_cache, law_kernel
from .controller import SINGULAR_RATIO

# Layout of the parameter vector ``pack_params`` builds (the law's matrices: ``law_kernel.Packed``).
R, DAMPING, STIFFNESS, DT = 32, 33, 34, 35
FRICTION = 36  # then n friction coefficients, then n entries of θ₀ (the null-space rest posture)

# Layout of the output vector (what StepSample needs, and X_v after the step).
OUT_SIZE = 19  # (compiled_step unpacks exactly these, in this order)
X, XDOT, F_VIRTUAL, INSIDE, M_DIAG, B_DIAG, K_DIAG = 0, 2, 4, 6, 7, 9, 11
NEAR_SINGULAR, IDEAL_X, IDEAL_XDOT, SINGULAR = 13, 14, 16, 18  # SINGULAR: M_e + M_o Q refused (pure path)


def pack_params(params, robot, q_rest: np.ndarray, dt: float) -> np.ndarray:
    """The parameter vector of one (ControlParams, robot, θ₀, dt): built once per parameter set."""
    n = robot.nq
    prm = np.zeros(FRICTION + 2 * n)
    ns = params.nullspace
    prm[R] = params.virtual.r
    prm[DAMPING] = ns.damping if ns.active else 0.0
    prm[STIFFNESS] = ns.stiffness if ns.active else 0.0
    prm[DT] = dt
    prm[FRICTION : FRICTION + n] = robot.friction if robot.has_friction else 0.0
    prm[FRICTION + n :] = q_rest
    return prm


def _law(
    x0, x1, v0, v1, xd0, xd1, p0, p1, ov0, ov1, oa0, oa1, mats, r, exact, adaptive, gains, kind, other, out, k, buf,
    res, info,
):  # fmt: skip
    """Eqs. 6-9 through the one compiled law (``law_kernel.law``, F_ext = 0, an object camera), or the APF
    or CBF beside it (``avoid_kernel``: kind, other), for the state (X, Ẋ); writes F_o, inside and the
    impedance diagonals at ``out[k:]`` when k >= 0, and a singular effective inertia at
    ``out[SINGULAR]``; returns Ẍ. buf (7, 2), res (6, 2), info (2): scratch."""
    buf[0, 0], buf[0, 1], buf[1, 0], buf[1, 1], buf[2, 0], buf[2, 1] = x0, x1, v0, v1, xd0, xd1
    buf[3, 0] = buf[3, 1] = 0.0
    buf[4, 0], buf[4, 1], buf[5, 0], buf[5, 1], buf[6, 0], buf[6, 1] = p0, p1, ov0, ov1, oa0, oa1
    if kind == avoid_kernel.VBIC:
        law_kernel.law(
            buf[0], buf[1], buf[2], buf[3], buf[4], buf[5], buf[6], False, mats, r, exact, adaptive, gains, res, info
        )
    else:
        avoid_kernel.avoid(kind, buf[0], buf[1], buf[2], buf[3], buf[4], buf[5], buf[6], mats, other, res, info)
    if info[0] == law_kernel.SINGULAR:
        out[SINGULAR] = 1.0
    if k >= 0:
        out[k], out[k + 1] = res[1, 0], res[1, 1]
        out[k + 2] = 1.0 if info[0] == law_kernel.INSIDE else 0.0
        out[k + 3], out[k + 4] = res[3, 0], res[3, 1]
        out[k + 5], out[k + 6] = res[4, 0], res[4, 1]
        out[k + 7], out[k + 8] = res[5, 0], res[5, 1]
    return res[0, 0], res[0, 1]


def step(
    q, v, qdd_h, minv, jac, acc_h, x_tip, p0, p1, ov0, ov1, oa0, oa1, i0, i1, j0, j1, xd0, xd1, prm, out, q_new, v_new,
    mats, gains, exact, adaptive, literal, kind, other,
):  # fmt: skip
    """One step (module docstring); kind, other: the law (``avoid_kernel.pack``). p, ov, oa: X_o, Ẋ_o,
    Ẍ_o; i, j: X_v, Ẋ_v before the step; xd: X_d. Writes ``out`` (OUT_SIZE, layout above) and θ, θ̇
    after the step into ``q_new``, ``v_new``."""
    n = q.shape[0]
    dt = prm[DT]
    fr, rest = FRICTION, FRICTION + n
    x0, x1 = x_tip[0], x_tip[1]
    v0 = v1 = 0.0
    for i in range(n):
        v0 += jac[0, i] * v[i]
        v1 += jac[1, i] * v[i]
    # M⁻¹Jᵀ (n, 2), Λ⁻¹ = J M⁻¹ Jᵀ, M⁻¹ w with w = D_f θ̇ − τ₀
    mjt = np.empty((n, 2))
    mw = np.empty(n)
    w = np.empty(n)
    for i in range(n):
        w[i] = prm[fr + i] * v[i] + prm[DAMPING] * v[i] + prm[STIFFNESS] * (q[i] - prm[rest + i])
    for i in range(n):
        s0 = s1 = s2 = 0.0
        for j in range(n):
            s0 += minv[i, j] * jac[0, j]
            s1 += minv[i, j] * jac[1, j]
            s2 += minv[i, j] * w[j]
        mjt[i, 0], mjt[i, 1], mw[i] = s0, s1, s2
    lp = lq = lr = ls = b0 = b1 = 0.0
    for i in range(n):
        lp += jac[0, i] * mjt[i, 0]
        lq += jac[0, i] * mjt[i, 1]
        lr += jac[1, i] * mjt[i, 0]
        ls += jac[1, i] * mjt[i, 1]
        b0 += w[i] * mjt[i, 0]
        b1 += w[i] * mjt[i, 1]
    trace = lp + ls
    near = lp * ls - lq * lr < SINGULAR_RATIO * trace * trace
    if near:
        lp, ls = lp + SINGULAR_RATIO * trace, ls + SINGULAR_RATIO * trace
    det = lp * ls - lq * lr
    l0, l1, l2, l3 = ls / det, -lq / det, -lr / det, lp / det
    # Ẍ* (eqs. 8-9; eq. 10 literal: A = Λ) and the task force; the plant's θ̈ at the same state
    out[SINGULAR] = 0.0
    law_mats = mats
    if literal:
        law_mats = mats.copy()
        law_mats[7, 0, 0], law_mats[7, 0, 1], law_mats[7, 1, 0], law_mats[7, 1, 1] = l0, l1, l2, l3
    r = prm[R]
    buf, res, info = np.empty((7, 2)), np.empty((6, 2)), np.empty(2)
    a0, a1 = _law(
        x0, x1, v0, v1, xd0, xd1, p0, p1, ov0, ov1, oa0, oa1, law_mats, r, exact, adaptive, gains, kind, other, out,
        F_VIRTUAL, buf, res, info,
    )  # fmt: skip
    cx = a0 - acc_h[0] + b0
    cy = a1 - acc_h[1] + b1
    f0, f1 = l0 * cx + l1 * cy, l2 * cx + l3 * cy
    for i in range(n):
        vi = v[i] + (qdd_h[i] + mjt[i, 0] * f0 + mjt[i, 1] * f1 - mw[i]) * dt
        v_new[i] = vi
        q_new[i] = q[i] + vi * dt
    # X_v: eq. 9 against the true object, semi-implicit Euler
    e0, e1 = _law(
        i0, i1, j0, j1, xd0, xd1, p0, p1, ov0, ov1, oa0, oa1, mats, r, exact, adaptive, gains, kind, other, out, -1,
        buf, res, info,
    )  # fmt: skip
    j0, j1 = j0 + e0 * dt, j1 + e1 * dt
    out[X], out[X + 1], out[XDOT], out[XDOT + 1] = x0, x1, v0, v1
    out[NEAR_SINGULAR] = 1.0 if near else 0.0
    out[IDEAL_X], out[IDEAL_X + 1] = i0 + j0 * dt, i1 + j1 * dt
    out[IDEAL_XDOT], out[IDEAL_XDOT + 1] = j0, j1


_compiled = None


def available() -> bool:
    """numba is installed (without importing it)."""
    return importlib.util.find_spec("numba") is not None


NAME = "planar_kernel"  # its stamp in the compile cache


def compiled() -> bool:
    """The kernel is in the compile cache, from this very source (a launch then only loads it)."""
    return compile_cache.is_compiled(NAME, _sources())


def _sources() -> list[str]:
    """The files the step is built from (its compile-cache stamp)."""
    return [__file__, law_kernel.__file__, avoid_kernel.__file__]


def kernel():
    """``step`` compiled by numba (cached in the user's cache folder, ``compile_cache``), built on first use;
    the first time, with the one line ``compile_cache.COMPILING`` on stderr."""
    global _compiled, _law
    if _compiled is None:
        compile_cache.configure()
        import numba

        law_kernel.kernel()
        avoid_kernel.kernel()
        _law = numba.njit(cache=True)(_law)
        dispatcher = numba.njit(cache=True)(step)
        if not compiled():
            compile_cache.announce()
            a1, a2, a3, f, b = (
                numba.float64[::1],
                numba.float64[:, ::1],
                numba.float64[:, :, ::1],
                numba.float64,
                numba.boolean,
            )
            signature = (a1, a1, a1, a2, a2, a1, a1) + (f,) * 12 + (a1,) * 4 + (a3, a2, b, b, b, numba.int64, a1)
            dispatcher.compile(signature)  # the app's
            compile_cache.mark_compiled(NAME, _sources())
        _compiled = dispatcher
    return _compiled


def prepare() -> None:
    """Compile the kernel now if it is not in the cache yet (before the physics workers fork: they then
    share it, compiled once); a cached kernel is left to the workers to load (no numba in this process)."""
    if available() and not compiled():
        kernel()
