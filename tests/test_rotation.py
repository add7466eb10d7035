"""Fig. 5: the virtual impedance times R(φ) turns the steady state.

Static equilibrium of eq. 9 with eq. 8 for a fixed object at p = [0.15, 0] m from X_d = X(0):
    K_e dX = R(φ) K_o dX_o,   dX_o = X_r − r X_r/|X_r|,   X_r = p − dX
solved here by Newton's method and compared to the simulated final displacement.
"""

import math
import re

import numpy as np
import pytest

from vbic_demo.run import analysis
from vbic_demo.scenario import preset

import reference as ref
from docs_text import number, preset_row

K_E, K_O, R_SPHERE = 100.0, 50.0, 0.3
P_OBJ = np.array([0.15, 0.0])
FIG5_PHI = [-90.0, -45.0, 0.0, 45.0, 90.0]  # sweep cases 0..4


def rotation(phi_deg: float) -> np.ndarray:
    c, s = math.cos(math.radians(phi_deg)), math.sin(math.radians(phi_deg))
    return np.array([[c, -s], [s, c]])


def equilibrium(phi_deg: float) -> np.ndarray:
    """Newton on f(dX) = K_e dX − K_o R(φ) dX_o(p − dX) = 0, from dX = 0."""
    rot = rotation(phi_deg)
    dx = np.zeros(2)
    for _ in range(50):
        xr = P_OBJ - dx
        dist = np.linalg.norm(xr)
        assert dist < R_SPHERE  # the object stays inside the sphere at the solution
        dxo = xr * (1.0 - R_SPHERE / dist)
        f = K_E * dx - K_O * rot @ dxo
        # ∂dX_o/∂X_r = (1 − r/|X_r|) I + r X_r X_rᵀ / |X_r|³, and ∂X_r/∂dX = −I
        ddxo = (1.0 - R_SPHERE / dist) * np.eye(2) + R_SPHERE * np.outer(xr, xr) / dist**3
        step = np.linalg.solve(K_E * np.eye(2) + K_O * rot @ ddxo, -f)
        dx = dx + step
        if np.linalg.norm(step) < 1e-13:
            return dx
    raise AssertionError("Newton did not converge")


def final_displacement(result) -> np.ndarray:
    x, y = result.column("x"), result.column("y")
    return np.array([x[-1] - x[0], y[-1] - y[0]])


@pytest.mark.parametrize("case, phi", list(enumerate(FIG5_PHI)))
def test_final_displacement_is_the_rotated_static_equilibrium(simulate, case, phi):
    expected = equilibrium(phi)
    np.testing.assert_allclose(final_displacement(simulate("fig5", case=case)), expected, atol=0.001)


def test_docs_numbers_are_the_rotated_equilibrium():
    # docs/presets.md, fig5: "φ = 0°: static (−50.0, 0.0) mm …; ±45°: (−28.1, ∓50.1) mm; ±90°: (+54.0, ∓72.0) mm"
    row = preset_row("fig5")
    pairs = re.findall(r"(±?\d+)°: (?:static )?\(([−+]?[\d.]+), ([∓±−+]?[\d.]+)\) mm", row)
    assert [phi for phi, _, _ in pairs] == ["0", "±45", "±90"], row
    for phi, x, y in pairs:
        for sign in (1.0, -1.0) if phi.startswith("±") else (1.0,):
            flip = -sign if y.startswith("∓") else sign  # ∓: the lower sign goes with the lower φ
            expected = (number(x), flip * number(y.lstrip("∓±")))
            np.testing.assert_allclose(1000.0 * equilibrium(sign * float(phi.lstrip("±"))), expected, atol=0.06)


def test_equilibrium_solver_reproduces_the_unrotated_closed_form():
    # The Newton solver itself, at φ = 0: K_o (d − r) / (K_e + K_o) along x.
    np.testing.assert_allclose(equilibrium(0.0), [K_O * (0.15 - R_SPHERE) / (K_E + K_O), 0.0], atol=1e-12)


@pytest.mark.parametrize("neg, pos", [(1, 3), (0, 4)])  # φ = ∓45°, φ = ∓90°
def test_opposite_angles_are_mirror_images_in_y(simulate, neg, pos):
    # Reflection S = diag(1, −1) maps the set-up to itself and R(φ) to R(−φ).
    a, b = simulate("fig5", case=neg), simulate("fig5", case=pos)
    y0 = a.column("y")[0]
    # X_v is eq. 9 alone: mirrored to rounding.
    np.testing.assert_allclose(a.column("xv"), b.column("xv"), atol=1e-9)
    np.testing.assert_allclose(a.column("yv") - y0, -(b.column("yv") - y0), atol=1e-9)
    # The arm realizes eq. 9 within the closed-loop bound (1 % of the peak displacement, each run).
    tol = 2 * 0.01 * ref.peak_displacement(a)
    np.testing.assert_allclose(a.column("x"), b.column("x"), atol=tol)
    np.testing.assert_allclose(a.column("y") - y0, -(b.column("y") - y0), atol=tol)
    assert abs(a.column("y")[-1] - y0) > 0.04  # and the y displacement is large, not zero


def test_unrotated_case_has_no_y_displacement(simulate):
    result = simulate("fig5", case=2)
    y0 = result.column("y")[0]
    assert np.max(np.abs(result.column("yv") - y0)) < 1e-12
    assert np.max(np.abs(result.column("y") - y0)) < 0.01 * ref.peak_displacement(result)


@pytest.mark.parametrize("case, phi", list(enumerate(FIG5_PHI)))
def test_app_static_readout_is_the_rotated_equilibrium(case, phi):
    # analysis.static_displacement (the app's overlay) against the Newton solution above.
    params = preset.load("fig5").cases[case].params
    np.testing.assert_allclose(analysis.static_displacement(params, P_OBJ), equilibrium(phi), atol=1e-5)
