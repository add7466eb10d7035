"""The compiled arm (physics/chain_kernel.py) against Pinocchio and against the textbook planar formulas
of tests/reference.py: M⁻¹, C θ̇, g(θ), J, X, Ẋ and J̇θ̇ at random states, to 1e-12."""

from __future__ import annotations

import numpy as np
import pytest

from vbic_demo.physics import chain_kernel
from vbic_demo.physics.robot import Robot

import reference


def _terms(robot: Robot, q: np.ndarray, v: np.ndarray, d: int):
    chain = chain_kernel.pack(robot)
    out = chain_kernel.scratch(robot.nq, d)
    chain_kernel.kernel()(*chain, q, v, *out)
    return out


@pytest.mark.parametrize("name", ["planar4", "kobelco3", "panda"])
def test_the_compiled_terms_equal_pinocchios_at_random_states(name):
    robot = Robot(name)
    rng = np.random.default_rng(7)
    for _ in range(20):
        q, v = rng.uniform(-np.pi, np.pi, robot.nq), rng.uniform(-3.0, 3.0, robot.nq)
        got = _terms(robot, q, v, 3)
        minv, h, g, jac, x, xdot, jdqd = chain_kernel.python_terms(robot, q, v)
        scale = np.abs(minv).max()
        np.testing.assert_allclose(got.minv / scale, minv / scale, rtol=0, atol=1e-12)
        np.testing.assert_allclose(got.h, h, rtol=0, atol=1e-12 * max(1.0, np.abs(h).max()))
        np.testing.assert_allclose(got.g, g if not robot.gravity_free else 0.0, rtol=0, atol=1e-12 * 100)
        for mine, theirs in ((got.jac, jac), (got.tip[0], x), (got.tip[1], xdot), (got.tip[2], jdqd)):
            np.testing.assert_allclose(mine, theirs, rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", ["planar4", "kobelco3"])
def test_the_compiled_terms_follow_the_textbook_planar_arm(name):
    """Independent of Pinocchio: M from the links' Jacobians, h from Lagrange (finite differences of M,
    so 1e-6), X and J in closed form (docs/design.md §3's link data)."""
    robot = Robot(name)
    rng = np.random.default_rng(3)
    for _ in range(5):
        q, v = rng.uniform(-np.pi, np.pi, robot.nq), rng.uniform(-2.0, 2.0, robot.nq)
        got = _terms(robot, q, v, 2)
        np.testing.assert_allclose(np.linalg.inv(got.minv), reference.mass_matrix(q, name), rtol=0, atol=1e-9)
        friction = np.asarray(reference.ROBOTS[name]["D"]) * v  # (h here is C θ̇ alone)
        np.testing.assert_allclose(got.h, reference.bias_torque(q, v, name) - friction, rtol=0, atol=1e-6)
        np.testing.assert_allclose(got.jac, reference.jacobian(q, name), rtol=0, atol=1e-12)
        x0 = _terms(robot, robot.q0, np.zeros(robot.nq), 2).tip[0, :2]
        ref0 = reference.tip(robot.q0, name)
        np.testing.assert_allclose(got.tip[0, :2] - x0, reference.tip(q, name) - ref0, rtol=0, atol=1e-12)
        np.testing.assert_allclose(got.tip[1, :2], reference.jacobian(q, name) @ v, rtol=0, atol=1e-12)


def test_an_arm_that_is_no_revolute_chain_is_not_packed():
    robot = Robot("planar4")
    robot.model.armature[0] = 0.1  # (a motor inertia the packed chain does not model)
    assert chain_kernel.pack(robot) is None
