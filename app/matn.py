"""Task-space algebra for any dimension d (numpy): the 3-D task of a spatial arm (d = 3).

The planar law keeps its float tuples (``mat2``); these are the general forms, used off the
planar fast path: R(φ) about an axis (Rodrigues' formula) and the smallest eigenvalue of a
matrix's symmetric part (positive definiteness of M_e, M_e + R(φ) M_o).
"""

from __future__ import annotations

import math

import numpy as np

from .mat2 import rotation as planar_rotation

Z_AXIS = (0.0, 0.0, 1.0)


def rotation(phi_rad: float, dim: int = 2, axis=Z_AXIS) -> np.ndarray:
    """R(φ): for d = 2 the plane's rotation (Fig. 5); for d = 3 the rotation by φ about ``axis``,

        R = I + sin φ [u]× + (1 − cos φ) [u]×²,   u = axis / |axis|   (Rodrigues)

    so that R = [[R₂(φ), 0], [0, 1]] about z.
    """
    if dim == 2:
        return planar_rotation(phi_rad)
    u = np.asarray(axis, dtype=float)
    u = u / np.linalg.norm(u)
    cross = np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])
    return np.eye(3) + math.sin(phi_rad) * cross + (1.0 - math.cos(phi_rad)) * (cross @ cross)


def min_sym_eig(a: np.ndarray) -> float:
    """The smallest eigenvalue of (A + Aᵀ)/2."""
    a = np.asarray(a, dtype=float)
    return float(np.linalg.eigvalsh(0.5 * (a + a.T))[0])


def inverse_and_det(a: np.ndarray) -> tuple[np.ndarray, float]:
    """A⁻¹ and det A of a 3×3 matrix by the adjugate (in floats: ~10× faster than np.linalg on this size);
    ZeroDivisionError if singular."""
    (p, q, r), (s, t, u), (v, w, x) = a.tolist()
    c0, c1, c2 = t * x - u * w, u * v - s * x, s * w - t * v  # cofactors of the first row
    det = p * c0 + q * c1 + r * c2
    inv = np.array(
        [
            [c0, r * w - q * x, q * u - r * t],
            [c1, p * x - r * v, r * s - p * u],
            [c2, q * v - p * w, p * t - q * s],
        ]
    )
    return inv / det, det
