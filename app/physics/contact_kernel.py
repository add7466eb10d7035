"""Contact (``contact``) for the whole-run loop: F_c summed over the objects, the near test, the substeps.

The same formulas as ``contact.contact_force``, ``contact.near``, ``contact.lightest_task_inertia`` and
``contact.substeps_for``, on arrays, with nothing allocated:

    F_c = Σ_j f_j n_j,   n_j = (X − X_o,j)/|X − X_o,j|,   f_j = k_c δ_j + sat(c_c δ̇_j, k_c δ_j)   (δ_j > 0)
    near: |X − X_o,j| − ρ ≤ 2 |Ẋ − Ẋ_o,j| dt + 0.1 mm for some j
    n_sub = min(100, max(1, ⌈max(√(k_c/m), c_c/m) dt / 0.01⌉)),   m = min(λ_min(Λ), λ_min(M_e))

with λ_min(Λ) = 1 / λ_max(Λ⁻¹) of the (2, 2) Λ⁻¹ = J M⁻¹ Jᵀ (contact is planar only). ``pack`` puts
[on, ρ, k_c, c_c, λ_min(M_e), dt] into one array the loop reads (``ON`` = 0: contact off).
"""

from __future__ import annotations

import math

import numpy as np

from .contact import OMEGA_H_MAX, SUBSTEPS_MAX

__all__ = ["ME_MIN", "ON", "SIZE", "SUBSTEPS_MAX", "force_into", "kernel", "pack", "substeps"]

ON, RADIUS, STIFFNESS, DAMPING, ME_MIN, DT = range(6)
SIZE = 6


def pack(contact, params, dt: float) -> np.ndarray:
    """[on, ρ, k_c, c_c, λ_min of M_e's symmetric part, dt] (``Simulation._contact``'s numbers)."""
    out = np.zeros(SIZE)
    if not contact.enabled:
        return out
    a, b, c, d = params.me
    out[:ME_MIN] = 1.0, contact.radius, contact.stiffness, contact.damping
    out[ME_MIN] = 0.5 * (a + d) - math.hypot(0.5 * (a - d), 0.5 * (b + c))
    out[DT] = dt
    return out


def force_into(x, xdot, objs, k, cprm, f):
    """f (d,) ← F_c summed over the objects objs[j, k] (X_o, Ẋ_o, …: (K, N, ≥ 2, d)); returns whether
    any is near (module docstring)."""
    nk, d = objs.shape[0], x.shape[0]
    for i in range(d):
        f[i] = 0.0
    near = False
    for j in range(nk):
        dist2, speed2 = 0.0, 0.0
        for i in range(d):
            dx, dv = x[i] - objs[j, k, 0, i], xdot[i] - objs[j, k, 1, i]
            dist2 += dx * dx
            speed2 += dv * dv
        dist = math.sqrt(dist2)
        if dist - cprm[RADIUS] <= 2.0 * math.sqrt(speed2) * cprm[DT] + 1e-4:
            near = True
        penetration = cprm[RADIUS] - dist
        if penetration <= 0.0 or dist == 0.0:  # apart, or the centres coincide (n undefined)
            continue
        rate = 0.0
        for i in range(d):
            rate += (xdot[i] - objs[j, k, 1, i]) * ((x[i] - objs[j, k, 0, i]) / dist)
        spring = cprm[STIFFNESS] * penetration
        size = spring + min(spring, max(-spring, cprm[DAMPING] * -rate))
        for i in range(d):
            f[i] += size * ((x[i] - objs[j, k, 0, i]) / dist)
    return near


def substeps(lam_inv, cprm, dt, base):
    """The plant's substeps near contact: max(base, n_sub) for Λ⁻¹ (2, 2) (module docstring)."""
    p, q, s = lam_inv[0, 0], 0.5 * (lam_inv[0, 1] + lam_inv[1, 0]), lam_inv[1, 1]
    half, off = 0.5 * (p - s), q
    mass = min(1.0 / (0.5 * (p + s) + math.sqrt(half * half + off * off)), cprm[ME_MIN])
    rate = max(math.sqrt(cprm[STIFFNESS] / mass), cprm[DAMPING] / mass)
    return max(base, min(SUBSTEPS_MAX, max(1, math.ceil(rate * dt / OMEGA_H_MAX - 1e-9))))


def kernel():
    """This module's functions compiled by numba (cached in the user's folder), built on first use."""
    import numba

    for name in ("force_into", "substeps"):
        if not hasattr(globals()[name], "py_func"):
            globals()[name] = numba.njit(cache=True)(globals()[name])
