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


def fig4_eq9_rk4(t_end: float, k_o: float, h: float = 1e-4) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 9 with eq. 8 (a constant, DESIGN §2) for Fig. 4's set-up, by RK4; all motion is along x.

    dX = X − X(0); X_o − X(0) = 0.45 + 0.3 sin(π t + π/2); X_r = X_o − X, dX_o = X_r − r sign(X_r);
    inside (|X_r| < r):  (M_e + M_o) dẌ = M_o Ẍ_o − B_e dẊ − K_e dX + B_o (Ẋ_o − dẊ) + K_o dX_o
    outside:             M_e dẌ = −B_e dẊ − K_e dX
    """
    m_e, b_e, k_e, m_o, b_o, r = 1.0, 20.0, 100.0, 0.5, 10.0, 0.3
    w, amp, centre, phase = math.pi, 0.3, 0.45, math.pi / 2

    def accel(t, x, v):
        xo = centre + amp * math.sin(w * t + phase)
        vo = amp * w * math.cos(w * t + phase)
        ao = -amp * w * w * math.sin(w * t + phase)
        xr = xo - x
        if abs(xr) >= r:
            return (-b_e * v - k_e * x) / m_e
        dxo = xr - r * math.copysign(1.0, xr)
        return (m_o * ao - b_e * v - k_e * x + b_o * (vo - v) + k_o * dxo) / (m_e + m_o)

    n = int(round(t_end / h))
    xs = np.empty(n + 1)
    x = v = 0.0
    xs[0] = 0.0
    for k in range(n):
        t = k * h
        a1 = accel(t, x, v)
        x2, v2 = x + 0.5 * h * v, v + 0.5 * h * a1
        a2 = accel(t + 0.5 * h, x2, v2)
        x3, v3 = x + 0.5 * h * v2, v + 0.5 * h * a2
        a3 = accel(t + 0.5 * h, x3, v3)
        x4, v4 = x + h * v3, v + h * a3
        a4 = accel(t + h, x4, v4)
        x += h / 6.0 * (v + 2 * v2 + 2 * v3 + v4)
        v += h / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4)
        xs[k + 1] = x
    return np.arange(n + 1) * h, xs


def test_fig4_endpoint_is_eq9_integrated_independently(simulate):
    result = simulate("fig4", case=1)  # sweep case K_o = 50 N/m
    t_ref, dx_ref = fig4_eq9_rk4(6.0, k_o=50.0)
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
