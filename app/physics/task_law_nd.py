"""Eqs. 6-9 (and 21-23) for a task of any dimension d, in numpy: the 3-D law of a spatial arm.

The same law as ``task_law`` (the planar fast path, in scalars), for X ∈ R^d. With ``a``
constant over a step (docs/design.md §2), X_r = X_o − X, a = X_r / |X_r|, dX_o = X_r − r a:

    inside (|X_r| < r):  (M_e + M_o) Ẍ = M_e Ẍ_d + M_o Ẍ_o + F_ext − B_e dẊ − K_e dX
                                         + B_o (Ẋ_o − Ẋ) + K_o dX_o
                         F_o = M_o (Ẍ_o − Ẍ) + B_o (Ẋ_o − Ẋ) + K_o dX_o
    outside:             M_e Ẍ = M_e Ẍ_d + F_ext − B_e dẊ − K_e dX,   F_o = 0

with X_d at rest, M_o, B_o, K_o each multiplied by R(φ) (about ``[virtual] axis`` in 3-D), or
eqs. 21-23 in adaptive mode. Vectors are tuples of d floats, matrices (d, d) arrays. The lean
path is the default reading (constant a, eq. 9 injection, an object camera); a relative camera
(``RelativeState``: X_r, Ẋ_r, Ẍ_r measured) takes ``general_acceleration_nd``, as the planar path
takes ``general_acceleration``. Equal to ``task_law`` for d = 2 (``tests/test_task_law_nd.py``).
"""

from __future__ import annotations

import math

import numpy as np

from ..mat2 import frozen
from ..scenario.objects import ObjectState
from ..scenario.params import ControlParams
from ..scenario.sensor import RelativeState
from .impedance import VirtualContact
from .task_law import TaskAcceleration

_ZEROS: dict[int, np.ndarray] = {}  # the (read-only) zero impedance outside the sphere, per d


def square(params: ControlParams, name: str) -> np.ndarray:
    """A cached task-space matrix of ``params`` as a (d, d) array (d = 2 caches it as a ``Mat2`` tuple)."""
    value = getattr(params, name)
    return value if params.dim != 2 else np.array(value, dtype=float).reshape(2, 2)


def virtual_contact_nd(x_ee, x_obj, params: ControlParams) -> VirtualContact:
    """Eqs. 6-7 (and 21-23 in adaptive mode) for the end-point X and the object X_o (d floats each)."""
    r, d = params.virtual.r, params.dim
    x_r = np.subtract(x_obj, x_ee)
    dist = math.sqrt(float(np.dot(x_r, x_r)))
    if dist >= r:
        zero = _ZEROS.get(d) if d in _ZEROS else _ZEROS.setdefault(d, frozen(np.zeros((d, d))))
        return VirtualContact(False, tuple(x_r.tolist()), 0.0, zero, zero, zero)
    scale = 1.0 - r / dist if dist > 0.0 else 0.0  # a = 0 at the centre (eq. 7): dX_o = X_r = 0
    dx_o = tuple((x_r * scale).tolist())
    if params.virtual.adaptive is None:
        m, b, k = square(params, "mo_rot"), square(params, "bo_rot"), square(params, "ko_rot")
        return VirtualContact(True, dx_o, r - dist, m, b, k)
    return VirtualContact(True, dx_o, r - dist, *adaptive_impedance_nd(r - dist, params))


def adaptive_impedance_nd(depth: float, params: ControlParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eqs. 21-23 per eigen-direction i (M̃_o = |dX_o|/r M_max, B̃_o = 2ω_nζ(M̃_e + M̃_o) − B̃_e,
    K̃_o = ω_n²(M̃_e + M̃_o) − K̃_e), back to the world as R(φ) Tᵀ diag(·) T (T = I: the diagonals)."""
    gains, r = params.virtual.adaptive, params.virtual.r
    rot = square(params, "rot")
    t = None if params.eigvecs is None else np.array(params.eigvecs, dtype=float).reshape(params.dim, params.dim)
    tilde = np.diag if t is None else (lambda m: np.diag(t @ m @ t.T))
    m_e, b_e, k_e = tilde(params.endpoint.M), tilde(params.endpoint.B), tilde(params.endpoint.K)
    m_o = depth / r * gains.m_max
    b_o = 2.0 * gains.omega_n * gains.zeta * (m_e + m_o) - b_e
    k_o = gains.omega_n**2 * (m_e + m_o) - k_e
    back = (lambda v: rot * v) if t is None else (lambda v: rot @ t.T @ np.diag(v) @ t)  # rot * v = R diag(v)
    return back(m_o), back(b_o), back(k_o)


def task_acceleration_nd(x, xdot, x_desired, obj: ObjectState, params: ControlParams, f_ext=None) -> TaskAcceleration:
    """Ẍ and F_o from eqs. 8-9 for the end-point state (X, Ẋ), X_d and the measured object (module doc)."""
    if obj.__class__ is RelativeState:
        return general_acceleration_nd(x, xdot, x_desired, obj, params, f_ext)
    x, xdot = np.array(x, dtype=float), np.array(xdot, dtype=float)
    rest = np.dot(square(params, "be"), -xdot) - np.dot(square(params, "ke"), x - x_desired)
    if f_ext is not None and any(f_ext):
        rest += f_ext  # R = F_ext − B_e dẊ − K_e dX
    contact = virtual_contact_nd(x, obj.position, params)
    if not contact.inside:
        return TaskAcceleration(tuple(np.dot(square(params, "me_inv"), rest).tolist()), (0.0,) * len(x), contact)
    m = contact.M
    # B_o dẊ_o + K_o dX_o, dẊ_o = Ẋ_o − Ẋ
    f_known = np.dot(contact.B, np.subtract(obj.velocity, xdot)) + np.dot(contact.K, contact.dx_o)
    oa = np.array(obj.acceleration, dtype=float)
    if params.virtual.adaptive is None:
        m_inv = square(params, "m_total_inv")
    else:
        m_inv = np.linalg.inv(square(params, "me") + m)
    xddot = np.dot(m_inv, rest + np.dot(m, oa) + f_known)
    f_virtual = np.dot(m, oa - xddot) + f_known  # F_o = M_o dẌ_o + B_o dẊ_o + K_o dX_o
    return TaskAcceleration(tuple(xddot.tolist()), tuple(f_virtual.tolist()), contact)


def exact_rates_nd(x_r, xdot_r, r: float) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 8 taken literally, any d (``eq8``): Q = I − (r/ρ) P, c = (r/ρ) (2 ȧ ρ̇ + a (ȧ · Ẋ_r)), with
    ρ = |X_r|, a = X_r / ρ, P = I − a aᵀ, ȧ = P Ẋ_r / ρ, ρ̇ = a · Ẋ_r; Q = I, c = 0 at ρ = 0."""
    x_r, v = np.asarray(x_r, dtype=float), np.asarray(xdot_r, dtype=float)
    d = len(x_r)
    rho = math.sqrt(float(x_r @ x_r))
    if rho == 0.0:
        return np.eye(d), np.zeros(d)
    a = x_r / rho
    p = np.eye(d) - np.outer(a, a)
    a_dot = p @ v / rho
    k = r / rho
    return np.eye(d) - k * p, k * (2.0 * a_dot * (a @ v) + a * (a_dot @ v))


def general_acceleration_nd(x, xdot, x_desired, obj, params: ControlParams, f_ext=None, inertia=None):
    """Eqs. 8-9 under any reading, any d: the readable form the compiled one (``law_kernel``) is held to.
    With dẊ_o = Q Ẋ_r, dẌ_o = Q Ẍ_r + c (Q = I, c = 0 for a constant a; ``exact_rates_nd`` for "exact")
    and R = F_ext − B_e dẊ − K_e dX:

        F_o = M_o (Q Ẍ_r + c) + B_o Q Ẋ_r + K_o dX_o
        A Ẍ = A M_e⁻¹ R + F_o,   A = M_e (eq. 9), or A = Λ for ``inertia`` = Λ (eq. 10 literal)

    Object camera (Ẍ_r = Ẍ_o − Ẍ): (A + M_o Q) Ẍ = A M_e⁻¹ R + M_o (Q Ẍ_o + c) + B_o Q Ẋ_r + K_o dX_o,
    refused (SingularInertiaError) where det(A + M_o Q) < SINGULAR_INERTIA · det(A) or its trace ≤ 0.
    Relative camera (``RelativeState``): X_r, Ẋ_r, Ẍ_r are measured, F_o is known, no loop.
    """
    from ..exceptions import SingularInertiaError
    from .task_law import SINGULAR_INERTIA

    x, xdot = np.array(x, dtype=float), np.array(xdot, dtype=float)
    d = len(x)
    relative = obj.__class__ is RelativeState
    if relative:
        x_r, xdot_r = np.array(obj.x_r, dtype=float), np.array(obj.xdot_r, dtype=float)
    else:
        x_r, xdot_r = np.subtract(obj.position, x), np.subtract(obj.velocity, xdot)
    contact = virtual_contact_nd(np.zeros(d), x_r, params)
    rest = -square(params, "be") @ xdot - square(params, "ke") @ (x - np.asarray(x_desired, dtype=float))
    if f_ext is not None:
        rest = rest + np.asarray(f_ext, dtype=float)
    free = square(params, "me_inv") @ rest  # M_e⁻¹ R: Ẍ without F_o
    if not contact.inside:
        return TaskAcceleration(tuple(free.tolist()), (0.0,) * d, contact)
    m, b, k = (np.asarray(a, dtype=float).reshape(d, d) for a in (contact.M, contact.B, contact.K))
    if params.virtual.kinematics == "exact":
        q, c = exact_rates_nd(x_r, xdot_r, params.virtual.r)
    else:
        q, c = np.eye(d), np.zeros(d)
    f_known = b @ q @ xdot_r + k @ np.asarray(contact.dx_o, dtype=float) + m @ c
    a_mat = square(params, "me") if inertia is None else np.asarray(inertia, dtype=float).reshape(d, d)
    mq = m @ q
    if relative:
        f_virtual = f_known + mq @ np.asarray(obj.xddot_r, dtype=float)
        xddot = free + np.linalg.solve(a_mat, f_virtual)
        return TaskAcceleration(tuple(xddot.tolist()), tuple(f_virtual.tolist()), contact)
    eff = a_mat + mq
    if not (np.linalg.det(eff) > SINGULAR_INERTIA * np.linalg.det(a_mat) and np.trace(eff) > 0.0):
        raise SingularInertiaError(f"virtual.kinematics = '{params.virtual.kinematics}': effective inertia is singular")
    oa = np.asarray(obj.acceleration, dtype=float)
    xddot = np.linalg.solve(eff, a_mat @ free + mq @ oa + f_known)
    f_virtual = mq @ (oa - xddot) + f_known
    return TaskAcceleration(tuple(xddot.tolist()), tuple(f_virtual.tolist()), contact)
