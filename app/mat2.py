"""2-D algebra on plain floats: the task space of the paper's planar arms is R² (l = 2).

On the 1 ms loop a numpy call on a 2-vector costs ~0.5 µs and ``np.linalg`` ~3-11 µs,
while a float multiply costs ~30 ns; so task-space quantities are ``Vec2`` tuples and
2×2 matrices row-major ``Mat2`` tuples ``(a, b, c, d)`` = [[a, b], [c, d]].
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

Vec2 = tuple[float, float]
Mat2 = tuple[float, float, float, float]

ZERO2: Vec2 = (0.0, 0.0)
ZERO22: Mat2 = (0.0, 0.0, 0.0, 0.0)


def rotation(phi_rad: float) -> np.ndarray:
    """R(φ) = [[cos φ, −sin φ], [sin φ, cos φ]] (Fig. 5)."""
    c, s = math.cos(phi_rad), math.sin(phi_rad)
    return np.array([[c, -s], [s, c]])


def flat(a: np.ndarray) -> Mat2:
    """A 2×2 numpy matrix as a row-major float tuple."""
    return tuple(float(v) for v in np.asarray(a, dtype=float).reshape(4))  # type: ignore[return-value]


def madd(m: Mat2, n: Mat2) -> Mat2:
    return (m[0] + n[0], m[1] + n[1], m[2] + n[2], m[3] + n[3])


def inv(m: Mat2) -> Mat2:
    """Inverse by the adjugate; ZeroDivisionError if singular."""
    det = m[0] * m[3] - m[1] * m[2]
    return (m[3] / det, -m[1] / det, -m[2] / det, m[0] / det)


def diag(m: Mat2) -> Vec2:
    return (m[0], m[3])


def frozen(a) -> np.ndarray:
    """A read-only float copy, fit for a frozen dataclass field."""
    out = np.array(a, dtype=float)
    out.setflags(write=False)
    return out


class FrozenArrays:
    """Mixin for a frozen dataclass: every numpy array field becomes a read-only float copy
    (``frozen``) at construction, so nothing derived from it can go stale. A subclass with its own
    ``__post_init__`` calls ``super().__post_init__()`` first."""

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name) if f.init else None  # (derived fields are set later)
            if isinstance(value, np.ndarray) and value.flags.writeable:
                object.__setattr__(self, f.name, frozen(value))
