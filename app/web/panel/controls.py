"""What the sliders mean: a flat dict of control values ↔ ``ControlParams``.

Pure functions, no viser. Sliders edit diagonals (x, y, and z for a 3-D task); off-diagonal
terms of a preset's full matrices and X_d are kept from the preset's parameters; a 3-D task
also has R(φ)'s axis (``axis``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...scenario import keys
from ...scenario.params import AdaptiveGains, ControlParams, EndpointImpedance, NullSpace, VirtualImpedance
from ...scenario.whole_arm import WholeArm

__all__ = [
    "ADAPTIVE_SLIDERS",
    "ENDPOINT_SLIDERS",
    "PAIRED",
    "Slider",
    "VIRTUAL_SLIDERS",
    "params_from_values",
    "values_from_params",
]


@dataclass(frozen=True)
class Slider:
    """One x/y(/z) slider set: key in the values dict, label with units, range, step."""

    key: str
    label: str
    lo: float
    hi: float
    step: float


ENDPOINT_SLIDERS = (
    Slider("me", "M_e (kg)", 0.1, 50.0, 0.1),
    Slider("be", "B_e (N s/m)", 0.0, 600.0, 1.0),
    Slider("ke", "K_e (N/m)", 0.0, 1500.0, 5.0),
)
VIRTUAL_SLIDERS = (
    Slider("mo", "M_o (kg)", -5.0, 20.0, 0.1),
    Slider("bo", "B_o (N s/m)", -200.0, 600.0, 1.0),
    Slider("ko", "K_o (N/m)", -500.0, 1500.0, 5.0),
)
ADAPTIVE_SLIDERS = (
    Slider("zeta", "zeta (-)", 0.0, 3.0, 0.05),
    Slider("omega_n", "omega_n (rad/s)", 0.5, 40.0, 0.5),
    Slider("m_max", "M_max (kg)", 0.0, 20.0, 0.1),
)
PAIRED = ENDPOINT_SLIDERS + VIRTUAL_SLIDERS + ADAPTIVE_SLIDERS


def values_from_params(params: ControlParams) -> dict:
    """Slider values showing ``params`` (diagonals as (x, y) or (x, y, z) tuples)."""
    ep, vt, ns = params.endpoint, params.virtual, params.nullspace
    pair = lambda m: tuple(float(v) for v in np.diag(m))
    values = {
        "me": pair(ep.M),
        "be": pair(ep.B),
        "ke": pair(ep.K),
        "mo": pair(vt.M),
        "bo": pair(vt.B),
        "ko": pair(vt.K),
        "r": vt.r,
        "phi_deg": vt.phi_deg,
        "adaptive": vt.adaptive is not None,
        "ns_enabled": ns.enabled,
        "dn": ns.damping,
        "kn": ns.stiffness,
        "kinematics": vt.kinematics,
        "injection": vt.injection,
        "axis": tuple(float(v) for v in vt.axis),
    }
    ones = np.ones(len(ep.M))
    gains = vt.adaptive or AdaptiveGains(ones, 10.0 * ones, 0.5 * ones)
    values.update(
        zeta=tuple(gains.zeta.tolist()), omega_n=tuple(gains.omega_n.tolist()), m_max=tuple(gains.m_max.tolist())
    )
    values["anisotropic"] = any(len(set(values[s.key])) > 1 for s in PAIRED)
    values["whole_arm"] = keys.gui_values(params.whole_arm)  # the Whole arm folder, from its declared keys
    values["law"] = keys.gui_values(params.law)  # the Law folder ([law])
    return values


def _with_diagonal(base: np.ndarray, diagonal: tuple[float, ...]) -> np.ndarray:
    out = np.array(base, dtype=float)
    out[np.diag_indices(len(out))] = diagonal
    return out


def params_from_values(values: dict, base: ControlParams) -> ControlParams:
    """``ControlParams`` from slider values; raises ParameterError for an unusable combination."""
    ep, vt = base.endpoint, base.virtual
    endpoint = EndpointImpedance(
        _with_diagonal(ep.M, values["me"]),
        _with_diagonal(ep.B, values["be"]),
        _with_diagonal(ep.K, values["ke"]),
        ep.x_desired_offset,
    )
    adaptive = None
    if values["adaptive"]:
        adaptive = AdaptiveGains(
            np.array(values["zeta"], float), np.array(values["omega_n"], float), np.array(values["m_max"], float)
        )
    virtual = VirtualImpedance(
        float(values["r"]),
        _with_diagonal(vt.M, values["mo"]),
        _with_diagonal(vt.B, values["bo"]),
        _with_diagonal(vt.K, values["ko"]),
        float(values["phi_deg"]),
        adaptive,
        str(values.get("kinematics", vt.kinematics)),
        str(values.get("injection", vt.injection)),
        np.array(values.get("axis", vt.axis), float),
        combine=vt.combine,  # (several objects: no control of its own)
    )
    ns = {"enabled": bool(values["ns_enabled"]), "damping": float(values["dn"]), "stiffness": float(values["kn"])}
    nullspace = NullSpace(**ns)
    law = keys.with_gui_values(base.law, values["law"]) if "law" in values else base.law
    return ControlParams(endpoint, virtual, nullspace, _whole_arm(values, base.whole_arm), law)


def _whole_arm(values: dict, base: WholeArm) -> WholeArm:
    """The Whole arm folder's values over ``base`` (its points kept)."""
    return keys.with_gui_values(base, values["whole_arm"]) if "whole_arm" in values else base
