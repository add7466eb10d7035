"""The panel's text read-outs: eq. 14 per axis, the static displacement, the run status."""

from __future__ import annotations

import numpy as np

from ..run.analysis import readout, static_displacement
from ..scenario.params import ControlParams


def analysis_markdown(params: ControlParams, dt: float, depth: float, obj_from_xd: np.ndarray) -> str:
    """Totals M, B, K, ζ, ω_n per axis (eq. 14, at ``depth`` in adaptive mode), static dX, warnings."""
    info = readout(params, dt, depth)
    rows = ["| axis | M kg | B N s/m | K N/m | ζ | ω_n rad/s |", "|---|---|---|---|---|---|"]
    for name, a in (("x", info.x), ("y", info.y)):
        rows.append(f"| {name} | {a.M:.3g} | {a.B:.3g} | {a.K:.3g} | {a.zeta:.3g} | {a.omega_n:.3g} |")
    static = static_displacement(params, obj_from_xd)
    rows.append(f"\nStatic dX for the object held here: ({1e3 * static[0]:+.1f}, {1e3 * static[1]:+.1f}) mm")
    rows += [f"\n⚠ {w}" for w in info.warnings]
    return "\n".join(rows)


def status_markdown(
    t: float,
    playing: bool,
    speed: float,
    rtf: float,
    inside: bool,
    error: str | None,
    near_singular: bool = False,
    server_notice: str | None = None,
) -> str:
    state = f"playing at {speed:.1f}x" if playing else "paused"
    lines = [
        f"t = {t:6.2f} s · {state} · RTF {rtf:.2f}",
        "object **inside** the sphere" if inside else "object outside the sphere",
    ]
    if near_singular:
        lines.append("⚠ near a singular posture: damped inverse in use, eq. 9 only approximate")
    if error:
        lines.append(f"**Paused:** {error}")
    if server_notice:
        lines.append(f"⚠ {server_notice}")
    return "  \n".join(lines)
