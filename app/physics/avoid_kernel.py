"""The laws beside the paper's, compiled for the whole-run loop: APF (``apf``) and the CBF filter (``cbf``).

The same formulas as ``apf._planar`` / ``apf_acceleration_nd`` and ``cbf._planar`` / ``cbf_acceleration_nd``
(their module docstrings), for any d, on arrays, writing what ``law_kernel.law_into`` writes so that
``run_kernel`` records either alike: out (6, d) ← Ẍ, F (the CSV's fo_*), dX_o, and zero impedance
diagonals; info ← [OUTSIDE/INSIDE, depth]. APF: Ẍ = M_e⁻¹ (F_ext − B_e dẊ − K_e dX + F),
F = η (1/ρ − 1/ρ₀)/ρ³ (X − X_o) for 0 < ρ < ρ₀. CBF: Ẍ = Ẍ_imp + max(0, c − gᵀẌ_imp)/|g|² g, g = 2p.
``tests/test_laws.py`` holds it equal to the numpy forms to 1e-12 on random states (``acceleration``: the
same arguments and result as theirs); ``tests/test_compiled_run.py`` compare-fig4's and -fig9's runs.
"""

from __future__ import annotations

import math

import numpy as np

from . import compile_cache, law_kernel

__all__ = ["APF", "CBF", "VBIC", "acceleration", "avoid", "kernel", "pack"]

VBIC, APF, CBF = 0, 1, 2  # the kind of law a run's loop calls
KINDS = {"vbic": VBIC, "apf": APF, "cbf": CBF}


def pack(params) -> tuple[int, np.ndarray]:
    """(kind, its parameters): APF [η, ρ₀], CBF [r_min, α₁, α₂], the paper's law none."""
    law = params.law
    kind = KINDS[law.kind]
    if kind == APF:
        return kind, np.array([law.eta, law.rho0, 0.0])
    if kind == CBF:
        return kind, np.array([law.r_min, law.alpha1, law.alpha2])
    return kind, np.zeros(3)


def avoid(kind, x, xdot, xd, f_ext, p, ov, oa, mats, prm, out, info):
    """Ẍ and F of APF or CBF (module docstring) at (X, Ẋ) under F_ext for the object (X_o, Ẋ_o, Ẍ_o) seen.
    mats: ``law_kernel.Packed.mats`` (M_e, M_e⁻¹, B_e, K_e); prm: ``pack``'s."""
    d = x.shape[0]
    me, me_inv, be, ke = mats[0], mats[1], mats[2], mats[3]
    rho2 = 0.0
    for i in range(d):
        rho2 += (x[i] - p[i]) * (x[i] - p[i])
    rho = math.sqrt(rho2)
    for i in range(d):
        out[3, i] = out[4, i] = out[5, i] = 0.0
    info[0] = law_kernel.OUTSIDE
    if kind == APF:
        eta, rho0 = prm[0], prm[1]
        scale = 0.0
        if 0.0 < rho < rho0:
            scale = eta * (1.0 / rho - 1.0 / rho0) / (rho * rho * rho)
        for i in range(d):
            out[1, i] = scale * (x[i] - p[i])
        for i in range(d):
            s = out[1, i] + f_ext[i]
            for j in range(d):
                s -= be[i, j] * xdot[j] + ke[i, j] * (x[j] - xd[j])
            out[2, i] = s  # (the rest, for a moment)
        for i in range(d):
            s = 0.0
            for j in range(d):
                s += me_inv[i, j] * out[2, j]
            out[0, i] = s
        inside = rho < rho0
        f = 1.0 - rho0 / rho if inside and rho > 0.0 else 1.0
        for i in range(d):
            out[2, i] = (p[i] - x[i]) * f
        info[0] = law_kernel.INSIDE if inside else law_kernel.OUTSIDE
        info[1] = max(rho0 - rho, 0.0)
        return
    r_min, a1, a2 = prm[0], prm[1], prm[2]
    for i in range(d):
        s = f_ext[i]
        for j in range(d):
            s -= be[i, j] * xdot[j] + ke[i, j] * (x[j] - xd[j])
        out[2, i] = s
    for i in range(d):  # Ẍ_imp
        s = 0.0
        for j in range(d):
            s += me_inv[i, j] * out[2, j]
        out[0, i] = s
    h = rho2 - r_min * r_min
    hdot = pa = qq = ga = 0.0
    for i in range(d):
        hdot += 2.0 * (x[i] - p[i]) * (xdot[i] - ov[i])
        pa += (x[i] - p[i]) * oa[i]
        qq += (xdot[i] - ov[i]) * (xdot[i] - ov[i])
        ga += 2.0 * (x[i] - p[i]) * out[0, i]
    c = 2.0 * pa - 2.0 * qq - (a1 + a2) * hdot - a1 * a2 * h
    shortfall = c - ga
    norm2 = 4.0 * rho2
    info[1] = max(r_min - rho, 0.0)
    if shortfall <= 0.0 or norm2 == 0.0:
        for i in range(d):
            out[1, i] = 0.0
            out[2, i] = p[i] - x[i]
        return
    lam = 2.0 * shortfall / norm2
    for i in range(d):
        s = 0.0
        for j in range(d):
            s += me[i, j] * lam * (x[j] - p[j])
        out[1, i] = s
    for i in range(d):
        out[0, i] += lam * (x[i] - p[i])
    scale = 1.0 - r_min / rho if rho > 0.0 else 1.0
    for i in range(d):
        out[2, i] = (p[i] - x[i]) * scale
    info[0] = law_kernel.INSIDE


_compiled = None


def kernel():
    """``avoid`` compiled by numba (cached in the user's cache folder), built on first use."""
    global _compiled
    if _compiled is None:
        compile_cache.configure()
        import numba

        _compiled = numba.njit(cache=True)(avoid)
        globals()["avoid"] = _compiled  # (what a compiled caller, ``run_kernel``, resolves it to)
    return _compiled


def acceleration(x, xdot, x_desired, obj, params, f_ext=None):
    """``apf_acceleration_nd`` / ``cbf_acceleration_nd`` through the compiled ``avoid`` (an ``ObjectState``)."""
    from .impedance import VirtualContact
    from .task_law import TaskAcceleration

    kind, prm = pack(params)
    d = len(x)
    mats = law_kernel.Packed(params).mats
    out, info = np.zeros((6, d)), np.zeros(2)
    f = np.zeros(d) if f_ext is None else f_ext
    arr = [np.ascontiguousarray(v, dtype=float) for v in (x, xdot, x_desired, f)]
    seen = [np.ascontiguousarray(v, dtype=float) for v in (obj.position, obj.velocity, obj.acceleration)]
    kernel()(kind, *arr, *seen, mats, prm, out, info)
    zero = np.zeros((d, d))
    contact = VirtualContact(info[0] == law_kernel.INSIDE, tuple(out[2].tolist()), float(info[1]), zero, zero, zero)
    return TaskAcceleration(tuple(out[0].tolist()), tuple(out[1].tolist()), contact)
