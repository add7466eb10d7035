"""Analytic read-outs of the closed loop, eq. 14 (a constant).

Inside the sphere the end-point obeys  M dẌ + B dẊ + K dX = F̃  with the sums
M = M_e + M_o, B = B_e + B_o, K = K_e + K_o. Per axis (diagonal terms):
ω_n = √(K/M), ζ = B / (2√(KM)). A fixed object at distance d < r from X_d
along an axis gives the static balance K_e dX = K_o (d − dX − r), i.e.
dX = K_o (d − r) / (K_e + K_o).
"""

from __future__ import annotations

import math
from enum import Enum
from typing import NamedTuple

import numpy as np

from ..exceptions import ParameterError
from ..physics.impedance import adaptive_impedance
from ..physics.task_law_nd import adaptive_impedance_nd
from ..scenario.params import ControlParams


class AxisReadout(NamedTuple):
    """Eq. 14 for one axis: totals M (kg), B (N s/m), K (N/m); ω_n (rad/s), ζ (nan if K·M ≤ 0)."""

    M: float
    B: float
    K: float
    omega_n: float
    zeta: float


class Cause(Enum):
    """Why a closed loop goes wrong: eq. 14's totals, the integrator, or what a run itself met."""

    UNSTABLE = "unstable inside the sphere"  # M_e + M_o or B_e + B_o <= 0 on an axis
    NO_SPRING = "no restoring spring inside the sphere"  # K_e + K_o <= 0 on an axis
    COARSE_STEP = "the 1-step integrator is too coarse"  # omega_n * dt > 0.2
    SINGULAR_INERTIA = "singular effective inertia"  # M_e + M_o Q not invertible (exact eq. 8)
    RUNAWAY = "joint speed runaway"  # no eq. 14 reason: a singular posture, most likely
    NON_FINITE = "non-finite state"  # a number beyond double precision


class Concern(NamedTuple):
    """One structured reason: its ``cause``, the axis ('x', 'y', or '' when not per axis), the
    offending value (a total in SI units, or omega_n*dt), and the line a user reads."""

    cause: Cause
    text: str
    axis: str = ""
    value: float = math.nan

    def __str__(self) -> str:
        return self.text


class Readout(NamedTuple):
    """Every axis inside the sphere, with the concerns a user should see (``warnings``: their text);
    ``z`` for a 3-D task (d = 3), else None."""

    x: AxisReadout
    y: AxisReadout
    concerns: tuple[Concern, ...]
    z: AxisReadout | None = None

    @property
    def axes(self) -> tuple[AxisReadout, ...]:
        return (self.x, self.y) if self.z is None else (self.x, self.y, self.z)

    @property
    def warnings(self) -> tuple[str, ...]:
        return tuple(c.text for c in self.concerns)


def totals(params: ControlParams, depth: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M_e + M_o, B_e + B_o, K_e + K_o (d×d) inside the sphere; ``depth`` = |dX_o| for adaptive mode."""
    endpoint = params.endpoint
    d = params.dim
    if params.virtual.adaptive is not None:
        m_o, b_o, k_o = adaptive_impedance(depth, params) if d == 2 else adaptive_impedance_nd(depth, params)
    else:
        m_o, b_o, k_o = params.mo_rot, params.bo_rot, params.ko_rot
    as_matrix = lambda m: np.array(m, dtype=float).reshape(d, d)
    return endpoint.M + as_matrix(m_o), endpoint.B + as_matrix(b_o), endpoint.K + as_matrix(k_o)


def axis_readout(m: float, b: float, k: float) -> AxisReadout:
    if m > 0 and k > 0:
        return AxisReadout(m, b, k, math.sqrt(k / m), b / (2.0 * math.sqrt(k * m)))
    return AxisReadout(m, b, k, math.nan, math.nan)


def readout(params: ControlParams, dt: float, depth: float = 0.0) -> Readout:
    """Eq. 14 per axis, and warnings: a total ≤ 0 (unstable or no spring) or ω_n·dt too large."""
    m, b, k = totals(params, depth)
    axes = [axis_readout(float(m[i, i]), float(b[i, i]), float(k[i, i])) for i in range(params.dim)]
    concerns = []
    for name, axis in zip("xyz", axes):
        for label, value in (("M", axis.M), ("B", axis.B), ("K", axis.K)):
            if not math.isfinite(value):
                text = f"{label}_e + {label}_o = {value} on {name}: not a finite number"
                concerns.append(Concern(Cause.NON_FINITE, text, name, value))
            elif value <= 0.0:
                cause = Cause.NO_SPRING if label == "K" else Cause.UNSTABLE
                text = f"{label}_e + {label}_o = {value:.3g} <= 0 on {name}: {cause.value}"
                concerns.append(Concern(cause, text, name, value))
        if math.isfinite(axis.omega_n) and axis.omega_n * dt > 0.2:
            wn_dt = axis.omega_n * dt
            concerns.append(
                Concern(
                    Cause.COARSE_STEP, f"omega_n*dt = {wn_dt:.2f} on {name}: {Cause.COARSE_STEP.value}", name, wn_dt
                )
            )
    endpoint_wn = math.sqrt(max(float(np.max(np.diag(params.endpoint.K) / np.diag(params.endpoint.M))), 0.0))
    if endpoint_wn * dt > 0.2:
        wn_dt = endpoint_wn * dt
        concerns.append(
            Concern(Cause.COARSE_STEP, f"endpoint omega_n*dt = {wn_dt:.2f}: {Cause.COARSE_STEP.value}", "", wn_dt)
        )
    return Readout(axes[0], axes[1], tuple(concerns), axes[2] if len(axes) > 2 else None)


def static_displacement_axis(k_e: float, k_o: float, d: float, r: float) -> float:
    """dX for a fixed object at signed distance d (|d| < r) from X_d along one principal axis."""
    return k_o * (d - math.copysign(r, d)) / (k_e + k_o)


def no_static_position(params: ControlParams) -> str | None:
    """Why eq. 9 at rest, K_e dX = R(φ) K_o dX_o, fixes no dX; None when it does (K_e invertible).

    With K_e singular (the slider's minimum, K_e = 0) no spring pulls the end-point back to X_d: a
    fixed object pushes it until the sphere's surface reaches the object (dX_o = 0, no force), and
    every such place, as every place with the object outside, is a rest. The law itself is fine."""
    k_e = np.asarray(params.endpoint.K, dtype=float)
    sizes = np.linalg.svd(k_e, compute_uv=False)
    if np.all(np.isfinite(sizes)) and sizes.min() > 1e-9 * max(float(sizes.max()), 1.0):
        return None
    names = "xyz"[: len(k_e)]
    zero = [names[i] for i in range(len(k_e)) if np.all(np.abs(k_e[i]) <= 1e-9 * max(float(sizes.max()), 1.0))]
    which = f"K_e = 0 on {', '.join(zero)}" if zero else "K_e is singular"
    return f"{which}: no spring pulls the end-point back to X_d, it rests wherever the sphere lets go of the object"


def static_displacement(params: ControlParams, x_obj_rel: np.ndarray, iterations: int = 60) -> np.ndarray:
    """Equilibrium dX = X − X_d of eq. 9 for a fixed object at X_d + ``x_obj_rel`` (any direction, any φ).

    Solves K_e dX = R(φ) K_o dX_o(dX) by damped fixed-point iteration; dX_o = X_r − r a.
    Returns zeros when the object does not reach the sphere at X_d. ParameterError (on ``endpoint.K``)
    when there is no static position (``no_static_position``: K_e singular).
    """
    if (undefined := no_static_position(params)) is not None:
        raise ParameterError("endpoint.K", f"no static position: {undefined}")
    k_e = params.endpoint.K
    k_e_inv = np.linalg.inv(k_e)
    dx = np.zeros(params.dim)
    for _ in range(iterations):
        x_r = x_obj_rel - dx
        dist = float(np.linalg.norm(x_r))
        if dist >= params.virtual.r or dist == 0.0:
            f = np.zeros(params.dim)
        else:
            depth = params.virtual.r - dist
            k_o = totals(params, depth)[2] - k_e
            f = k_o @ (x_r * (1.0 - params.virtual.r / dist))
        new = 0.5 * dx + 0.5 * (k_e_inv @ f)
        if np.max(np.abs(new - dx)) < 1e-13:  # converged (the panel's read-out runs this per tab)
            return new
        dx = new
    return dx


def step_response(t: np.ndarray, axis: AxisReadout, final: float) -> np.ndarray:
    """Analytic response of M ẍ + B ẋ + K x = K·final, x(0) = ẋ(0) = 0 (the overlay for Figs. 5, 9)."""
    wn, z = axis.omega_n, axis.zeta
    if not math.isfinite(wn):
        return np.full_like(t, np.nan)
    if z < 1.0 - 1e-9:
        wd = wn * math.sqrt(1.0 - z * z)
        return final * (1.0 - np.exp(-z * wn * t) * (np.cos(wd * t) + z * wn / wd * np.sin(wd * t)))
    if z <= 1.0 + 1e-9:
        return final * (1.0 - np.exp(-wn * t) * (1.0 + wn * t))
    s1, s2 = -wn * (z - math.sqrt(z * z - 1.0)), -wn * (z + math.sqrt(z * z - 1.0))
    return final * (1.0 + (s2 * np.exp(s1 * t) - s1 * np.exp(s2 * t)) / (s1 - s2))


def predicted_step(params: ControlParams, x_obj_rel: np.ndarray, t: np.ndarray) -> tuple[int, np.ndarray] | None:
    """Eq. 14's step response for an object fixed at X_d + ``x_obj_rel`` from t = 0, when it applies.

    It applies (a stays constant) for the constant, unrotated, diagonal impedance and an object on a
    principal axis inside the sphere, under the paper's law (``[law] kind = "vbic"``): then along that
    axis i, M x'' + B x' + K x = K_o (d − r sgn d).
    Returns (i, dX_i(t)) or None.
    """
    virtual = params.virtual
    diagonal = all(
        np.allclose(m, np.diag(np.diag(m)))
        for m in (params.endpoint.M, params.endpoint.B, params.endpoint.K, virtual.M, virtual.B, virtual.K)
    )
    d = len(x_obj_rel)
    on_axis = [i for i in range(d) if x_obj_rel[i] != 0.0 and np.count_nonzero(x_obj_rel) == 1]
    if params.law.kind != "vbic":  # eq. 14 is the paper's loop
        return None
    if virtual.adaptive is not None or virtual.phi_deg != 0.0 or not diagonal or not on_axis:
        return None
    i, d = on_axis[0], float(x_obj_rel[on_axis[0]])
    if abs(d) >= virtual.r:
        return None
    m, b, k = totals(params)
    if float(k[i, i]) == 0.0:  # K_e + K_o = 0: nothing pulls it anywhere, no step to predict
        return None
    final = static_displacement_axis(float(params.endpoint.K[i, i]), float(virtual.K[i, i]), d, virtual.r)
    return i, step_response(t, axis_readout(float(m[i, i]), float(b[i, i]), float(k[i, i])), final)
