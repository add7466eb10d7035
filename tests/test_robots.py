"""The URDF models are the paper's arms (docs/design.md §3): inertia, friction, kinematics, Jacobians."""

import numpy as np
import pytest

from vbic_demo.physics.robot import Robot

import reference as ref

ROBOT_NAMES = ["planar4", "kobelco3"]


def postures(n: int, count: int = 5, seed: int = 1) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-np.pi, np.pi, (count, n))


@pytest.fixture(scope="module", params=ROBOT_NAMES)
def robot(request):
    return Robot(request.param)


def test_mass_matrix_is_the_closed_form_planar_formula(robot):
    # M = Σ m_k J_vkᵀ J_vk + I_k J_ωkᵀ J_ωk with docs/design.md §3's link data (reference.mass_matrix).
    for q in postures(robot.nq):
        np.testing.assert_allclose(robot.mass_matrix(q), ref.mass_matrix(q, robot.name), rtol=1e-10, atol=1e-12)


def test_inverse_mass_matrix_used_by_the_controller(robot):
    for q in postures(robot.nq, seed=2):
        m_inv = robot.task_dynamics(q, np.zeros(robot.nq)).m_inv
        np.testing.assert_allclose(m_inv @ ref.mass_matrix(q, robot.name), np.eye(robot.nq), atol=1e-9)


def test_joint_friction_is_table_1():
    # Table 1: viscous friction 2.69, 1.88, 0.0634 N m s/rad; Sec. IV gives none for the 4-link arm.
    kobelco = Robot("kobelco3")
    np.testing.assert_array_equal(kobelco.friction, [2.69, 1.88, 0.0634])
    planar = Robot("planar4")
    np.testing.assert_array_equal(planar.friction, np.zeros(4))
    assert not planar.has_friction


def test_bias_torque_is_coriolis_plus_friction(robot):
    # h of eq. 1 from Lagrange's equations on the closed-form M, plus D θ̇; no gravity in the horizontal plane.
    rng = np.random.default_rng(3)
    for q in postures(robot.nq, count=3, seed=3):
        v = rng.uniform(-2.0, 2.0, robot.nq)
        dyn = robot.task_dynamics(q, v)
        assert dyn.g is None
        np.testing.assert_allclose(dyn.h, ref.bias_torque(q, v, robot.name), atol=1e-6)


def test_tip_position_is_sum_of_link_vectors(robot):
    # X = Σ L_k [cos φ_k, sin φ_k], φ_k the cumulative joint angle.
    for q in postures(robot.nq, seed=4):
        np.testing.assert_allclose(robot.tip_position(q), ref.tip(q, robot.name), atol=1e-12)


def test_reach_is_the_sum_of_link_lengths(robot):
    assert robot.reach == pytest.approx(sum(ref.ROBOTS[robot.name]["L"]), abs=1e-12)
    np.testing.assert_allclose(robot.tip_position(np.zeros(robot.nq)), [robot.reach, 0.0], atol=1e-12)


def test_kobelco3_paper_posture_puts_the_tip_at_0_4_0():
    # Sec. V: θ(0) = [0.8, −1.02, −1.49] rad gives X(0) ≈ [0.4, 0] m (to the paper's 2-digit angles).
    x0 = Robot("kobelco3").tip_position(np.array([0.8, -1.02, -1.49]))
    np.testing.assert_allclose(x0, [0.4, 0.0], atol=0.002)


def test_task_jacobian_is_the_derivative_of_the_tip_position(robot):
    eps = 1e-6
    for q in postures(robot.nq, seed=5):
        fd = np.empty((2, robot.nq))
        for i in range(robot.nq):
            e = np.zeros(robot.nq)
            e[i] = eps
            fd[:, i] = (np.array(robot.tip_position(q + e)) - np.array(robot.tip_position(q - e))) / (2 * eps)
        np.testing.assert_allclose(robot.task_dynamics(q, np.zeros(robot.nq)).jac, fd, atol=1e-8)


def test_endpoint_velocity_is_jacobian_times_joint_speed(robot):
    rng = np.random.default_rng(6)
    for q in postures(robot.nq, seed=6):
        v = rng.uniform(-2.0, 2.0, robot.nq)
        dyn = robot.task_dynamics(q, v)
        np.testing.assert_allclose(dyn.xdot_ee_world, dyn.jac @ v, atol=1e-12)


def test_jdot_qdot_is_the_derivative_of_jacobian_along_the_motion(robot):
    # J̇θ̇ = d/dε [J(θ + θ̇ε) θ̇] at ε = 0 (the end-point acceleration at θ̈ = 0).
    rng = np.random.default_rng(7)
    eps = 1e-6
    zero = np.zeros(robot.nq)
    for q in postures(robot.nq, seed=7):
        v = rng.uniform(-2.0, 2.0, robot.nq)
        jac = lambda qq: robot.task_dynamics(qq, zero).jac
        fd = (jac(q + v * eps) @ v - jac(q - v * eps) @ v) / (2 * eps)
        np.testing.assert_allclose(robot.task_dynamics(q, v).jdot_qdot, fd, atol=1e-7)
