"""``vbic-demo bench``: cost of one control + physics step, against one bare ``pin.aba``.

Timed in one process, each figure the median of several repeats of a long
loop, so that ratios are comparable on a noisy machine. Prints, per robot, µs
per step; then the wall time to run every preset's every case headless; and as
its last line ``ratio_to_aba R`` (the worst robot's step cost / bare ABA).
"""

from __future__ import annotations

import statistics
import time

import numpy as np
import pinocchio as pin

from ..physics.robot import Robot
from ..scenario import preset
from ..scenario.objects import OscillateMotion
from ..scenario.params import ControlParams, EndpointImpedance, VirtualImpedance
from ..scenario.resources import preset_names
from . import runner
from .simulation import Simulation

REPEATS = 7


def _median_us(fn, n: int) -> float:
    samples = []
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        samples.append((time.perf_counter() - t0) / n * 1e6)
    return statistics.median(samples)


def _bench_simulation(robot: Robot) -> Simulation:
    """The object oscillates through the sphere, so both branches of eq. 8 are timed (a 3-D robot: in 3-D)."""
    d = robot.task_dim
    diag = lambda a, b: np.diag([a, b] + [b] * (d - 2))
    params = ControlParams(
        EndpointImpedance(diag(1.0, 1.0), diag(20.0, 20.0), diag(100.0, 100.0), np.zeros(d)),
        VirtualImpedance(0.3, diag(0.5, 0.5), diag(10.0, 10.0), diag(50.0, 50.0)),
    )
    x0 = robot.tip_position(robot.q0)
    motion = OscillateMotion((x0[0] + 0.3, *x0[1:]), 0.3, 2.0, (1.0,) + (0.0,) * (d - 1))
    return Simulation(robot, params, motion, dt=0.001)


def _floor_us(robot: Robot, steps: int) -> float:
    """The Pinocchio calls one step makes (6 for the law, 1 ABA) and the law's small products, nothing else:
    what no Python arrangement of this step can go below."""
    model, data, fid, world = robot.model, robot.data, robot.tip_frame_id, pin.LOCAL_WORLD_ALIGNED
    q, v, zero, friction = robot.q0.copy(), np.full(robot.nq, 0.1), np.zeros(robot.nq), robot.friction

    def floor() -> None:
        pin.forwardKinematics(model, data, q, v, zero)
        pin.updateFramePlacement(model, data, fid)
        pin.getFrameVelocity(model, data, fid, world)
        pin.getFrameClassicalAcceleration(model, data, fid, world)
        jac = pin.computeFrameJacobian(model, data, q, fid, world)[: robot.task_dim]
        m_inv_jt = np.dot(pin.computeMinverse(model, data, q), jac.T)
        np.dot(jac, m_inv_jt)
        h = pin.nonLinearEffects(model, data, q, v) + friction * v
        tau = np.dot(np.dot(h, m_inv_jt), jac)
        pin.aba(model, data, q, v, tau - friction * v)

    return _median_us(floor, steps)


def _bench_robot(name: str, steps: int) -> tuple[float, float, float]:
    """Median µs of: one simulation step, one bare pin.aba, the step's floor (see _floor_us)."""
    robot = Robot(name)
    sim = _bench_simulation(robot)
    q, v, tau = robot.q0.copy(), np.full(robot.nq, 0.1), np.zeros(robot.nq)
    model, data = robot.model, robot.data
    aba_us = _median_us(lambda: pin.aba(model, data, q, v, tau), steps)

    def step() -> None:
        if sim.steps >= 8000:
            sim.reset()
        sim.step()

    return _median_us(step, steps), aba_us, _floor_us(robot, steps)


def bench_physics(steps: int = 4000) -> int:
    ratios = []
    for name in ("planar4", "kobelco3", "panda"):  # panda: the 3-D law (numpy), gravity compensated
        step_us, aba_us, floor_us = _bench_robot(name, steps)
        ratios.append(step_us / aba_us)
        print(
            f"{name:9s} step {step_us:6.1f} us  (control + physics + X_v, dt 1 ms)   "
            f"bare pin.aba {aba_us:5.2f} us   ratio {step_us / aba_us:5.1f}   "
            f"floor {floor_us:5.1f} us = {floor_us / aba_us:4.1f} x aba (its Pinocchio calls + products alone)"
        )
    t0 = time.perf_counter()
    n_cases = n_steps = 0
    for name in preset_names():
        for case in preset.load(name).cases:
            n_steps += len(runner.run_case(case).data)
            n_cases += 1
    wall = time.perf_counter() - t0
    print(f"presets   {n_cases} cases, {n_steps} steps headless in {wall:.2f} s (target <= 3 s)")
    print(f"ratio_to_aba {max(ratios):.1f}")
    return 0
