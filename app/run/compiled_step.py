"""``Simulation.step`` through ``physics.planar_kernel`` where the reading allows it.

The compiled kernel covers the default reading only (its module docstring); every step checks,
by identity, that the simulation's parameters, sensor and contact are still the ones it was
packed for, and repacks (or falls back to the pure path) when the app swapped one.
"""

from __future__ import annotations

import os

import numpy as np

from ..physics import planar_kernel as pk
from ..physics.ideal import TaskState
from ..physics.plant import JointState
from ..scenario.sensor import PerfectSensor

KERNEL_ENV = "VBIC_DEMO_PURE"  # set (to anything) to run the pure path even with numba installed


def for_robot(robot) -> CompiledStep | None:
    """A CompiledStep for a simulation of ``robot``, or None: a 3-D task, g ≢ 0, no numba, or VBIC_DEMO_PURE set."""
    if robot.task_dim != 2 or not robot.gravity_free or os.environ.get(KERNEL_ENV) or not pk.available():
        return None
    return CompiledStep()


class CompiledStep:
    """The kernel's packed parameters for one simulation, and the step that uses them."""

    def __init__(self) -> None:
        self._for: tuple = (None, None, None, None)  # (params, sensor, contact, motion-independent dt)
        self._fits = False
        self.prm: np.ndarray | None = None
        self.kernel = None
        self.x_desired = (0.0, 0.0)
        self.out = np.zeros(pk.OUT_SIZE)

    def fits(self, sim) -> bool:
        """True when the kernel computes this simulation's step (cheap: identity checks)."""
        key = self._for
        if sim.params is key[0] and sim.sensor is key[1] and sim.contact is key[2]:
            return self._fits
        params = sim.params
        self._for = (params, sim.sensor, sim.contact, sim.dt)
        self._fits = (
            params.plain
            and params.virtual.adaptive is None
            and not params.whole_arm.enabled
            and sim.sensor.__class__ is PerfectSensor
            and not sim.contact.enabled
            and sim.substeps == 1
        )
        if self._fits:
            self.kernel = pk.kernel()
            self.prm = pk.pack_params(params, sim.robot, sim.q0, sim.dt)
            self.x_desired = sim.x_desired_world
        return self._fits

    def step(self, sim):
        """What ``Simulation.step`` does, for a simulation that ``fits``."""
        from .simulation import StepSample  # (simulation imports us)

        obj = sim.motion.state(sim.t)
        q, v = sim.joints
        fm = sim.robot.free_motion(q, v)
        (p0, p1), (ov0, ov1), (oa0, oa1) = obj
        ideal = sim.ideal
        (i0, i1), (j0, j1) = ideal
        n = q.shape[0]
        q_new, v_new, out = np.empty(n), np.empty(n), self.out
        xd = self.x_desired
        self.kernel(
            q, v, fm.qdd, fm.m_inv, fm.jac, fm.acc.linear, fm.x,
            p0, p1, ov0, ov1, oa0, oa1, i0, i1, j0, j1, xd[0], xd[1],
            self.prm, out, q_new, v_new,
        )  # fmt: skip
        o = out.tolist()
        xdot = (o[pk.XDOT], o[pk.XDOT + 1])
        sim._check(xdot, v)
        x = (o[pk.X], o[pk.X + 1])
        sample = StepSample(
            sim.t,
            x,
            obj.position,
            ideal.x,
            (o[pk.F_VIRTUAL], o[pk.F_VIRTUAL + 1]),
            o[pk.INSIDE] > 0.0,
            q,
            (o[pk.M_DIAG], o[pk.M_DIAG + 1]),
            (o[pk.B_DIAG], o[pk.B_DIAG + 1]),
            (o[pk.K_DIAG], o[pk.K_DIAG + 1]),
            o[pk.NEAR_SINGULAR] > 0.0,
            obj.position,
        )
        sim.joints = JointState(q_new, v_new)
        sim.ideal = TaskState((o[pk.IDEAL_X], o[pk.IDEAL_X + 1]), (o[pk.IDEAL_XDOT], o[pk.IDEAL_XDOT + 1]))
        sim.near_singular_steps += sample.near_singular
        sim.steps += 1
        sim.t = sim.steps * sim.dt
        return sample
