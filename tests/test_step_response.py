"""Eq. 14 with a fixed object (a step): a second-order system with the summed impedance.

Fig. 9: kobelco3, object 0.2 m from X(0) along y, r = 0.3 m, M_e 25, B_e 200, K_e 400,
M_o 4, K_o 400, B_o ∈ {20, 100, 200}. Along y, a = −ŷ stays constant and eqs. 8-9 give
    (M_e + M_o) dÿ + (B_e + B_o) dẏ + (K_e + K_o) dy = K_o (d − r),   dy(0) = dẏ(0) = 0.
"""

import math

import numpy as np
import pytest

from vbic_demo.run import analysis
from vbic_demo.scenario import preset

import reference as ref
from docs_text import preset_row, slashed

M_E, B_E, K_E = 25.0, 200.0, 400.0
M_O, K_O = 4.0, 400.0
D, R = 0.2, 0.3
FINAL = K_O * (D - R) / (K_E + K_O)  # = 400 (0.2 − 0.3) / 800 = −0.05 m
FIG9_B_O = [20.0, 100.0, 200.0]  # sweep cases 0, 1, 2


def displacement(result):
    x, y = result.column("x"), result.column("y")
    return result.column("t"), x - x[0], y - y[0]


@pytest.mark.parametrize("case", [0, 1, 2])
def test_fig9_final_displacement_is_the_static_balance(simulate, case):
    _, dx, dy = displacement(simulate("fig9", case=case))
    assert dy[-1] == pytest.approx(FINAL, abs=0.0005)
    assert np.max(np.abs(dx)) < 0.0005  # the push is along y only


def test_fig9_underdamped_overshoot_and_peak_time(simulate):
    t, _, dy = displacement(simulate("fig9", case=0))
    M, B, K = M_E + M_O, B_E + FIG9_B_O[0], K_E + K_O  # 29, 220, 800
    zeta, omega_n = ref.zeta_omega(M, B, K)  # ζ ≈ 0.72
    overshoot = math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2))  # ≈ 3.8 %
    peak_time = math.pi / (omega_n * math.sqrt(1 - zeta**2))  # π / ω_d ≈ 0.86 s
    k = int(np.argmin(dy))  # FINAL < 0: the peak is the most negative point
    assert dy[k] / FINAL - 1.0 == pytest.approx(overshoot, abs=0.01)
    assert t[k] == pytest.approx(peak_time, rel=0.05)


def test_docs_fig9_row_is_eq14():
    # docs/presets.md, fig9: "(ζ = 0.72 / 0.98 / 1.31): static −50.0 mm, peak −51.9 / … (overshoot 3.8 % …)"
    row = preset_row("fig9")
    M, K = M_E + M_O, K_E + K_O
    zetas = [ref.zeta_omega(M, B_E + b_o, K)[0] for b_o in FIG9_B_O]
    assert slashed(row, "ζ =") == np.round(zetas, 2).tolist()
    overshoot = math.exp(-math.pi * zetas[0] / math.sqrt(1 - zetas[0] ** 2))
    assert slashed(row, "overshoot") == [round(100 * overshoot, 1)]
    assert slashed(row, "static") == [round(1000 * FINAL, 1)]
    assert slashed(row, "peak")[0] == round(1000 * FINAL * (1 + overshoot), 1)


@pytest.mark.parametrize("case", [1, 2])
def test_fig9_critical_and_overdamped_cases_do_not_overshoot(simulate, case):
    # B_o = 100: ζ ≈ 0.98 (overshoot e^{-πζ/√(1-ζ²)} ~ 1e-8); B_o = 200: ζ ≈ 1.31.
    _, _, dy = displacement(simulate("fig9", case=case))
    assert np.min(dy) / FINAL - 1.0 < 0.005


@pytest.mark.parametrize("case", [0, 1, 2])
def test_fig9_whole_response_is_the_second_order_solution(simulate, case):
    t, _, dy = displacement(simulate("fig9", case=case))
    expected = ref.step_response(t, M_E + M_O, B_E + FIG9_B_O[case], K_E + K_O, FINAL)
    assert np.max(np.abs(dy - expected)) < 0.01 * abs(FINAL)


def test_fig9_initial_virtual_force(simulate):
    # At t = 0 (at rest at X_d): (M_e + M_o) Ÿ = K_o (d − r) and F_o = M_e Ÿ (eq. 9) = −34.5 N.
    fo_y = simulate("fig9", case=0).column("fo_y")
    assert fo_y[0] == pytest.approx(M_E * K_O * (D - R) / (M_E + M_O), rel=1e-9)


def test_fig5_unrotated_static_displacement(simulate):
    # Fig. 5, φ = 0 (sweep case 2): object 0.15 m along x; K_o (d − r) / (K_e + K_o) = 50 (0.15 − 0.3) / 150.
    _, dx, dy = displacement(simulate("fig5", case=2))
    assert dx[-1] == pytest.approx(50.0 * (0.15 - 0.3) / 150.0, abs=0.0005)
    assert abs(dy[-1]) < 0.0005


@pytest.mark.parametrize("case", [0, 1, 2])
def test_fig9_readout_is_eq14(case):
    # The app's eq. 14 read-out (shown to users): ζ = 0.72, 0.98, 1.31 for B_o = 20, 100, 200.
    c = preset.load("fig9").cases[case]
    zeta, omega_n = ref.zeta_omega(M_E + M_O, B_E + FIG9_B_O[case], K_E + K_O)
    axis = analysis.readout(c.params, c.dt).y
    assert (axis.M, axis.B, axis.K) == (M_E + M_O, B_E + FIG9_B_O[case], K_E + K_O)
    assert (axis.zeta, axis.omega_n) == pytest.approx((zeta, omega_n), rel=1e-12)


def test_without_object_the_endpoint_returns_to_xd(simulate):
    # Object out of reach (1 m away, r = 0.3 m), X_d = X(0) + [0.02, −0.03]: eq. 9 alone,
    # M_e dẌ + B_e dẊ + K_e dX = 0, dX(0) = X(0) − X_d; ζ = 200 / (2√(400·25)) = 1, a critical return.
    offset = np.array([0.02, -0.03])
    r = simulate("fig9", {"endpoint.Xd": list(offset), "object.position": [0.0, 1.0]})
    t, dx, dy = displacement(r)
    assert not r.column("inside").any()
    for moved, target in ((dx, offset[0]), (dy, offset[1])):
        expected = ref.step_response(t, M_E, B_E, K_E, target)
        assert np.max(np.abs(moved - expected)) < 0.01 * abs(target)


@pytest.mark.parametrize("case", [0, 1, 2])
def test_fig9_overlay_prediction_is_eq14(case):
    """The app's analytic overlay ('Reproduce figure') is the eq. 14 step response along y."""
    params = preset.load("fig9").cases[case].params
    t = np.linspace(0.0, 3.0, 301)
    axis, predicted = analysis.predicted_step(params, np.array([0.0, D]), t)
    assert axis == 1
    expected = ref.step_response(t, M_E + M_O, B_E + FIG9_B_O[case], K_E + K_O, FINAL)
    np.testing.assert_allclose(predicted, expected, atol=1e-9)


def test_overlay_prediction_refuses_where_a_turns():
    """Rotated (phi != 0), off-axis or outside-the-sphere objects: eq. 14 with a constant does not apply."""
    fig5 = preset.load("fig5").cases
    t = np.linspace(0.0, 1.0, 11)
    assert analysis.predicted_step(fig5[3].params, np.array([0.15, 0.0]), t) is None  # phi = 45 deg
    assert analysis.predicted_step(fig5[2].params, np.array([0.1, 0.1]), t) is None  # off-axis
    assert analysis.predicted_step(fig5[2].params, np.array([0.35, 0.0]), t) is None  # outside r
    assert analysis.predicted_step(fig5[2].params, np.array([0.15, 0.0]), t) is not None
