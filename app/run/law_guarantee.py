"""What each ``[law] kind`` guarantees, for the Analysis read-out: one statement per law, with its numbers.

- ``"vbic"``: eq. 14, inside the sphere a second-order loop with ζ, ω_n per axis (``analysis.readout``).
- ``"apf"``: no rate, no bound on |X − X_o|; at rest the static balance K_e dX = F(X), with
  F = η (1/ρ − 1/ρ₀) ρ⁻³ (X − X_o) (``physics.apf``), solved here by Newton's method:

      G(dX) = K_e dX − F(dX) = 0,   ∂G/∂dX = K_e − (s I + s'(ρ) p pᵀ/ρ),
      p = dX − X_o,  s = η (ρ⁻⁴ − ρ⁻³/ρ₀),  s' = ds/dρ = η (−4 ρ⁻⁵ + 3 ρ⁻⁴/ρ₀)

  (positions from X_d); that point is a minimum of ½ dXᵀ K_e dX + U, where the arm rests.
- ``"cbf"``: h = |X − X_o|² − r_min² ≥ 0 for all t when h(0) ≥ 0 and ḣ(0) + α₁ h(0) ≥ 0
  (``physics.cbf``); h approaches 0 no faster than e^{−α₁ t}, e^{−α₂ t}.
"""

from __future__ import annotations

import math

import numpy as np

from ..scenario.params import ControlParams

__all__ = ["apf_static_balance", "guarantee"]


def apf_static_balance(params: ControlParams, x_obj_rel, iterations: int = 80) -> np.ndarray | None:
    """dX = X − X_d at rest under the potential field for an object fixed at X_d + ``x_obj_rel``
    (zeros when it is ρ₀ or more from X_d; None at X_d itself, where F has no direction)."""
    law = params.law
    obj = np.asarray(x_obj_rel, dtype=float)
    k_e = np.asarray(params.endpoint.K, dtype=float)
    dist = float(np.linalg.norm(obj))
    if dist >= law.rho0:
        return np.zeros(len(obj))
    if dist == 0.0:
        return None

    def residual(dx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        p = dx - obj
        rho = float(np.linalg.norm(p))
        if rho >= law.rho0:
            return k_e @ dx, k_e
        s = law.eta * (rho**-4 - rho**-3 / law.rho0)
        ds = law.eta * (-4.0 * rho**-5 + 3.0 * rho**-4 / law.rho0)
        return k_e @ dx - s * p, k_e - (s * np.eye(len(p)) + ds * np.outer(p, p) / rho)

    dx = np.zeros(len(obj))
    g, jac = residual(dx)
    for _ in range(iterations):
        step = np.linalg.solve(jac, -g)
        scale = 1.0
        while scale > 1e-6:  # backtrack: stay off the object, and make |G| smaller
            trial = dx + scale * step
            if np.linalg.norm(trial - obj) > 1e-9:
                g_trial, jac_trial = residual(trial)
                if np.linalg.norm(g_trial) < np.linalg.norm(g):
                    break
            scale *= 0.5
        else:
            break
        dx, g, jac = trial, g_trial, jac_trial
        if np.max(np.abs(scale * step)) < 1e-14:
            break
    return dx


def guarantee(params: ControlParams, obj_from_xd=None, x_r=None, xdot_r=None) -> str:
    """One line: what the chosen law guarantees, with its numbers here (the object at X_d +
    ``obj_from_xd``, X_r = X_o − X and Ẋ_r = Ẋ_o − Ẋ now, each optional)."""
    law = params.law
    if law.kind == "vbic":
        return "Guarantee (vbic, eq. 14): inside the sphere a 2nd-order loop with eq. 14's ζ, ω_n; no distance bound"
    if law.kind == "apf":
        line = (
            f"Guarantee (apf): only the static balance K_e dX = F (eta = {law.eta:g} N m^3, rho0 = {law.rho0:g} m); "
            "no rate, no distance bound"
        )
        if obj_from_xd is not None:
            balance = apf_static_balance(params, obj_from_xd)
            if balance is not None and not np.any(balance):
                line += "; the object held here is rho0 or more from X_d: no force at rest"
            elif balance is not None:
                shown = ", ".join(f"{1e3 * v:+.1f}" for v in balance)
                line += f"; at rest for the object held here dX = ({shown}) mm"
        return line
    line = (
        f"Guarantee (cbf): h = |X - X_o|^2 - r_min^2 >= 0 for all t (r_min = {law.r_min:g} m) "
        f"if h(0) >= 0 and hdot(0) + alpha1 h(0) >= 0; rates -{law.alpha1:g}, -{law.alpha2:g} 1/s"
    )
    if x_r is not None:
        x_r = np.asarray(x_r, dtype=float)
        h = float(x_r @ x_r) - law.r_min**2
        line += f"; now h = {h:+.4f} m^2 (|X - X_o| = {1e3 * math.sqrt(float(x_r @ x_r)):.1f} mm)"
        if xdot_r is not None:
            hdot = 2.0 * float(x_r @ np.asarray(xdot_r, dtype=float))
            line += f", hdot = {hdot:+.3f} m^2/s"
    return line
