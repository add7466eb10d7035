"""The plant (eq. 1 with joint friction) dissipates exactly the friction power, and nothing else.

Free motion (τ = 0, no contact): dT/dt = −θ̇ᵀ D θ̇, so T(0) − T(t) = ∫ θ̇ᵀ D θ̇ dt.
T is computed with the closed-form mass matrix, D is Table 1's.
"""

import numpy as np
import pytest

from vbic_demo.physics.plant import JointState, plant_step
from vbic_demo.physics.robot import Robot

import reference as ref

DT = 1e-4  # s, small enough that the integrator's own energy error is far below 1 %
STEPS = 5000  # 0.5 s: kobelco3's friction time constant is of this order


def free_motion(name: str, v0, steps: int = STEPS):
    """Integrate τ = 0 from the paper posture; kinetic energy and friction power at every step."""
    robot = Robot(name)
    D = np.asarray(ref.ROBOTS[name]["D"])
    state = JointState(robot.q0.copy(), np.asarray(v0, dtype=float))
    energy, power = [ref.kinetic_energy(*state, name)], [state.v @ (D * state.v)]
    for _ in range(steps):
        state = plant_step(robot, state, np.zeros(robot.nq), DT)
        energy.append(ref.kinetic_energy(*state, name))
        power.append(state.v @ (D * state.v))
    return np.array(energy), np.array(power)


def test_kobelco3_loses_exactly_the_friction_work():
    energy, power = free_motion("kobelco3", [1.0, -0.5, 2.0])
    lost = energy[0] - energy[-1]
    dissipated = np.sum(0.5 * (power[1:] + power[:-1])) * DT  # trapezoid ∫ θ̇ᵀ D θ̇ dt
    assert lost > 0.2 * energy[0]  # friction matters over 0.5 s (the check below is not vacuous)
    assert lost == pytest.approx(dissipated, rel=0.01)


def test_planar4_without_friction_conserves_kinetic_energy():
    energy, _ = free_motion("planar4", [1.0, -0.5, 2.0, 0.7])
    assert np.max(np.abs(energy - energy[0])) < 0.005 * energy[0]


@pytest.mark.parametrize("joint", [0, 1, 2])
def test_kobelco3_single_joint_spin_only_decays(joint):
    # One joint set spinning, the others free: dT/dt = −θ̇ᵀ D θ̇ ≤ 0 at every instant.
    v0 = np.zeros(3)
    v0[joint] = 2.0
    energy, _ = free_motion("kobelco3", v0, steps=2000)
    assert np.all(np.diff(energy) <= 1e-12 * energy[0])
    assert energy[-1] < 0.95 * energy[0]
