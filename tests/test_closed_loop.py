"""The controlled arm realizes eq. 9: its end-point X follows the designed impedance.

Checked two ways: against X_v (the app's own integration of eq. 9, Fig. 9b) and
against eq. 9 integrated here by RK4. The residual comes from sampling (the
torque is held over dt, a first-order zero-order hold), so it must shrink
linearly with dt.
"""

import math

import numpy as np
import pytest

from vbic_demo.run.simulation import PLANT_DT_MAX

import reference as ref


# fig4 case 1 is K_o = 50 N/m; fig9 cases are B_o = 20, 100, 200 N s/m.
@pytest.mark.parametrize("name, case", [("fig4", 1), ("fig9", 0), ("fig9", 1), ("fig9", 2)])
def test_endpoint_follows_ideal_trajectory_within_one_percent(simulate, name, case):
    result = simulate(name, case=case)
    assert ref.endpoint_error(result) < 0.01 * ref.peak_displacement(result)


def test_fig4_endpoint_is_eq9_integrated_independently(simulate):
    result = simulate("fig4", case=1)  # sweep case K_o = 50 N/m
    # eq. 9 with eq. 8 by RK4: Fig. 4's LED (centre 0.45 m, amplitude 0.3 m, period 2 s, phase 90°)
    obj = ref.oscillation((0.45, 0.0), 0.3, 2.0, 90.0)
    impedance = ref.constant((0.5, 0.5), (10.0, 10.0), (50.0, 50.0))
    t_ref, x_ref = ref.eq9_task_rk4(6.0, obj, (1.0, 1.0), (20.0, 20.0), (100.0, 100.0), 0.3, impedance, h=5e-4)
    dx_ref = x_ref[:, 0]
    t = result.column("t")
    dx_ref_at_t = np.interp(t, t_ref, dx_ref)
    x, y = result.column("x"), result.column("y")
    peak = float(np.max(np.abs(dx_ref)))
    assert peak > 0.02  # the object does push the end-point (the comparison is not vacuous)
    assert np.max(np.abs((x - x[0]) - dx_ref_at_t)) < 0.01 * peak
    assert np.max(np.abs(y - y[0])) < 0.01 * peak  # eq. 9 moves it along x only
    assert np.max(np.abs((result.column("xv") - x[0]) - dx_ref_at_t)) < 0.01 * peak


@pytest.mark.parametrize(
    "name, case, m_e, b_e, k_e",
    [("fig4", 1, 1.0, 20.0, 100.0), ("fig5", 0, 1.0, 20.0, 100.0), ("fig9", 0, 25.0, 200.0, 400.0)],
)
def test_published_virtual_force_balances_eq9(simulate, name, case, m_e, b_e, k_e):
    # Eq. 9 with F_ext = 0: F_o = M_e dẌ + B_e dẊ + K_e dX, the derivatives by differences of X
    # on the sampling grid (backward for dẊ, central second difference for dẌ).
    r = simulate(name, case=case)
    dt = r.column("t")[1]
    for axis in "xy":
        x, f_o = r.column(axis), r.column(f"fo_{axis}")
        acc = (x[2:] - 2 * x[1:-1] + x[:-2]) / dt**2
        vel = (x[1:-1] - x[:-2]) / dt
        residual = m_e * acc + b_e * vel + k_e * (x[1:-1] - x[0]) - f_o[1:-1]
        scale = max(np.max(np.abs(r.column("fo_x"))), np.max(np.abs(r.column("fo_y"))))
        assert np.max(np.abs(residual)) < 0.01 * scale


def test_fig4_error_halves_with_dt(simulate):
    # dt ≤ 1 ms: no plant substeps, arm and X_v integrated on the same grid; the error is O(dt).
    coarse = ref.endpoint_error(simulate("fig4", {"dt": 0.001}, case=1))
    fine = ref.endpoint_error(simulate("fig4", {"dt": 0.0005}, case=1))
    assert coarse / fine == pytest.approx(2.0, rel=0.1)


def hold_interval(dt: float) -> float:
    """Torque hold beyond X_v's step: the plant (and X_v) substep dt into h = dt / ceil(dt / 1 ms);
    X_v re-evaluates eq. 9 every h, the arm's torque only every dt; the mean lag of the held
    command over a period is (dt − h) / 2, so the first-order error is ∝ dt − h."""
    h = dt / math.ceil(dt / PLANT_DT_MAX - 1e-9)
    return dt - h


def test_fig9_sampling_error_is_first_order(simulate):
    # Fig. 9's 2.6 ms sampling vs half of it: error ratio = (2.6 − 0.867)/(1.3 − 0.65) ms ≈ 2.67.
    coarse = ref.endpoint_error(simulate("fig9", {"dt": 0.0026}, case=0))
    fine = ref.endpoint_error(simulate("fig9", {"dt": 0.0013}, case=0))
    expected = hold_interval(0.0026) / hold_interval(0.0013)
    assert coarse / fine == pytest.approx(expected, rel=0.1)
    assert coarse / fine > 1.6  # and, in any case, roughly halves
