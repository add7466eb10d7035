"""The compiled step of a 3-D arm (``physics/arm_kernel.py``: the Panda, gravity, d = 3) against the pure
path (``controller_nd``, ``plant``, ``ideal``): the same law and plant, so the same numbers to rounding, from
the same random states, inside and outside the sphere; and a long run that follows the pure one."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from vbic_demo.physics.ideal import TaskState
from vbic_demo.physics.plant import JointState
from vbic_demo.run.compiled_step import SpatialStep
from vbic_demo.run.factory import build_simulation
from vbic_demo.scenario.params import AdaptiveGains
from vbic_demo.scenario.preset import load

GAINS = AdaptiveGains(np.full(3, 1.0), np.full(3, 10.0), np.full(3, 0.5))


def _pair(reading: dict | None = None):
    case = load("panda_z").cases[0]
    compiled, pure = build_simulation(case), build_simulation(case)
    pure.compiled = None
    for sim in (compiled, pure):
        if reading:
            sim.params = replace(sim.params, virtual=replace(sim.params.virtual, **reading))
    assert isinstance(compiled.compiled, SpatialStep) and compiled.compiled.fits(compiled)
    return compiled, pure


@pytest.mark.parametrize("reading", [None, {"adaptive": GAINS}], ids=["constant", "adaptive"])
def test_a_compiled_panda_step_equals_the_pure_step_from_the_same_state(reading):
    compiled, pure = _pair(reading)
    robot, rng = compiled.robot, np.random.default_rng(7)
    seen = {"inside": 0, "outside": 0}
    for i in range(40):
        q, v = robot.q0 + rng.uniform(-0.3, 0.3, robot.nq), rng.uniform(-0.8, 0.8, robot.nq)
        t = 0.1 * i  # the object's phase along its motion: inside and outside the sphere
        x_v = np.add(robot.tip_position(q), rng.normal(0.0, 0.02, 3))
        for sim in (compiled, pure):
            sim.joints, sim.t, sim.steps = JointState(q.copy(), v.copy()), t, int(round(t / sim.dt))
            sim.ideal = TaskState(tuple(x_v.tolist()), (0.1, -0.2, 0.05))
        a, b = compiled.step(), pure.step()
        seen["inside" if b.inside else "outside"] += 1
        assert (a.inside, a.near_singular) == (b.inside, b.near_singular)
        for got, want in [
            (a.x_ee_world, b.x_ee_world),
            (a.f_virtual, b.f_virtual),
            (a.mo_diag + a.bo_diag + a.ko_diag, b.mo_diag + b.bo_diag + b.ko_diag),
            (compiled.ideal.x + compiled.ideal.xdot, pure.ideal.x + pure.ideal.xdot),
        ]:
            np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
        scale = 1.0 + np.abs(pure.joints.v - v).max() / pure.dt  # θ̇ after the step: v + θ̈ dt
        np.testing.assert_allclose(compiled.joints.v, pure.joints.v, rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(compiled.joints.q, pure.joints.q, rtol=0, atol=1e-12 * scale)
    assert seen["inside"] and seen["outside"], seen


def test_a_long_compiled_panda_run_follows_the_pure_run():
    """2 s of the preset's case (a stable closed loop: rounding does not grow)."""
    compiled, pure = _pair()
    for _ in range(2000):
        a, b = compiled.step(), pure.step()
    assert compiled.t == pure.t
    np.testing.assert_allclose(compiled.joints.q, pure.joints.q, atol=1e-11)
    np.testing.assert_allclose(a.x_ee_world, b.x_ee_world, atol=1e-11)
