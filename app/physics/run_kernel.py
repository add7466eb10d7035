"""A whole run's steps in one compiled loop: control (eqs. 3-5, 10), plant (eq. 1) and X_v, no Pinocchio.

Each step k (t = k dt) does what ``Simulation.step`` does on its pure path, for the paper's law under
every reading (``law_kernel.law``) or the APF and CBF beside it (``avoid_kernel``), the object as a
perfect sensor or an object camera saw it (its frames given), any arm ``chain_kernel`` packs (planar
or spatial, with friction and gravity), any number of plant substeps, and contact (``contact_kernel``):

    Λ = (J M⁻¹ Jᵀ)⁻¹ (damped near a singular posture),   τ₀ = −D_n θ̇ − K_n (θ − θ₀)
    τ = g + τ₀ + Jᵀ (Λ (Ẍ* − J̇θ̇ + J M⁻¹ (h − τ₀)) − F_ext),   h = C θ̇ + D_f θ̇    (``controller``)
    θ̈ = M⁻¹ (τ + Jᵀ F_c − C θ̇ − D_f θ̇ − g) per substep h_s = dt / s, θ̇ += θ̈ h_s, θ += θ̇ h_s  (``plant``)
    X_v: eq. 9 against the true object and F_ext, the step's own substeps               (``ideal``)

F_ext = F_c at the step's start (an ideal force sensor); near contact the plant takes the contact's
substeps with F_c re-evaluated at each, against the objects where they are then: the loop stops
before such a step (``SUBSTEPS``) for the caller to give it those states. It writes the CSV's row k
(``runner`` layout: t, X, X_o, X_v, F_o, diag M_o, B_o, K_o, inside, θ, X_o as seen, |F_ext|) into a
preallocated array: nothing is allocated per step beyond the law's scratch. The loop stops before a
step the pure path must take (a speed over ``Simulation.check_speeds``' bounds, or a singular
M_e + M_o Q): the caller hands that step to ``Simulation.step``, which raises the error naming it.
``tests/test_compiled_run.py`` holds a run equal to the stepped one to 1e-12.
"""

from __future__ import annotations

import numpy as np

from . import avoid_kernel, chain_kernel, contact_kernel, law_kernel, links_kernel, several_kernel
from .controller import SINGULAR_RATIO
from .planar_kernel import DAMPING, DT, FRICTION, STIFFNESS, R

__all__ = ["NAME", "OK", "STOPPED", "SUBSTEPS", "kernel", "run", "sources"]

OK, STOPPED, SUBSTEPS = 0, 1, 2  # status[0]: every step done; stopped before step status[1] (the pure path
# takes it); or stopped before step status[1] for the objects at its status[3] contact substeps' instants


def _inverse_into(a, out, col, e, scratch, y):
    """out = a⁻¹ (Gaussian elimination, ``law_kernel._solve``); returns det a."""
    d = a.shape[0]
    det = 0.0
    for j in range(d):
        for i in range(d):
            e[i] = 1.0 if i == j else 0.0
        det = law_kernel._solve(a, e, col, scratch, y)
        for i in range(d):
            out[i, j] = col[i]
    return det


def _relative_frame(objs, hist, j, dt, rel):
    """The frame a camera that sees X_r exposed at step j and delivers later (``vision.VisionSensor``,
    "true" rates; objs: X_o with the camera's error on the position; ``relative_frames``): X_r, Ẋ_r
    then and Ẍ_r = Ẍ_o − (Ẋ(t_e + dt) − Ẋ(t_e)) / dt;
    before the first arrives, the one exposed before the run (X_r(0), Ẋ_r(0), Ẍ_o(0)); hist: X, Ẋ so far."""
    d = rel.shape[1]
    for i in range(d):
        if j >= 0:
            rel[0, i] = objs[0, j, 0, i] - hist[j, 0, i]
            rel[1, i] = objs[0, j, 1, i] - hist[j, 1, i]
            rel[2, i] = objs[0, j, 2, i] - (hist[j + 1, 1, i] - hist[j, 1, i]) / dt
        else:
            rel[0, i] = objs[0, 0, 0, i] - hist[0, 0, i]
            rel[1, i] = objs[0, 0, 1, i] - hist[0, 1, i]
            rel[2, i] = objs[0, 0, 2, i]


def run(
    chain,
    objs,
    ideal,
    seens,
    shown,
    flags,
    cells,
    nearest,
    points,
    lprm,
    frames,
    hist,
    xd,
    prm,
    cprm,
    subs,
    sub_at,
    mats,
    gains,
    exact,
    adaptive,
    literal,
    kind,
    other,
    substeps,
    limits,
    state,
    data,
    status,
    nears,
    k0,
    k1,
):
    """Steps k0 … k1 − 1 (module docstring). chain: ``chain_kernel.Chain``; objs (K, N, 3, d): X_o, Ẋ_o,
    Ẍ_o of objects 0 … K − 1 at each step (the CSV's X_o); ideal, seens (K, N, 3, d): the same as X_v
    and the controller's law take them (an object camera's frames; a hidden object far away; or ``objs``
    itself); shown (N, d): where the controller believes object 0 is; flags (K, N): each object seen
    (1) or hidden (0); cells: write the per-object columns (several objects or a line of sight); nearest:
    ``[virtual] combine = "nearest"`` (``several_kernel``; K = 1: the one object's law); points, lprm: the
    link spheres (``links_kernel.pack``; no points: none); frames (N,) or empty: a camera that sees X_r,
    the exposure step of the frame it hands the law at each step (``relative_frames.schedule``: its frame
    formed here from hist (N, 2, d) ← X, Ẋ at each step, seens[0] carrying its errors); xd (d,): X_d;
    prm: ``planar_kernel.pack_params``; cprm: ``contact_kernel.pack``; subs (K, S, 2, d): X_o, Ẋ_o of each
    object at the contact substeps' instants of step sub_at (the caller's, after ``SUBSTEPS``); mats, gains,
    exact, adaptive: ``law_kernel.Packed``'s; literal: eq. 10 as printed; kind, other: the law
    (``avoid_kernel.pack``: the paper's, APF or CBF, and the latter's parameters); substeps: the plant's per
    step; limits: (max task speed, max joint speed); state (2n + 2d,): θ, θ̇, X_v, Ẋ_v, updated in place; data:
    the rows; status (4,) ← [OK, STOPPED or SUBSTEPS, the next step, steps near a singular posture (added), the
    contact substeps wanted]; nears: each step k's near-singular flag (1 or 0) where k < its length (a live
    tab's samples carry it; a whole run's count is status[2])."""
    geo, axis, body, tip, gravity, gravity_on = chain
    n, d = axis.shape[0], xd.shape[0]
    dt, r = prm[DT], prm[R]
    h_ideal = dt / substeps
    rot, org, zax, com, iw = (
        np.empty((n, 3, 3)),
        np.empty((n, 3)),
        np.empty((n, 3)),
        np.empty((n, 3)),
        np.empty((n, 3, 3)),
    )
    kin, m, minv, h, g = np.empty((n, 5, 3)), np.empty((n, n)), np.empty((n, n)), np.empty(n), np.empty(n)
    jac, xs, tmp = np.empty((d, n)), np.empty((3, 3)), np.empty((n + 10, 3))
    q, v = state[:n], state[n : 2 * n]
    xi, xv = state[2 * n : 2 * n + d], state[2 * n + d :]
    lam_inv, lam, sq, col, e, y = (
        np.empty((d, d)),
        np.empty((d, d)),
        np.empty((d, d)),
        np.empty(d),
        np.empty(d),
        np.empty(d),
    )
    law_mats = mats.copy()
    res, info, f_ext, f_sub = np.empty((6, d)), np.empty(2), np.zeros(d), np.empty(d)
    vec, mat = np.empty((12, d)), np.empty((6, d, d))  # the law's scratch
    mjt, w, tau, tau0, c, qdd = np.empty((n, d)), np.empty(n), np.empty(n), np.empty(n), np.empty(d), np.empty(n)
    xi2, xv2 = np.empty(d), np.empty(d)
    fr, rest = FRICTION, FRICTION + n
    g_x, g_o, g_v, g_f, g_m, g_b, g_k = 1, 1 + d, 1 + 2 * d, 1 + 3 * d, 1 + 4 * d, 1 + 5 * d, 1 + 6 * d
    at_inside = 1 + 7 * d
    at_q = at_inside + 1
    at_seen = at_q + n
    nk = objs.shape[0]
    tau_links, lcol = np.zeros(n), np.empty(3)
    rel = np.empty((3, d))  # a relative camera's frame: X_r, Ẋ_r, Ẍ_r
    relative = frames.shape[0] > 0
    link_sum = lprm[links_kernel.SUM] != 0.0
    dists, dists_seen = np.empty(nk), np.empty(nk)
    at_obj = at_seen + d + 2  # seen, then X_o,j, inside_j, seen_j of each object j ≥ 1 (``cells``)
    for k in range(k0, k1):
        p, ov, oa = seens[0, k, 0], seens[0, k, 1], seens[0, k, 2]
        chain_kernel.terms(
            geo, axis, body, tip, gravity, gravity_on, q, v, rot, org, zax, com, iw, kin, m, minv, h, g, jac, xs, tmp
        )
        x, xdot, jdqd = xs[0, :d], xs[1, :d], xs[2, :d]
        speed = 0.0  # Simulation.check_speeds
        for i in range(d):
            speed += abs(xdot[i]) + abs(xv[i])
        plant_n, h_sub, loaded = substeps, dt / substeps, False
        late = relative and frames[k] != k  # (a frame used at its own exposure closes the loop as X_o's would)
        vv = 0.0
        for i in range(n):
            vv += v[i] * v[i]
        if not (speed < limits[0] and ((k & 63) != 0 or vv < limits[1] * limits[1])):
            status[0], status[1] = STOPPED, k
            return
        for i in range(n):  # M⁻¹Jᵀ; Λ⁻¹ = J M⁻¹ Jᵀ
            for a in range(d):
                s = 0.0
                for j in range(n):
                    s += minv[i, j] * jac[a, j]
                mjt[i, a] = s
        trace = 0.0
        for a in range(d):
            for b in range(d):
                s = 0.0
                for i in range(n):
                    s += jac[a, i] * mjt[i, b]
                lam_inv[a, b] = s
            trace += lam_inv[a, a]
        if cprm[contact_kernel.ON] != 0.0 and contact_kernel.force_into(x, xdot, objs, k, cprm, f_ext):
            plant_n = contact_kernel.substeps(lam_inv, cprm, dt, substeps)
            if sub_at != k:  # the objects at the substeps' instants: the caller's (``compiled_run``)
                status[0], status[1], status[3] = SUBSTEPS, k, plant_n
                return
            h_sub, loaded = dt / plant_n, True
        det = _inverse_into(lam_inv, lam, col, e, sq, y)
        near = det < SINGULAR_RATIO * trace**d
        if near:
            for a in range(d):
                lam_inv[a, a] += SINGULAR_RATIO * trace
            _inverse_into(lam_inv, lam, col, e, sq, y)
        if literal:  # eq. 10 as printed: A = Λ
            for a in range(d):
                for b in range(d):
                    law_mats[7, a, b] = lam[a, b]
        if relative:  # (X, Ẋ kept: the frames' and, if the loop stops, the sensor's replay)
            for i in range(d):
                hist[k, 0, i], hist[k, 1, i] = x[i], xdot[i]
        if nk > 1:
            several_kernel.combined_into(
                x, xdot, xd, f_ext, seens, k, nearest, law_mats, r, exact, adaptive, gains, res, info, vec, mat,
                dists_seen,
            )  # fmt: skip
        elif late:
            _relative_frame(seens, hist, frames[k], dt, rel)
            law_kernel.law_into(
                x, xdot, xd, f_ext, rel[0], rel[1], rel[2], True, law_mats, r, exact, adaptive, gains, res, info,
                vec, mat,
            )  # fmt: skip
        elif kind == avoid_kernel.VBIC:
            law_kernel.law_into(
                x, xdot, xd, f_ext, p, ov, oa, False, law_mats, r, exact, adaptive, gains, res, info, vec, mat
            )
        else:
            avoid_kernel.avoid(kind, x, xdot, xd, f_ext, p, ov, oa, mats, other, res, info)
        if info[0] == law_kernel.SINGULAR:
            status[0], status[1] = STOPPED, k
            return
        row = data[k]
        row[0] = k * dt
        for i in range(d):
            row[g_x + i], row[g_o + i], row[g_v + i], row[g_f + i] = x[i], objs[0, k, 0, i], xi[i], res[1, i]
            row[g_m + i], row[g_b + i], row[g_k + i] = res[3, i], res[4, i], res[5, i]
            row[at_seen + i] = x[i] + rel[0, i] if late else shown[k, i]
        row[at_inside] = 1.0 if info[0] == law_kernel.INSIDE else 0.0
        for i in range(n):
            row[at_q + i] = q[i]
        row[at_seen + d] = 0.0
        for i in range(d):
            row[at_seen + d] += f_ext[i] * f_ext[i]
        row[at_seen + d] = np.sqrt(row[at_seen + d])
        if nk > 1:
            row[at_inside] = 1.0 if dists_seen[0] < r else 0.0
        if cells:
            row[at_obj] = flags[0, k]
            for j in range(1, nk):
                at = at_obj + 1 + (j - 1) * (d + 2)
                for i in range(d):
                    row[at + i] = objs[j, k, 0, i]
                row[at + d] = 1.0 if dists_seen[j] < r else 0.0
                row[at + d + 1] = flags[j, k]
        links = points.shape[0] > 0 and links_kernel.links_into(
            points, lprm, rot, org, zax, seens, k, v, tau_links, lcol
        )
        for i in range(n):  # τ₀ (with τ_links under "nullspace") and h − τ₀
            tau0[i] = -prm[DAMPING] * v[i] - prm[STIFFNESS] * (q[i] - prm[rest + i])
            if links and not link_sum:
                tau0[i] += tau_links[i]
            w[i] = h[i] + prm[fr + i] * v[i] - tau0[i]
        for a in range(d):  # Ẍ* − J̇θ̇ + J M⁻¹ (h − τ₀)
            s = res[0, a] - jdqd[a]
            for i in range(n):
                s += w[i] * mjt[i, a]
            c[a] = s
        for i in range(n):  # τ = Jᵀ Λ c + τ₀ + g
            s = 0.0
            for a in range(d):
                f = 0.0
                for b in range(d):
                    f += lam[a, b] * c[b]
                s += (f - f_ext[a]) * jac[a, i]
            tau[i] = s + tau0[i] + g[i]
            if links and link_sum:
                tau[i] += tau_links[i]
        for i in range(d):
            xi2[i], xv2[i] = xi[i], xv[i]
        p, ov, oa = ideal[0, k, 0], ideal[0, k, 1], ideal[0, k, 2]
        for _ in range(substeps):  # X_v: eq. 9 (A = M_e) against the true object, held
            if nk > 1:
                several_kernel.combined_into(
                    xi2, xv2, xd, f_ext, ideal, k, nearest, mats, r, exact, adaptive, gains, res, info, vec, mat,
                    dists,
                )  # fmt: skip
            elif kind == avoid_kernel.VBIC:
                law_kernel.law_into(
                    xi2, xv2, xd, f_ext, p, ov, oa, False, mats, r, exact, adaptive, gains, res, info, vec, mat
                )
            else:
                avoid_kernel.avoid(kind, xi2, xv2, xd, f_ext, p, ov, oa, mats, other, res, info)
            if info[0] == law_kernel.SINGULAR:  # (before the plant moves: the pure path retakes the step)
                status[0], status[1] = STOPPED, k
                return
            for i in range(d):
                xv2[i] += res[0, i] * h_ideal
                xi2[i] += xv2[i] * h_ideal
        for sub in range(plant_n):  # the plant, τ held
            if sub > 0:
                chain_kernel.terms(
                    geo, axis, body, tip, gravity, gravity_on, q, v, rot, org, zax, com, iw, kin, m, minv, h, g, jac,
                    xs, tmp,
                )  # fmt: skip
            for i in range(n):
                w[i] = tau[i] - h[i] - prm[fr + i] * v[i] - g[i]
            if loaded:  # the contact's load Jᵀ F_c at the substep (the objects at t + sub h_sub)
                contact_kernel.force_into(x, xdot, subs, sub, cprm, f_sub)
                for i in range(n):
                    for a in range(d):
                        w[i] += f_sub[a] * jac[a, i]
            for i in range(n):
                s = 0.0
                for j in range(n):
                    s += minv[i, j] * w[j]
                qdd[i] = s
            for i in range(n):
                v[i] += qdd[i] * h_sub
                q[i] += v[i] * h_sub
        for i in range(d):
            xi[i], xv[i] = xi2[i], xv2[i]
        status[2] += 1 if near else 0
        if k < nears.shape[0]:
            nears[k] = 1.0 if near else 0.0
    status[0], status[1] = OK, k1


_compiled = None
NAME = "run_kernel"  # its stamp in the compile cache


def sources() -> list[str]:
    """The files the compiled loop is built from (its compile-cache stamp)."""
    return [
        __file__,
        chain_kernel.__file__,
        law_kernel.__file__,
        avoid_kernel.__file__,
        several_kernel.__file__,
        links_kernel.__file__,
        contact_kernel.__file__,
    ]


def kernel():
    """``run`` compiled by numba (its parts first), built on first use; cached in the user's folder."""
    global _compiled
    if _compiled is None:
        import numba

        law_kernel.kernel()
        chain_kernel.kernel()
        globals()["_inverse_into"] = numba.njit(cache=True)(_inverse_into)
        globals()["_relative_frame"] = numba.njit(cache=True)(_relative_frame)
        avoid_kernel.kernel()
        several_kernel.kernel()
        links_kernel.kernel()
        contact_kernel.kernel()
        _compiled = numba.njit(cache=True)(run)
    return _compiled
