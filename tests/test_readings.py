"""The two readings of the law the paper leaves open (``[virtual] kinematics``, ``injection``).

- "exact": eq. 8 with a's own derivatives (dẊ_o = Q Ẋ_r, dẌ_o = Q Ẍ_r + c), against an
  independent task-space RK4 of eq. 9 that uses those formulas, themselves checked by
  finite differences of dX_o = X_r − r X_r/|X_r|.
- "literal": τ_o = Jᵀ F_o (eq. 10 as printed), against its closed loop at a fixed posture:
  M_e Ẍ + B_e dẊ + K_e dX = M_e Λ⁻¹ F_o, Λ = (J M⁻¹ Jᵀ)⁻¹ from reference.py's arm.
"""

import math

import numpy as np
import pytest

from vbic_demo.exceptions import DivergenceError, SingularInertiaError
from vbic_demo.physics.eq8 import exact_rates
from vbic_demo.physics.task_law import task_acceleration
from vbic_demo.scenario import preset
from vbic_demo.scenario.objects import ObjectState

import reference as ref


def dxo(x_r, r):
    x_r = np.asarray(x_r, float)
    return x_r - r * x_r / np.linalg.norm(x_r)


def test_eq8_rates_are_the_derivatives_of_dxo():
    # A smooth X_r(t) inside the sphere; central differences of dX_o(X_r(t)) against Q Ẋ_r and Q Ẍ_r + c.
    r, eps = 0.3, 1e-4
    path = lambda t: np.array([0.1 + 0.05 * math.sin(3 * t), 0.02 + 0.08 * math.cos(2 * t)])
    vel = lambda t: np.array([0.15 * math.cos(3 * t), -0.16 * math.sin(2 * t)])
    acc = lambda t: np.array([-0.45 * math.sin(3 * t), -0.32 * math.cos(2 * t)])
    for t in np.linspace(0.0, 3.0, 13):
        _, d1, d2, _, _ = ref.eq8_rates(path(t), vel(t), acc(t), r)
        fd1 = (dxo(path(t + eps), r) - dxo(path(t - eps), r)) / (2 * eps)
        fd2 = (dxo(path(t + eps), r) - 2 * dxo(path(t), r) + dxo(path(t - eps), r)) / eps**2
        np.testing.assert_allclose(d1, fd1, atol=1e-7)
        np.testing.assert_allclose(d2, fd2, atol=1e-5)
        # ȧ ≠ 0 here: the exact rates differ from eq. 14's constant-a ones (Ẋ_r, Ẍ_r)
        assert np.linalg.norm(d1 - vel(t)) > 0.01


def test_app_eq8_rates_match_the_reference():
    rng = np.random.default_rng(4)
    for _ in range(20):
        x_r, xdot_r = rng.uniform(-0.2, 0.2, 2), rng.uniform(-1, 1, 2)
        _, _, _, q, c = ref.eq8_rates(x_r, xdot_r, np.zeros(2), 0.3)
        got = exact_rates(tuple(x_r), tuple(xdot_r), 0.3)
        np.testing.assert_allclose(np.array(got.Q).reshape(2, 2), q, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(got.c, c, rtol=1e-12, atol=1e-12)


def fig5_exact_rk4(phi_deg: float, t_end: float, h: float = 2e-4):
    """Fig. 5 (fixed object 0.15 m along x, X_d = X(0) = 0) under eq. 9 with eq. 8 exact, by RK4:

    X_r = X_o − X, Ẋ_r = −Ẋ, Ẍ_r = −Ẍ; inside:
    (M_e + R M_o Q) Ẍ = −B_e Ẋ − K_e X + R M_o c + R B_o Q Ẋ_r + R K_o dX_o
    """
    m_e, b_e, k_e, r = np.eye(2), 20 * np.eye(2), 100 * np.eye(2), 0.3
    c_, s_ = math.cos(math.radians(phi_deg)), math.sin(math.radians(phi_deg))
    rot = np.array([[c_, -s_], [s_, c_]])
    m_o, b_o, k_o = 0.5 * rot, 10 * rot, 50 * rot
    x_o = np.array([0.15, 0.0])

    def accel(t, x, v):
        x_r = x_o - x
        if np.linalg.norm(x_r) >= r:
            return -(b_e @ v + k_e @ x)
        d, _, _, q, c = ref.eq8_rates(x_r, -v, np.zeros(2), r)
        rhs = -b_e @ v - k_e @ x + m_o @ c + b_o @ q @ (-v) + k_o @ d
        return np.linalg.solve(m_e + m_o @ q, rhs)

    return ref.rk4(accel, [0.0, 0.0], [0.0, 0.0], t_end, h)


def test_exact_kinematics_is_eq9_with_eq8_exact_integrated_independently(simulate):
    t_end = 1.5
    exact = simulate("fig5", {"virtual.kinematics": "exact"}, case=4, duration=t_end)  # phi = 90 deg
    const = simulate("fig5", case=4, duration=t_end)
    t_ref, x_ref = fig5_exact_rk4(90.0, t_end)
    x0 = np.array([exact.column("x")[0], exact.column("y")[0]])
    t = exact.column("t")
    want = np.stack([np.interp(t, t_ref, x_ref[:, i]) for i in range(2)], axis=1)
    arm = np.stack([exact.column("x"), exact.column("y")], axis=1) - x0
    ideal = np.stack([exact.column("xv"), exact.column("yv")], axis=1) - x0
    peak = np.max(np.linalg.norm(want, axis=1))
    assert peak > 0.05
    assert np.max(np.linalg.norm(arm - want, axis=1)) < 0.01 * peak
    assert np.max(np.linalg.norm(ideal - want, axis=1)) < 0.01 * peak  # X_v uses the same reading
    # not vacuous: the constant-a reading takes a path tens of mm away
    other = np.stack([const.column("x"), const.column("y")], axis=1) - x0
    assert np.max(np.linalg.norm(other - want, axis=1)) > 0.02


def test_singular_effective_inertia_is_refused_cleanly():
    # Tangential effective inertia M_e + M_o (1 − r/ρ) = 1 + 0.5 (1 − 0.3/ρ) vanishes at ρ = 0.1 m.
    params = preset.load("fig5", {"virtual.kinematics": "exact"}).cases[2].params
    still = lambda x: ObjectState(x, (0.0, 0.0), (0.0, 0.0))
    refused = 0
    for rho in np.linspace(0.25, 0.001, 300):
        try:
            out = task_acceleration((0.0, 0.0), (0.3, 0.2), (0.0, 0.0), still((rho, 0.0)), params)
        except SingularInertiaError as err:
            assert "M_e + M_o Q" in str(err)
            assert rho < 0.1 / (1 - 0.02) + 1e-3  # refused only near or past the singular radius
            refused += 1
            continue
        assert rho > 0.1 and np.all(np.isfinite(out.xddot)) and np.all(np.isfinite(out.f_virtual))
    assert refused > 100  # every ρ below the singular radius
    # a run that starts there pauses with the cause named, nothing non-finite
    case = preset.load("fig5", {"virtual.kinematics": "exact", "object.position": [0.05, 0.0]}).cases[2]
    from vbic_demo.run import runner

    with pytest.raises(DivergenceError, match="effective inertia M_e \\+ M_o Q is singular"):
        runner.run_case(case, duration=0.1)


def _lambda(q, robot="planar4"):
    j = ref.jacobian(q, robot)
    return np.linalg.inv(j @ np.linalg.solve(ref.mass_matrix(q, robot), j.T)), j


def test_reference_jacobian_is_the_derivative_of_the_tip():
    q, eps = np.array([1.5707963, -0.7853982, -0.7853982, -0.7853982]), 1e-6
    fd = np.stack(
        [(ref.tip(q + e, "planar4") - ref.tip(q - e, "planar4")) / (2 * eps) for e in np.eye(4) * eps], axis=1
    )
    np.testing.assert_allclose(ref.jacobian(q, "planar4"), fd, atol=1e-8)


def test_literal_injection_obeys_its_closed_loop_at_a_fixed_posture():
    # At rest (θ̇ = 0: h = 0, J̇θ̇ = 0) the arm's Ẍ = J M⁻¹ τ; the literal law must give
    # M_e Ẍ + K_e dX = M_e Λ⁻¹ F_o with F_o = M_o (Ẍ_o − Ẍ) + B_o Ẋ_o + K_o dX_o at that Ẍ.
    from vbic_demo.physics.controller import control_torque
    from vbic_demo.physics.robot import Robot

    robot = Robot("planar4")
    case = preset.load("fig4", {"virtual.injection": "literal", "virtual.K": [50.0, 50.0]}).cases[0]
    q = case.q0
    x = np.array(robot.tip_position(q))
    x_d = x + np.array([0.01, -0.02])
    obj = ObjectState((x[0] + 0.12, x[1] + 0.05), (-0.3, 0.1), (2.0, -1.0))
    dyn = robot.task_dynamics(q, np.zeros(4))
    out = control_torque(dyn, q, np.zeros(4), tuple(x_d), q, obj, case.params, (0.0, 0.0))
    lam, j = _lambda(q)
    xdd = j @ np.linalg.solve(ref.mass_matrix(q, "planar4"), out.tau)
    x_r = np.array(obj.position) - x
    d = x_r - 0.3 * x_r / np.linalg.norm(x_r)
    f_o = 0.5 * (np.array(obj.acceleration) - xdd) + 10.0 * np.array(obj.velocity) + 50.0 * d
    lhs = xdd + 100.0 * (x - x_d)  # M_e = I, B_e dẊ = 0
    np.testing.assert_allclose(lhs, np.linalg.solve(lam, f_o), rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(out.task.f_virtual, f_o, rtol=1e-6, atol=1e-9)
    # the eq. 9 reading would have given M_e Ẍ + K_e dX = F_o instead: Λ ≠ M_e here
    assert np.linalg.norm(np.linalg.solve(lam, f_o) - f_o) > 0.5 * np.linalg.norm(f_o)


def test_literal_injection_settles_where_k_e_dx_balances_m_e_inv_lambda_f_o(simulate):
    # Fig. 5, phi = 0, a fixed object: the static balance of the literal loop is K_e dX = M_e Λ(θ)⁻¹ K_o dX_o.
    r = simulate("fig5", {"virtual.injection": "literal"}, case=2)
    eq9 = simulate("fig5", case=2)
    q_end = np.array([r.column(f"q{i}")[-1] for i in range(1, 5)])
    lam, _ = _lambda(q_end)
    x = np.array([r.column("x")[-1], r.column("y")[-1]])
    x0 = np.array([r.column("x")[0], r.column("y")[0]])
    x_r = np.array([r.column("xo")[-1], r.column("yo")[-1]]) - x
    d = x_r - 0.3 * x_r / np.linalg.norm(x_r)
    np.testing.assert_allclose(100.0 * (x - x0), np.linalg.solve(lam, 50.0 * d), rtol=0.01, atol=2e-4)
    # …a much smaller retreat than eq. 9's K_o (d − r) / (K_e + K_o) = −50 mm
    retreat_eq9 = eq9.column("x")[-1] - x0[0]
    assert retreat_eq9 == pytest.approx(-0.05, abs=5e-4)
    assert abs(x[0] - x0[0]) < 0.5 * abs(retreat_eq9)
