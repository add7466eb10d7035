"""The panel's text read-outs: eq. 14 per axis, the static displacement, the run status; under
``[law] kind`` apf or cbf, what that law guarantees instead (``run/law_guarantee.py``)."""

from __future__ import annotations

import numpy as np

from ...physics.impedance import adaptive_impedance
from ...physics.task_law import effective_inertia
from ...run.analysis import axis_readout, no_static_position, readout, static_displacement
from ...run.law_guarantee import guarantee
from ...scenario.params import ControlParams
from ..live.pacing import RTF_WINDOW

__all__ = ["analysis_markdown", "status_markdown"]


def analysis_markdown(
    params: ControlParams,
    dt: float,
    depth: float,
    obj_from_xd: np.ndarray,
    x_r: np.ndarray | None = None,
    held_inside: bool = True,
) -> str:
    """Totals M, B, K, ζ, ω_n per axis (eq. 14, at ``depth`` in adaptive mode), warnings, the static dX
    for the object held where it is (only while it is inside the sphere: outside there is none);
    with the exact eq. 8, the effective inertia M_e + M_o Q at the object's X_r = X_o − X.
    Under apf or cbf: that law's guarantee, and ζ, ω_n of the end-point impedance M_e, B_e, K_e alone."""
    if params.law.kind != "vbic":
        return _other_law(params, obj_from_xd, x_r)
    info = readout(params, dt, depth)
    rows = ["| axis | M kg | B N s/m | K N/m | ζ | ω_n rad/s |", "|---|---|---|---|---|---|"]
    for name, a in (("x", info.x), ("y", info.y)):
        rows.append(f"| {name} | {a.M:.3g} | {a.B:.3g} | {a.K:.3g} | {a.zeta:.3g} | {a.omega_n:.3g} |")
    if (undefined := no_static_position(params)) is not None:  # K_e = 0, the slider's minimum
        rows.append(f"\nStatic dX for the object held here: undefined ({undefined})")
    elif held_inside:
        static = static_displacement(params, obj_from_xd)
        rows.append(f"\nStatic dX for the object held here: ({1e3 * static[0]:+.1f}, {1e3 * static[1]:+.1f}) mm")
    else:
        rows.append("\nStatic dX for the object held here: none (the object is outside the sphere)")
    rows += _readings(params, depth, x_r)
    rows += [f"\n⚠ {w}" for w in info.warnings]
    rows.append(f"\n{guarantee(params)}")
    return "\n".join(rows)


def _other_law(params: ControlParams, obj_from_xd: np.ndarray, x_r: np.ndarray | None) -> str:
    """The apf or cbf read-out: its guarantee here, and the end-point impedance's own ζ, ω_n (eq. 2)."""
    rows = [guarantee(params, obj_from_xd, x_r), "", "End-point impedance alone (eq. 2; no eq. 14 sums):"]
    rows += ["| axis | M_e kg | B_e N s/m | K_e N/m | ζ | ω_n rad/s |", "|---|---|---|---|---|---|"]
    ep = params.endpoint
    for i, name in enumerate("xyz"[: params.dim]):
        a = axis_readout(float(ep.M[i, i]), float(ep.B[i, i]), float(ep.K[i, i]))
        rows.append(f"| {name} | {a.M:.3g} | {a.B:.3g} | {a.K:.3g} | {a.zeta:.3g} | {a.omega_n:.3g} |")
    return "\n".join(rows)


def _readings(params: ControlParams, depth: float, x_r: np.ndarray | None) -> list[str]:
    """The non-default readings of eqs. 8 and 10, and what they do to the loop here."""
    rows = []
    if params.virtual.kinematics == "exact" and x_r is not None and 0.0 < float(np.hypot(*x_r)) < params.virtual.r:
        m_o = adaptive_impedance(depth, params)[0] if params.virtual.adaptive is not None else None
        eff = np.array(effective_inertia(params, (float(x_r[0]), float(x_r[1])), m_o)).reshape(2, 2)
        ratio = np.linalg.det(eff) / np.linalg.det(params.endpoint.M)
        rows.append(
            f"\nEq. 8 exact: effective inertia M_e + M_o Q here = [[{eff[0, 0]:.3g}, {eff[0, 1]:.3g}], "
            f"[{eff[1, 0]:.3g}, {eff[1, 1]:.3g}]] kg (det / det M_e = {ratio:.2f}; refused below 0.02)"
        )
    elif params.virtual.kinematics == "exact":
        rows.append("\nEq. 8 exact: the effective inertia M_e + M_o Q is shown while the object is inside")
    if params.virtual.injection == "literal":
        rows.append(
            "\nEq. 10 literal (tau_o = J^T F_o): the end-point obeys M_e Xddot + ... = M_e M_x^-1 F_o, not eq. 9"
        )
    return rows


def status_markdown(
    t: float,
    playing: bool,
    speed: float,
    rtf: float,
    inside: bool,
    error: str | None,
    near_singular: bool = False,
    server_notice: str | None = None,
    engaged: bool | None = None,
    law: str = "vbic",
) -> str:
    """The status line; ``engaged`` False with ``inside``: the LED is inside a sphere whose virtual
    impedance is zero (drawn blue, no spring), None: as ``inside``; ``law``: ``[law] kind``."""
    state = f"playing at {speed:.1f}x" if playing else "paused"
    clock = f"{t:6.2f}" if playing else f"{t:.3f}"  # to the ms when paused (a single step is 1-3 ms)
    reading = f"{rtf:.2f}" if rtf > 0.0 else f"– (first reading after {RTF_WINDOW:.0f} s)"  # (0: none yet)
    lines = [
        f"t = {clock} s · {state} · RTF {reading}",
        _where(inside, inside if engaged is None else engaged) if law == "vbic" else _where_other(law, inside),
    ]
    if near_singular:
        lines.append("⚠ near a singular posture: damped inverse in use, eq. 9 only approximate")
    if error:
        lines.append(f"**Paused:** {error}")
    if server_notice:
        lines.append(f"⚠ {server_notice}")
    return "  \n".join(lines)


def _where_other(law: str, inside: bool) -> str:
    if law == "apf":
        return "object **within rho0**: the potential pushes" if inside else "object beyond rho0: no potential force"
    return "barrier **active**: the filter changes Xddot" if inside else "barrier inactive: the impedance as it is"


def _where(inside: bool, engaged: bool) -> str:
    if not inside:
        return "object outside the sphere"
    if engaged:
        return "object **inside** the sphere"
    return "object inside the sphere · virtual impedance zero (M_o = B_o = K_o = 0): no F_o"
