"""The presets of several objects, occlusion and sensor kinds tell their stories (docs/presets.md), with
the numbers of eq. 14's static balances and of the scene's geometry."""

import numpy as np
import pytest

import reference as ref


def _final_dy(result) -> float:
    return result.column("y")[-1] - result.column("y")[0]


def test_two_objects_settle_between_the_two_springs(simulate):
    both, alone = simulate("two-objects", case=0), simulate("two-objects", case=1)
    # Fig. 4's K_e = K_o = 100 N/m, r = 0.3 m; LEDs at +0.15 m and -0.2 m along y
    expected = ref.several_static_balance((100.0, 100.0), (100.0, 100.0), 0.3, [(0.0, 0.15), (0.0, -0.2)])
    assert expected[1] == pytest.approx(100.0 * (0.15 - 0.3 - 0.2 + 0.3) / 300.0)
    assert _final_dy(both) == pytest.approx(expected[1], abs=1e-4)
    assert _final_dy(alone) == pytest.approx(100.0 * (0.15 - 0.3) / 200.0, abs=1e-4)
    assert both.column("inside").any() and both.column("inside_1")[-1] == 1.0


def test_occlusion_the_arm_answers_the_occluder(simulate):
    through, occluded, held = (simulate("occlusion", case=k) for k in range(3))
    k_e = k_o = 400.0
    assert _final_dy(through) == pytest.approx(k_o * (0.2 - 0.3) / (k_e + k_o), abs=2e-4)  # LED alone
    assert not through.column("inside_1").any()  # the occluder stops 0.33 m away: outside the sphere
    for run in (occluded, held):
        assert _final_dy(run) == pytest.approx(k_o * (0.28 - 0.3) / (k_e + k_o), abs=2e-4)
    t = occluded.column("t")
    hidden_from = t[np.argmax(occluded.column("seen") == 0)]
    assert hidden_from == pytest.approx((0.6 - 0.05) / 0.2, abs=2 * t[1])  # its edge reaches the line of sight
    force = np.hypot(occluded.column("fo_x"), occluded.column("fo_y"))
    assert force[np.searchsorted(t, hidden_from + 0.1)] == 0.0  # hidden LED: nothing; occluder still outside
    held_force = np.hypot(held.column("fo_x"), held.column("fo_y"))
    assert held_force[np.searchsorted(t, hidden_from + 0.1)] > 10.0  # held 0.3 s
    assert held_force[np.searchsorted(t, hidden_from + 0.35)] == 0.0


def test_every_sensor_settles_at_eq14s_static_balance_and_the_magnetic_one_follows_xv_closest(simulate):
    runs = [simulate("sensors", case=k) for k in range(3)]  # camera, magnetic, ultrasonic
    errors = [np.max(np.abs(r.column("y") - r.column("yv"))) for r in runs]
    for run in runs:
        assert _final_dy(run) == pytest.approx(400.0 * (0.2 - 0.3) / 800.0, abs=3e-3)
    assert errors[1] < 0.25 * min(errors[0], errors[2])
