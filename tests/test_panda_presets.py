"""The 3-D presets' stories, measured against eq. 9's physics: the hand gives way along the
LED's approach by the static balance of eq. 14, lifts with the LED's oscillation along z, and under
R(φ) about y deviates by R(φ) dX_o (K_e dX = R(φ) K_o dX_o at rest)."""

import math

import numpy as np

from vbic_demo.scenario import preset

import reference as ref


def _xyz(result, suffix: str = "") -> np.ndarray:
    return np.column_stack([result.column(a + suffix) for a in "xyz"])


def test_side_approach_the_hand_gives_way_along_the_approach_by_the_static_balance(simulate):
    r = simulate("panda_side", duration=3.0)
    t, dx = r.column("t"), _xyz(r) - _xyz(r)[0]
    entered = t[np.argmax(r.column("inside") > 0)]  # the LED comes in from +y at 0.2 m/s from 0.5 m: at 1.5 s
    assert abs(entered - (0.5 - 0.2) / 0.2) < 0.01
    assert np.max(np.linalg.norm(dx[t < entered], axis=1)) < 1e-5  # still while the LED is outside
    # at rest with the LED 0.1 m away along y: K_e dy = K_o (d - dy - r) → dy = K_o (d - r) / (K_e + K_o) = -50 mm
    k_e, k_o, d, radius = 100.0, 100.0, 0.1, 0.2
    assert abs(dx[-1, 1] - k_o * (d - radius) / (k_e + k_o)) < 1e-3
    assert np.max(np.abs(dx[:, [0, 2]])) < 1e-4  # only along the approach direction


def test_oscillation_along_z_the_hand_lifts_with_the_led_each_time_it_enters(simulate):
    r = simulate("panda_z", duration=2.0)  # one period: the LED's top (0.05 m under X(0)) at t = 1 s
    t, dx = r.column("t"), _xyz(r) - _xyz(r)[0]
    inside = r.column("inside") > 0
    assert not inside[t < 0.3].any() and inside[np.abs(t - 1.0) < 0.3].all()
    lift = dx[:, 2]
    assert lift.max() > 0.06  # lifted by more than 6 cm (71 mm measured)
    assert abs(t[np.argmax(lift)] - 1.0) < 0.1  # the lift peaks just after the LED's highest point
    assert np.max(np.abs(dx[:, :2])) < 1e-4  # straight along z: x and y stay put
    assert np.all(lift[~inside & (t > 1.0)] > -1e-3) and lift[-1] < 0.01  # and settles back down


def test_rotated_impedance_deviates_by_r_phi_about_y(simulate):
    cases = preset.load("panda_rotated").cases
    for index in (1,):  # phi = 30 deg about y (60 deg creeps to its rest for seconds more)
        case, r = cases[index], simulate("panda_rotated", case=index, duration=2.5)
        phi = math.radians(case.params.virtual.phi_deg)
        x, xo = _xyz(r), _xyz(r, "o")
        dx = x[-1] - x[0]
        x_r = xo[-1] - x[-1]
        dx_o = x_r * (1.0 - case.params.virtual.r / np.linalg.norm(x_r))  # sphere surface → LED (eq. 6-7)
        expected = ref.rodrigues([0.0, 1.0, 0.0], phi) @ dx_o  # K_e = K_o = 100 N/m: dX = R(φ) dX_o at rest
        np.testing.assert_allclose(dx, expected, atol=2e-4)
        assert abs(dx[1]) < 1e-5 and dx[2] > 0.03  # stays in the x-z plane and gives way upwards (40 mm)
        assert math.degrees(math.atan2(dx[2], -dx[0])) > 30.0  # turned from straight back (-x) by more than φ
