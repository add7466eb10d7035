"""The 3-D closed loop: the Panda's end-point under eqs. 3-5, 10 follows eq. 9 as an
arm-free 3-D task-space RK4 integration (reference.eq9_space_rk4, fine step) within 1 mm, for a
fixed object under a rotated impedance (φ about a non-z axis) and an object oscillating along z."""

import math

import numpy as np
import pytest

from vbic_demo.physics.robot import Robot
from vbic_demo.run.simulation import Simulation
from vbic_demo.scenario.objects import OscillateMotion, StepMotion
from vbic_demo.scenario.params import ControlParams, EndpointImpedance, VirtualImpedance

import reference as ref

M_E, B_E, K_E = np.diag([1.0, 1.2, 0.8]), np.diag([20.0, 24.0, 16.0]), np.diag([100.0, 120.0, 90.0])
M_O, B_O, K_O, R = np.diag([0.5, 0.4, 0.6]), np.diag([10.0, 8.0, 12.0]), np.diag([100.0, 80.0, 120.0]), 0.2
AXIS, PHI = (1.0, 1.0, 1.0), 40.0
STEP = np.array([0.06, -0.08, 0.05])  # m from X(0): |X_r| = 0.112 m < r


@pytest.fixture(scope="module")
def panda():
    return Robot("panda")


def _closed_loop(panda, motion, params, seconds: float) -> np.ndarray:
    sim = Simulation(panda, params, motion, dt=0.001)
    x0 = np.array(sim.x0_world)
    return np.array([np.subtract(sim.step().x_ee_world, x0) for _ in range(round(seconds / sim.dt) + 1)])


def test_a_fixed_object_under_a_rotated_impedance_follows_eq9_in_space(panda):
    params = ControlParams(
        EndpointImpedance(M_E, B_E, K_E, np.zeros(3)), VirtualImpedance(R, M_O, B_O, K_O, phi_deg=PHI, axis=AXIS)
    )
    x0 = panda.tip_position(panda.q0)
    arm = _closed_loop(panda, StepMotion(tuple(np.add(x0, STEP))), params, 2.0)
    rot = ref.rodrigues(AXIS, math.radians(PHI))
    fixed = lambda t: (STEP, np.zeros(3), np.zeros(3))
    _, task = ref.eq9_space_rk4(2.0, fixed, M_E, B_E, K_E, R, rot @ M_O, rot @ B_O, rot @ K_O)
    assert np.linalg.norm(task[-1]) > 0.02  # the hand moves by centimetres (not a trivial match)
    error = np.max(np.linalg.norm(arm - task[::2], axis=1))
    assert error <= 1e-3, f"max |X - X_rk4| = {1e3 * error:.3f} mm"


def test_an_object_oscillating_along_z_follows_eq9_in_space(panda):
    params = ControlParams(EndpointImpedance(M_E, B_E, K_E, np.zeros(3)), VirtualImpedance(R, M_O, B_O, K_O))
    x0 = np.array(panda.tip_position(panda.q0))
    center, amplitude, period, phase = np.array([0.03, 0.0, 0.3]), 0.27, 2.0, 90.0  # from 0.57 down to 0.03 above
    motion = OscillateMotion(tuple(x0 + center), amplitude, period, (0.0, 0.0, 1.0), math.radians(phase))
    arm = _closed_loop(panda, motion, params, 3.0)
    _, task = ref.eq9_space_rk4(
        3.0, ref.oscillation_3d(center, amplitude, period, phase, (0, 0, 1)), M_E, B_E, K_E, R, M_O, B_O, K_O
    )
    assert np.min(task[:, 2]) < -0.02  # pushed down by centimetres while the LED is inside
    error = np.max(np.linalg.norm(arm - task[::2], axis=1))
    assert error <= 1e-3, f"max |X - X_rk4| = {1e3 * error:.3f} mm"
