"""``Simulation.step`` through ``physics.planar_kernel`` where the reading allows it.

The compiled kernel covers the paper's law under every reading of ``[virtual]`` (its module
docstring) and, for a planar arm, the APF and CBF beside it, with a perfect sensor and no contact,
link spheres or further objects; every step checks, by identity, that the simulation's parameters,
sensor and contact are still the ones it was packed for, and repacks (or falls back to the pure
path) when the app swapped one.
"""

from __future__ import annotations

import os

import numpy as np
import pinocchio as pin

from ..physics import avoid_kernel, law_kernel
from ..physics import planar_kernel as pk
from ..physics.ideal import TaskState
from ..physics.plant import JointState
from ..scenario.sensor import PerfectSensor
from .step_sample import StepSample

KERNEL_ENV = "VBIC_DEMO_PURE"  # set (to anything) to run the pure path even with numba installed


def for_robot(robot) -> CompiledStep | None:
    """A CompiledStep for a simulation of ``robot``: the planar kernel for a planar arm with g ≡ 0, the
    general one (``arm_kernel``) for the 3-D arms; None with VBIC_DEMO_PURE set (or no numba)."""
    if os.environ.get(KERNEL_ENV) or not pk.available():
        return None
    if robot.task_dim == 2 and robot.gravity_free:
        return CompiledStep()
    return SpatialStep(robot) if robot.task_dim == 3 else None


class CompiledStep:
    """The kernel's packed parameters for one simulation, and the step that uses them."""

    def __init__(self) -> None:
        self._for: tuple = (None, None, None, None)  # (params, sensor, contact, motion-independent dt)
        self._fits = False
        self.prm: np.ndarray | None = None
        self.kernel = None
        self.x_desired = (0.0, 0.0)
        self.out = np.zeros(pk.OUT_SIZE)
        self.law: law_kernel.Packed | None = None
        self.literal = False
        self.kind, self.other = avoid_kernel.VBIC, np.zeros(3)  # the law (``avoid_kernel.pack``)

    def fits(self, sim) -> bool:
        """True when the kernel computes this simulation's step (cheap: identity checks)."""
        if sim.objects or sim.sight is not None:  # several objects, occlusion: the pure path (one object)
            return False
        key = self._for
        if sim.params is key[0] and sim.sensor is key[1] and sim.contact is key[2]:
            return self._fits
        params = sim.params
        self._for = (params, sim.sensor, sim.contact, sim.dt)
        self._fits = (
            self._takes(params.law.kind)
            and not params.whole_arm.enabled
            and sim.sensor.__class__ is PerfectSensor
            and not sim.contact.enabled
            and sim.substeps == 1
        )
        if self._fits:
            self.kernel = self._kernel()
            self.prm = pk.pack_params(params, sim.robot, sim.q0, sim.dt)
            self.law = law_kernel.Packed(params)
            self.literal = params.law.kind == "vbic" and params.virtual.injection != "eq9"
            self.kind, self.other = avoid_kernel.pack(params)
            self.x_desired = sim.x_desired_world
        return self._fits

    def _takes(self, kind: str) -> bool:
        """The laws this step compiles: the paper's and the APF and CBF beside it (``avoid_kernel``)."""
        return kind in ("vbic", "apf", "cbf")

    def _kernel(self):
        return pk.kernel()

    def step(self, sim):
        """What ``Simulation.step`` does, for a simulation that ``fits`` (the glue kept to plain locals:
        at ~12 µs a step, an import statement or a module attribute per output shows). None where the
        law refused the step (a singular M_e + M_o Q): the caller runs the pure path, which says why."""
        obj = sim.motion.state(sim.t)
        q, v = sim.joints
        qdd, acc, m_inv, jac, tip = sim.robot.free_motion(q, v)
        (p0, p1), (ov0, ov1), (oa0, oa1) = obj
        ideal_x, ideal_xdot = sim.ideal
        n = len(q)
        q_new, v_new, out = np.empty(n), np.empty(n), self.out
        xd0, xd1 = self.x_desired
        law = self.law
        self.kernel(
            q, v, qdd, m_inv, jac, acc.linear, tip.translation,
            p0, p1, ov0, ov1, oa0, oa1, ideal_x[0], ideal_x[1], ideal_xdot[0], ideal_xdot[1], xd0, xd1,
            self.prm, out, q_new, v_new, law.mats, law.gains, law.exact, law.adaptive, self.literal, self.kind,
            self.other,
        )  # fmt: skip
        x0, x1, u0, u1, f0, f1, inside, m0, m1, b0, b1, k0, k1, near, i0, i1, j0, j1, singular = out.tolist()
        if singular:
            return None
        sim.check_speeds((u0, u1), v)
        near = near > 0.0
        position = obj.position
        sample = StepSample(
            sim.t, (x0, x1), position, ideal_x, (f0, f1), inside > 0.0, q, (m0, m1), (b0, b1), (k0, k1), near, position
        )
        sim.joints = JointState(q_new, v_new)
        sim.ideal = TaskState((i0, i1), (j0, j1))
        sim.near_singular_steps += near
        sim.steps += 1
        sim.t = sim.steps * sim.dt
        return sample


class SpatialStep(CompiledStep):
    """The compiled step of a 3-D arm (the Panda: gravity, d = 3) through ``arm_kernel``; fits as the planar
    one (the law of every reading, a perfect sensor, one object, no contact, one plant substep)."""

    def __init__(self, robot) -> None:
        super().__init__()
        d, n = robot.task_dim, robot.nq
        self.rows = np.zeros((9, d))
        self.zero_g = np.zeros(n)
        self.x_desired = (0.0,) * d

    def _takes(self, kind: str) -> bool:
        return kind == "vbic"  # (APF, CBF in 3-D: the pure path, ``physics.laws``)

    def _kernel(self):
        from ..physics import arm_kernel

        return arm_kernel.kernel()

    def fits(self, sim) -> bool:
        return super().fits(sim) and not self.literal  # (eq. 10 literal: presets refuse it in 3-D)

    def step(self, sim):
        """``Simulation.step`` for a 3-D arm that ``fits``; None where the law refused the step."""
        robot = sim.robot
        obj = sim.motion.state(sim.t)
        q, v = sim.joints
        qdd, acc, m_inv, jac, tip = robot.free_motion(q, v)
        g = self.zero_g if robot.gravity_free else pin.computeGeneralizedGravity(robot.model, robot.data, q)
        ideal_x, ideal_xdot = sim.ideal
        law, rows = self.law, self.rows
        task = np.array((obj.position, obj.velocity, obj.acceleration, ideal_x, ideal_xdot, self.x_desired))
        joints = np.empty((2, len(q)))
        self.kernel(
            q, v, qdd, m_inv, jac, acc.linear, tip.translation, g, task, self.prm, law.mats, law.gains,
            law.exact, law.adaptive, rows, joints,
        )  # fmt: skip
        x, xdot, f_o, m_d, b_d, k_d, xi_new, xv_new, (inside, near, singular) = (tuple(r) for r in rows.tolist())
        if singular:
            return None
        sim.check_speeds(xdot, v)
        near = near > 0.0
        position = obj.position
        sample = StepSample(sim.t, x, position, ideal_x, f_o, inside > 0.0, q, m_d, b_d, k_d, near, position)
        sim.joints = JointState(joints[0], joints[1])
        sim.ideal = TaskState(xi_new, xv_new)
        sim.near_singular_steps += near
        sim.steps += 1
        sim.t = sim.steps * sim.dt
        return sample
