"""The compiled step (physics/planar_kernel.py) against the pure path: the same law and plant, so the
same numbers to rounding, from the same states; and the pure path wherever the kernel does not apply."""

from __future__ import annotations

import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

from vbic_demo.bench.physics import bench_simulation
from vbic_demo.exceptions import DivergenceError
from vbic_demo.physics.ideal import TaskState
from vbic_demo.physics.plant import JointState
from vbic_demo.physics.robot import Robot
from vbic_demo.scenario.contact import ContactParams
from vbic_demo.scenario.params import AdaptiveGains, NullSpace
from vbic_demo.scenario.vision import SensorSpec, VisionSensor

GAINS = AdaptiveGains(np.array([1.0, 1.0]), np.array([10.0, 10.0]), np.array([0.5, 0.5]))
READINGS = {  # [virtual] readings beside the default: each runs compiled, through law_kernel
    "default": {},
    "exact eq. 8": {"kinematics": "exact"},
    "adaptive": {"adaptive": GAINS},
    "eq. 10 literal": {"injection": "literal"},
    "all three": {"kinematics": "exact", "adaptive": GAINS, "injection": "literal"},
}


def _pair(robot: Robot, nullspace: NullSpace | None = None, reading: dict | None = None):
    """Two simulations of the bench's scene (the object oscillates through the sphere): compiled, pure."""
    sims = [bench_simulation(robot), bench_simulation(robot)]
    sims[1].compiled = None
    for sim in sims:
        if nullspace is not None:
            sim.params = replace(sim.params, nullspace=nullspace)
        if reading:
            sim.params = replace(sim.params, virtual=replace(sim.params.virtual, **reading))
    assert sims[0].compiled.fits(sims[0])
    return sims


def _states(robot: Robot, count: int, seed: int):
    """Postures around θ(0) with joint speeds up to 1 rad/s, and one next to the stretched-out singularity."""
    rng = np.random.default_rng(seed)
    for _ in range(count):
        yield robot.q0 + rng.uniform(-0.4, 0.4, robot.nq), rng.uniform(-1.0, 1.0, robot.nq)
    stretched = np.zeros(robot.nq)
    stretched[0] = robot.q0[0]
    stretched[1:] = 1e-4
    yield stretched, rng.uniform(-0.2, 0.2, robot.nq)


@pytest.mark.parametrize("name", ["planar4", "kobelco3"])
@pytest.mark.parametrize("nullspace", [None, NullSpace(damping=2.0, stiffness=3.0), NullSpace(enabled=False)])
@pytest.mark.parametrize("reading", READINGS.values(), ids=READINGS.keys())
def test_a_compiled_step_equals_the_pure_step_from_the_same_state(name, nullspace, reading):
    robot = Robot(name)
    compiled, pure = _pair(robot, nullspace, reading)
    seen = {"inside": 0, "outside": 0, "near_singular": 0}
    for i, (q, v) in enumerate(_states(robot, 40, seed=len(name))):
        t = 0.05 * i  # the object's phase along its oscillation: inside and outside the sphere
        x_v = robot.tip_position(q)
        for sim in (compiled, pure):
            sim.joints, sim.t, sim.steps = JointState(q.copy(), v.copy()), t, int(round(t / sim.dt))
            sim.ideal = TaskState((x_v[0] + 0.01, x_v[1]), (0.1, -0.2))
        try:
            b = pure.step()
        except DivergenceError:  # eq. 8 literal near the centre: M_e + M_o Q singular; the compiled step agrees
            with pytest.raises(DivergenceError):
                compiled.step()
            continue
        a = compiled.step()
        seen["inside" if b.inside else "outside"] += 1
        seen["near_singular"] += b.near_singular
        assert (a.inside, a.near_singular) == (b.inside, b.near_singular)
        for got, want in [
            (a.x_ee_world, b.x_ee_world),
            (a.f_virtual, b.f_virtual),
            (a.mo_diag + a.bo_diag + a.ko_diag, b.mo_diag + b.bo_diag + b.ko_diag),
            (compiled.ideal.x + compiled.ideal.xdot, pure.ideal.x + pure.ideal.xdot),
        ]:
            np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
        # θ̇ after the step: v + θ̈ dt with |θ̈| up to ~1e3 rad/s² near the singular posture
        scale = 1.0 + np.abs(pure.joints.v - v).max() / pure.dt
        np.testing.assert_allclose(compiled.joints.v, pure.joints.v, rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(compiled.joints.q, pure.joints.q, rtol=0, atol=1e-12 * scale)
    assert seen["inside"] and seen["outside"] and seen["near_singular"], seen


def test_a_long_compiled_run_follows_the_pure_run():
    """2 s through the sphere and back (a stable closed loop: rounding does not grow)."""
    compiled, pure = _pair(Robot("planar4"))
    for _ in range(2000):
        a, b = compiled.step(), pure.step()
    assert compiled.t == pure.t
    np.testing.assert_allclose(compiled.joints.q, pure.joints.q, atol=1e-11)
    np.testing.assert_allclose(a.x_ee_world, b.x_ee_world, atol=1e-11)


def test_readings_the_kernel_does_not_cover_run_the_pure_path():
    """A camera, a contact: the step is the pure path's; back to the default reading, the kernel again."""
    sim, _ = _pair(Robot("planar4"))
    sensor, contact = sim.sensor, sim.contact
    sim.sensor = VisionSensor(SensorSpec(latency=0.01), sim.dt)
    assert not sim.compiled.fits(sim)
    sim.sensor, sim.contact = sensor, ContactParams(enabled=True)
    assert not sim.compiled.fits(sim)
    sim.contact = contact
    assert sim.compiled.fits(sim)


def test_a_worker_compiles_the_kernel_before_its_first_tab():
    """The first compiled step used to build the kernel inside a tab's first frame (a 0.5-2 s stall);
    a worker's start-up builds it (numba records the signature it compiled). In a fresh interpreter."""
    script = (
        "from vbic_demo.physics import planar_kernel as pk; from vbic_demo.web.live import worker; "
        "before = pk._compiled is None; worker.warm(); print(before, len(pk._compiled.signatures))"
    )
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120, check=True)
    assert out.stdout.split() == ["True", "1"]  # not built before the worker's start-up, one signature after
