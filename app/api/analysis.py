"""``analysis()``: eq. 14's read-outs of one sweep case, without simulating it."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..mat2 import FrozenArrays
from .presets import Preset, load

__all__ = ["Analysis", "analysis"]


@dataclass(frozen=True)
class Analysis(FrozenArrays):
    """Eq. 14 for one case, per axis (arrays indexed x, y[, z]; the diagonal of each matrix).

    Inside the sphere, with ``a`` constant, the end-point obeys ``M dẌ + B dẊ + K dX = F̃`` with the totals
    ``M = M_e + M_o`` (kg), ``B = B_e + B_o`` (N s/m), ``K = K_e + K_o`` (N/m), so per axis
    ``omega_n = √(K/M)`` (rad/s) and ``zeta = B / (2√(KM))`` (nan where K·M ≤ 0).

    static_displacement (m, per axis): where the end-point comes to rest, dX = X − X_d, for a fixed
    object (``motion = "step"``) at X_d + d: the balance ``K_e dX = K_o dX_o`` (eq. 9 at rest), along a
    principal axis ``dX = K_o (d − r sgn d) / (K_e + K_o)``; zeros when the object is outside the
    sphere; None for a moving object, and with K_e = 0 (no spring to X_d: no static position, a
    warning says so). overshoot (per axis, a fraction of the static displacement):
    ``exp(−π ζ / √(1 − ζ²))`` for ζ < 1, else 0 (the step response of M ẍ + B ẋ + K x = K x_ss from
    rest). warnings: what makes the loop unstable or the step too coarse (a total ≤ 0, ω_n·dt > 0.2).

    Under ``[law] kind = "apf"`` or ``"cbf"`` there is no virtual impedance: the totals are M_e, B_e,
    K_e alone, overshoot is nan (no linear loop to read it from), static_displacement is the
    potential's balance ``K_e dX = F`` (apf) or the rest point on the barrier ``|dX − d| = r_min``
    (cbf; None unless M_e⁻¹ K_e is a multiple of I). guarantee: what the case's law guarantees
    (the app's read-out line).
    """

    label: str
    axes: str
    M: np.ndarray
    B: np.ndarray
    K: np.ndarray
    omega_n: np.ndarray
    zeta: np.ndarray
    static_displacement: np.ndarray | None
    overshoot: np.ndarray
    warnings: tuple[str, ...] = ()
    guarantee: str = ""

    def __repr__(self) -> str:
        show = lambda a: "[" + ", ".join(f"{v:.4g}" for v in a) + "]"
        static = "None" if self.static_displacement is None else show(self.static_displacement)
        return (
            f"Analysis({self.label!r}: M={show(self.M)} kg, B={show(self.B)} N s/m, K={show(self.K)} N/m, "
            f"omega_n={show(self.omega_n)} rad/s, zeta={show(self.zeta)}, static_displacement={static} m, "
            f"overshoot={show(self.overshoot)})"
        )


def analysis(
    preset: str | os.PathLike | Preset, case: str | int = 0, *, set: Mapping[str, Any] | None = None
) -> Analysis:
    """Eq. 14's read-outs of one case of a preset (a name, a ``.toml`` path or a ``Preset``): the totals
    M, B, K, omega_n, zeta per axis, the static displacement for a fixed object, the overshoot.

    case: a sweep label or number (default the first); set: overrides as in ``load``. An adaptive
    impedance (eqs. 21-23) is read at the depth of the static equilibrium (at the sphere's surface when
    there is none), a rotated one (Fig. 5) by the diagonal of R(φ)·(M_o, B_o, K_o).
    """
    from ..run import analysis as eq14
    from ..run.law_guarantee import guarantee
    from ..scenario.cases import case_index

    file = load(preset, set).file
    chosen = file.cases[case_index(file, case)]
    params = chosen.params
    static = None
    depth = 0.0
    relative = None
    if chosen.obj.motion == "step":
        relative = np.asarray(chosen.obj.position, dtype=float) - params.endpoint.x_desired_offset
        static = _static(params, relative, eq14)
        distance = float(np.linalg.norm(relative - static)) if static is not None else 0.0
        depth = max(params.virtual.r - distance, 0.0) if distance > 0.0 else 0.0
    readout = eq14.readout(params, chosen.dt, depth)
    undefined = eq14.no_static_position(params)
    warnings = readout.warnings + ((f"no static position: {undefined}",) if undefined else ())
    axes = readout.axes
    if params.law.kind != "vbic":  # no virtual impedance: the end-point's own M_e, B_e, K_e
        ep = params.endpoint
        axes = [eq14.axis_readout(float(ep.M[i, i]), float(ep.B[i, i]), float(ep.K[i, i])) for i in range(params.dim)]
    field = lambda name: np.array([getattr(axis, name) for axis in axes], dtype=float)
    zeta = field("zeta")
    return Analysis(
        chosen.label,
        "xyz"[: len(axes)],
        field("M"),
        field("B"),
        field("K"),
        field("omega_n"),
        zeta,
        static,
        np.array([_overshoot(z) if params.law.kind == "vbic" else math.nan for z in zeta]),
        warnings if params.law.kind == "vbic" else (),
        guarantee(params, relative),
    )


def _static(params, relative: np.ndarray, eq14) -> np.ndarray | None:
    """dX at rest for a fixed object at X_d + ``relative`` under the case's law (class docstring)."""
    from ..run.law_guarantee import apf_static_balance

    law = params.law
    if law.kind == "vbic":  # (none with K_e = 0: no spring to X_d, the warnings say so)
        return None if eq14.no_static_position(params) else eq14.static_displacement(params, relative)
    if law.kind == "apf":
        return apf_static_balance(params, relative)
    distance = float(np.linalg.norm(relative))
    if distance >= law.r_min:
        return np.zeros(len(relative))
    ratio = np.linalg.solve(params.endpoint.M, params.endpoint.K)
    if distance == 0.0 or not np.allclose(ratio, ratio[0, 0] * np.eye(len(ratio))):
        return None
    return relative * (1.0 - law.r_min / distance) + 0.0  # on the barrier, on the line from the object to X_d


def _overshoot(zeta: float) -> float:
    if not math.isfinite(zeta) or zeta <= 0.0:  # no settling: no overshoot to speak of
        return math.nan
    if zeta >= 1.0:
        return 0.0
    return math.exp(-math.pi * zeta / math.sqrt(1.0 - zeta * zeta))
