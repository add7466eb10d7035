"""The general (numpy, any d) law equals the planar fast path on random 2-D states (to 1e-12),
inside and outside the sphere, constant, rotated and adaptive (T = I and T ≠ I); and R(φ) in 3-D is
the rotation by φ about ``[virtual] axis`` (Rodrigues' formula, written independently in reference)."""

import math

import numpy as np
import pytest

from vbic_demo.exceptions import ParameterError
from vbic_demo.physics.controller import control_torque
from vbic_demo.physics.controller_nd import control_torque_nd
from vbic_demo.physics.ideal import TaskState, ideal_step, ideal_step_nd
from vbic_demo.physics.robot import Robot
from vbic_demo.physics.task_law import task_acceleration
from vbic_demo.physics.task_law_nd import task_acceleration_nd
from vbic_demo.scenario.objects import ObjectState
from vbic_demo.scenario.params import AdaptiveGains, ControlParams, EndpointImpedance, NullSpace, VirtualImpedance

import reference as ref

TOL = 1e-12


def _spd(rng, scale: float) -> np.ndarray:
    a = rng.normal(size=(2, 2))
    return scale * (a @ a.T + 0.5 * np.eye(2))


def _random_params(rng, adaptive: str | None) -> ControlParams:
    """Full (not diagonal) 2×2 impedances, a random φ; adaptive "diagonal" (T = I) or "rotated" (T ≠ I)."""
    while True:
        try:
            if adaptive == "rotated":  # commuting symmetric M_e, B_e, K_e: T = a rotation
                c, s = math.cos(rng.uniform(0.2, 1.2)), math.sin(rng.uniform(0.2, 1.2))
                t = np.array([[c, -s], [s, c]])
                m, b, k = (t.T @ np.diag(rng.uniform(lo, hi, 2)) @ t for lo, hi in ((0.5, 3), (5, 40), (50, 300)))
            else:
                m, b, k = _spd(rng, 1.0), rng.normal(20.0, 5.0, (2, 2)), rng.normal(100.0, 30.0, (2, 2))
                if adaptive == "diagonal":
                    m, b, k = (np.diag(np.diag(a)) for a in (m, b, k))
            gains = None
            if adaptive is not None:
                gains = AdaptiveGains(rng.uniform(0.5, 1.5, 2), rng.uniform(5, 15, 2), rng.uniform(0.2, 1.5, 2))
            virtual = VirtualImpedance(
                rng.uniform(0.1, 0.4),
                _spd(rng, 0.3),
                rng.normal(10.0, 3.0, (2, 2)),
                rng.normal(60.0, 20.0, (2, 2)),
                phi_deg=rng.uniform(-120.0, 120.0),
                adaptive=gains,
            )
            endpoint = EndpointImpedance(m, b, k, rng.normal(0.0, 0.05, 2))
            return ControlParams(endpoint, virtual, NullSpace(damping=rng.uniform(0, 5), stiffness=rng.uniform(0, 5)))
        except ParameterError:
            continue  # e.g. M_e + R(φ) M_o not positive definite: draw again


def _random_object(rng, x, r: float, inside: bool) -> ObjectState:
    u = rng.normal(size=2)
    dist = r * (rng.uniform(0.02, 0.98) if inside else rng.uniform(1.02, 3.0))
    position = tuple(np.add(x, dist * u / np.linalg.norm(u)).tolist())
    return ObjectState(position, tuple(rng.normal(0, 0.5, 2).tolist()), tuple(rng.normal(0, 3, 2).tolist()))


@pytest.mark.parametrize("adaptive", [None, "diagonal", "rotated"])
def test_the_general_law_equals_the_planar_path_on_random_states(adaptive):
    rng = np.random.default_rng({None: 1, "diagonal": 2, "rotated": 3}[adaptive])
    for trial in range(200):
        params = _random_params(rng, adaptive)
        x, xdot, x_d = (tuple(rng.normal(0, s, 2).tolist()) for s in (0.5, 0.3, 0.5))
        obj = _random_object(rng, x, params.virtual.r, inside=trial % 2 == 0)
        f_ext = tuple(rng.normal(0, 2, 2).tolist())
        planar = task_acceleration(x, xdot, x_d, obj, params, f_ext)
        general = task_acceleration_nd(x, xdot, x_d, obj, params, f_ext)
        assert planar.contact.inside == general.contact.inside == (trial % 2 == 0)
        scale = 1.0 + max(map(abs, planar.xddot + planar.f_virtual))
        np.testing.assert_allclose(general.xddot, planar.xddot, rtol=0, atol=TOL * scale)
        np.testing.assert_allclose(general.f_virtual, planar.f_virtual, rtol=0, atol=TOL * scale)
        np.testing.assert_allclose(general.contact.dx_o, planar.contact.dx_o, rtol=0, atol=TOL)
        for name in "MBK":
            flat = np.array(getattr(planar.contact, name)).reshape(2, 2)
            np.testing.assert_allclose(
                getattr(general.contact, name), flat, rtol=0, atol=TOL * (1 + np.abs(flat).max())
            )
        one, other = (
            step(TaskState(x, xdot), x_d, obj, params, 0.001, 2, f_ext) for step in (ideal_step, ideal_step_nd)
        )
        np.testing.assert_allclose(np.ravel(other), np.ravel(one), rtol=0, atol=TOL)


def test_the_general_controller_equals_the_planar_one_on_random_postures():
    # τ of eqs. 3-5, 10 with τ_null through both paths, on planar4's dynamics at random (θ, θ̇)
    robot, rng = Robot("planar4"), np.random.default_rng(4)
    compared = 0
    for trial in range(100):
        params = _random_params(rng, None if trial % 2 else "diagonal")
        q, v = rng.uniform(-2.5, 2.5, robot.nq), rng.normal(0, 1, robot.nq)
        dyn = robot.task_dynamics(q, v)
        obj = _random_object(rng, dyn.x_ee_world, params.virtual.r, inside=trial % 3 != 0)
        args = (dyn, q, v, tuple(rng.normal(0, 0.5, 2).tolist()), robot.q0, obj, params, (0.3, -0.2))
        planar, general = control_torque(*args), control_torque_nd(*args)
        if planar.near_singular or general.near_singular:
            continue
        compared += 1
        np.testing.assert_allclose(general.tau, planar.tau, rtol=0, atol=1e-9 * (1 + np.abs(planar.tau).max()))
    assert compared > 80


def test_r_phi_about_an_arbitrary_axis_is_rodrigues_rotation():
    rng = np.random.default_rng(5)
    m = np.diag([0.5, 0.7, 0.9])
    b, k = np.diag([10.0, 12.0, 14.0]), np.diag([50.0, 60.0, 70.0])
    for _ in range(50):
        axis, phi = rng.normal(size=3) * rng.uniform(0.1, 10.0), rng.uniform(-180.0, 180.0)
        virtual = VirtualImpedance(0.3, m, b, k, phi_deg=phi, axis=axis)
        params = ControlParams(EndpointImpedance(np.eye(3), 20 * np.eye(3), 100 * np.eye(3), np.zeros(3)), virtual)
        rot = ref.rodrigues(axis, math.radians(phi))
        np.testing.assert_allclose(params.rot, rot, atol=1e-12)
        np.testing.assert_allclose(params.mo_rot, rot @ m, atol=1e-12)
        np.testing.assert_allclose(params.ko_rot, rot @ k, atol=1e-12)
        np.testing.assert_allclose(rot @ axis, axis, atol=1e-9 * np.linalg.norm(axis))  # the axis stays put
    # about z, the 3-D R(φ) is the plane's R(φ) (Fig. 5) with z untouched
    params = ControlParams(
        EndpointImpedance(np.eye(3), 20 * np.eye(3), 100 * np.eye(3), np.zeros(3)),
        VirtualImpedance(0.3, m, b, k, phi_deg=30.0),
    )
    c, s = math.cos(math.radians(30.0)), math.sin(math.radians(30.0))
    np.testing.assert_allclose(params.rot, [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]], atol=1e-15)


def test_adaptive_mode_in_3d_gives_every_eigen_direction_its_zeta_and_omega_n():
    # eqs. 15-23 with T ≠ I in 3-D: M = Tᵀ diag(M̃_e + M̃_o) T, K = Tᵀ diag(ω_n² (M̃_e + M̃_o)) T, so the
    # eigenvalues of M⁻¹ K are ω_n², and M⁻¹ B has 2 ζ ω_n, on the eigenvectors T's rows
    t = ref.rodrigues([1.0, 2.0, 3.0], 0.4)
    m, b, k = (t.T @ np.diag(d) @ t for d in ([1.0, 1.5, 2.0], [20.0, 25.0, 30.0], [100.0, 150.0, 200.0]))
    zeta, omega = np.array([0.7, 1.0, 1.3]), np.array([8.0, 10.0, 12.0])
    gains = AdaptiveGains(zeta, omega, np.array([0.5, 1.0, 1.5]))
    zero = np.zeros((3, 3))
    params = ControlParams(
        EndpointImpedance(m, b, k, np.zeros(3)), VirtualImpedance(0.3, zero, zero, zero, adaptive=gains)
    )
    x_obj = (0.05, -0.1, 0.12)  # |X_r| = 0.164 m < r: depth 0.136 m
    contact = task_acceleration_nd(
        (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), ObjectState(x_obj, (0.0,) * 3, (0.0,) * 3), params
    ).contact
    assert contact.inside
    m_tot, b_tot, k_tot = m + contact.M, b + contact.B, k + contact.K
    for row, z, w in zip(t, zeta, omega):  # each eigen-direction of T: M⁻¹K v = ω² v, M⁻¹B v = 2ζω v
        np.testing.assert_allclose(np.linalg.solve(m_tot, k_tot @ row), w * w * row, atol=1e-9)
        np.testing.assert_allclose(np.linalg.solve(m_tot, b_tot @ row), 2 * z * w * row, atol=1e-9)
