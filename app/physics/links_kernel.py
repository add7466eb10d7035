"""The link spheres (``whole_arm``), compiled for the whole-run loop: τ_links = Σ_k J_kᵀ F_k on arrays.

For each sphere-carrying point P_k = o_j + R_j p_k (p_k in its joint j's frame, the joint origins and
axes ``chain_kernel.kinematics`` gives) and each object X_o the controller sees (every object's spheres
add up, as ``object_tracks.join_link_spheres`` sums them):

    X_r,k = X_o − P_k,   dX_o,k = X_r,k (1 − r/|X_r,k|),   F_k = B (Ẋ_o − J_k θ̇) + K dX_o,k   if |X_r,k| < r

with J_k's column i ≤ j the planar rows of z_i × (P_k − o_i) (zero past j): ``whole_arm.link_spheres``'
formulas. ``tests/test_compiled_run.py`` holds the whole-arm preset's runs equal to the stepped ones.
"""

from __future__ import annotations

import math

import numpy as np

from ..scenario.whole_arm import PRIORITIES

__all__ = ["SUM", "links_into", "pack"]

SUM = 9  # lprm[SUM]: 1 for priority "sum" (τ_links added as it is), 0 for "nullspace" (projected with τ₀)


def pack(robot, whole_arm) -> tuple[np.ndarray, np.ndarray] | None:
    """(points (L, 4): the joint (0-based) and the point in its frame; lprm (10,): r, B, K row-major, sum),
    or None when the links are not the chain's joints 1 … n (what ``chain_kernel`` packs)."""
    from ..scenario.whole_arm import check_robot
    from .whole_arm import link_joints, locate

    if link_joints(robot) != tuple(range(1, robot.nq + 1)):
        return None
    located = locate(robot, check_robot(robot.name, whole_arm))
    points = np.array([(joint - 1, *offset) for joint, offset in located], dtype=float).reshape(-1, 4)
    lprm = np.zeros(10)
    lprm[0] = whole_arm.r
    lprm[1:5], lprm[5:9] = whole_arm.b, whole_arm.k
    lprm[SUM] = float(whole_arm.priority == PRIORITIES[1])
    return points, lprm


def links_into(points, lprm, rot, org, zax, seens, k, v, tau, col):
    """tau (n,) ← τ_links of the points against every object ``seens[:, k]`` (module docstring); col (3,):
    scratch. Returns whether some point is inside some sphere."""
    n = tau.shape[0]
    r = lprm[0]
    b00, b01, b10, b11 = lprm[1], lprm[2], lprm[3], lprm[4]
    k00, k01, k10, k11 = lprm[5], lprm[6], lprm[7], lprm[8]
    for i in range(n):
        tau[i] = 0.0
    any_inside = False
    for p in range(points.shape[0]):
        j = int(points[p, 0])
        px, py, pz = org[j, 0], org[j, 1], org[j, 2]
        for c in range(3):
            px += rot[j, 0, c] * points[p, 1 + c]
            py += rot[j, 1, c] * points[p, 1 + c]
            pz += rot[j, 2, c] * points[p, 1 + c]
        for o in range(seens.shape[0]):
            rx, ry = seens[o, k, 0, 0] - px, seens[o, k, 0, 1] - py
            dist = math.hypot(rx, ry)
            if dist >= r:
                continue
            any_inside = True
            vx = vy = 0.0  # Ṗ = J_k θ̇
            for i in range(j + 1):
                dx, dy, dz = px - org[i, 0], py - org[i, 1], pz - org[i, 2]
                col[0] = zax[i, 1] * dz - zax[i, 2] * dy
                col[1] = zax[i, 2] * dx - zax[i, 0] * dz
                vx += col[0] * v[i]
                vy += col[1] * v[i]
            scale = 1.0 - r / dist if dist > 0.0 else 0.0
            ex, ey = rx * scale, ry * scale
            wx, wy = seens[o, k, 1, 0] - vx, seens[o, k, 1, 1] - vy
            fx = b00 * wx + b01 * wy + k00 * ex + k01 * ey
            fy = b10 * wx + b11 * wy + k10 * ex + k11 * ey
            for i in range(j + 1):
                dx, dy, dz = px - org[i, 0], py - org[i, 1], pz - org[i, 2]
                tau[i] += fx * (zax[i, 1] * dz - zax[i, 2] * dy) + fy * (zax[i, 2] * dx - zax[i, 0] * dz)
    return any_inside


_compiled = None


def kernel():
    """``links_into`` compiled by numba (cached in the user's folder), built on first use."""
    global _compiled
    if _compiled is None:
        import numba

        _compiled = numba.njit(cache=True)(links_into)
        globals()["links_into"] = _compiled  # (what a compiled caller, ``run_kernel``, resolves it to)
    return _compiled
