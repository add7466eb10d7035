"""Eqs. 6-9 with several objects: each object k inside the sphere has its own dX_o,k, and their
virtual forces join by ``[virtual] combine`` (docs/design.md §2).

With X_r,k = X_o,k − X, a_k = X_r,k / |X_r,k| and dX_o,k = X_r,k − r a_k (eqs. 6-7 per object),
every object inside the sphere pushes with eq. 8's

    F_o,k = M_o,k dẌ_o,k + B_o,k dẊ_o,k + K_o,k dX_o,k,     dẊ_o,k = Q_k Ẋ_r,k,  dẌ_o,k = Q_k Ẍ_r,k + c_k

(Q = I, c = 0 for a constant a; ``eq8.exact_rates`` for "exact"; M_o,k … from the object's own depth
in adaptive mode, eqs. 21-23). ``combine = "sum"``: F_o = Σ_k F_o,k (superposed virtual impedances),
and eq. 9's loop closes over every object at once, with A = M_e (or Λ for eq. 10 literal) and
R = F_ext − B_e dẊ − K_e dX:

    (A + Σ_k M_o,k Q_k) Ẍ = A M_e⁻¹ R + Σ_k [M_o,k (Q_k Ẍ_o,k + c_k) + B_o,k Q_k Ẋ_r,k + K_o,k dX_o,k]

(an object seen by a relative camera has Ẍ_r,k measured: its F_o,k is known and joins the right side).
``combine = "nearest"``: only the object nearest the end-point counts, F_o = F_o,nearest, which is the
single-object law with that object. With at most one object inside, both are the single-object law
exactly (the same function is called).
"""

from __future__ import annotations

import math

import numpy as np

from ..exceptions import SingularInertiaError
from ..scenario.sensor import RelativeState, Seen
from .eq8 import exact_rates
from .impedance import VirtualContact
from .task_law import SINGULAR_INERTIA, TaskAcceleration, general_acceleration, task_acceleration
from .task_law_nd import square, task_acceleration_nd, virtual_contact_nd

__all__ = ["combined", "inside_flags", "relative_position"]


def relative_position(x, seen: Seen) -> tuple[float, ...]:
    """X_r = X_o − X as the controller sees it (a relative camera measures it directly), m."""
    if seen.__class__ is RelativeState:
        return tuple(seen.x_r)
    return tuple(p - c for p, c in zip(seen.position, x))


def inside_flags(x, seens, r: float) -> tuple[bool, ...]:
    """|X_r,k| < r for each seen object (eq. 6's sphere)."""
    return tuple(math.hypot(*relative_position(x, s)) < r for s in seens)


def _single(x, xdot, x_desired, obj: Seen, params, f_ext, inertia) -> TaskAcceleration:
    """The single-object law the controller (or X_v) uses for this reading."""
    if len(x) != 2:
        return task_acceleration_nd(x, xdot, x_desired, obj, params, f_ext)
    if inertia is None:
        return task_acceleration(x, xdot, x_desired, obj, params, f_ext)
    return general_acceleration(x, xdot, x_desired, obj, params, f_ext, inertia)


def combined(x, xdot, x_desired, seens, params, f_ext, inertia=None) -> TaskAcceleration:
    """Ẍ, F_o = the combined force and ``forces`` = (F_o,0, F_o,1, …) for the objects ``seens``
    (object 0 first). ``inertia``: Λ for eq. 10 literal, None for eq. 9 (module docstring)."""
    d = len(x)
    zero = (0.0,) * d
    dist = [math.hypot(*relative_position(x, s)) for s in seens]
    inside = [k for k, rho in enumerate(dist) if rho < params.virtual.r]
    if params.virtual.combine == "nearest" and inside:
        inside = [min(inside, key=lambda k: dist[k])]
    if len(inside) <= 1:
        k = inside[0] if inside else 0
        task = _single(x, xdot, x_desired, seens[k], params, f_ext, inertia)
        forces = tuple(tuple(task.f_virtual) if j == k else zero for j in range(len(seens)))
        return task._replace(forces=forces)
    return _sum(x, xdot, x_desired, seens, inside, params, f_ext, inertia)


def _sum(x, xdot, x_desired, seens, inside, params, f_ext, inertia) -> TaskAcceleration:
    """``combine = "sum"`` with two or more objects inside: the loop closed over all of them."""
    d = len(x)
    x, xdot = np.asarray(x, dtype=float), np.asarray(xdot, dtype=float)
    rest = -square(params, "be") @ xdot - square(params, "ke") @ (x - np.asarray(x_desired, dtype=float))
    if f_ext is not None:
        rest = rest + np.asarray(f_ext, dtype=float)
    a_mat = square(params, "me") if inertia is None else np.array(inertia, dtype=float).reshape(d, d)
    lhs = a_mat.copy()
    rhs = a_mat @ (square(params, "me_inv") @ rest)
    exact = params.virtual.kinematics == "exact"
    loop, known, total = [], {}, [np.zeros((d, d)) for _ in range(3)]
    for k in inside:
        seen = seens[k]
        relative = seen.__class__ is RelativeState
        x_r = np.asarray(relative_position(x, seen))
        xdot_r = np.asarray(seen.xdot_r) if relative else np.asarray(seen.velocity) - xdot
        contact = virtual_contact_nd(np.zeros(d), x_r, params)
        m, b, kk = (np.asarray(a, dtype=float).reshape(d, d) for a in (contact.M, contact.B, contact.K))
        for acc, mat in zip(total, (m, b, kk)):
            acc += mat
        q, c = np.eye(d), np.zeros(d)
        if exact:
            rates = exact_rates(tuple(x_r), tuple(xdot_r), params.virtual.r)
            q, c = np.array(rates.Q).reshape(2, 2), np.array(rates.c)
        mq = m @ q
        f_known = b @ (q @ xdot_r) + kk @ np.asarray(contact.dx_o) + m @ c
        if relative:
            known[k] = f_known + mq @ np.asarray(seen.xddot_r)
            rhs += known[k]
        else:
            oa = np.asarray(seen.acceleration, dtype=float)
            lhs += mq
            rhs += mq @ oa + f_known
            loop.append((k, mq, oa, f_known))
    det, det_a = float(np.linalg.det(lhs)), float(np.linalg.det(a_mat))
    if not (det > SINGULAR_INERTIA * det_a and np.trace(lhs) > 0.0):
        raise SingularInertiaError(
            f"{len(inside)} objects inside the sphere: the summed inertia A + Σ M_o,k Q_k is singular "
            f"(det {det:.3g} vs {det_a:.3g} without the objects)"
        )
    xddot = np.linalg.solve(lhs, rhs)
    forces = [np.zeros(d) for _ in seens]
    for k, f in known.items():
        forces[k] = f
    for k, mq, oa, f_known in loop:
        forces[k] = mq @ (oa - xddot) + f_known
    f_total = sum(forces, np.zeros(d))
    nearest = min(inside, key=lambda k: math.hypot(*relative_position(x, seens[k])))
    shape = (lambda a: tuple(a.ravel().tolist())) if d == 2 else (lambda a: a)
    x_r = np.asarray(relative_position(x, seens[nearest]))
    rho = float(np.linalg.norm(x_r))
    scale = 1.0 - params.virtual.r / rho if rho > 0.0 else 0.0
    contact = VirtualContact(True, tuple((x_r * scale).tolist()), params.virtual.r - rho, *map(shape, total))
    return TaskAcceleration(
        tuple(xddot.tolist()), tuple(f_total.tolist()), contact, tuple(tuple(f.tolist()) for f in forces)
    )
