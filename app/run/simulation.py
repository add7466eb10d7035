"""One simulated run: object → sensor → controller → plant, and the ideal X_v alongside.

``Simulation`` owns the mutable state; everything it calls is a pure function
(``control_torque``, ``plant_step``, ``ideal_step``) or a motion/sensor object.
Callers may swap ``params`` or ``motion`` between steps (the web app's sliders).

X_v is eq. 9 against the *true* object (the designed impedance with a perfect
sensor), so e = X − X_v shows what a camera (``[sensor]``) does to the law.
"""

from __future__ import annotations

import math

import numpy as np

from ..exceptions import DivergenceError, ParameterError, SingularInertiaError
from ..mat2 import ZERO2, Vec2, diag
from ..physics.contact import ContactLoad, contact_force, lightest_task_inertia, near, substeps_for
from ..physics.controller import control_torque
from ..physics.controller_nd import control_torque_nd
from ..physics.ideal import TaskState, ideal_step, ideal_step_nd
from ..physics.plant import JointState, plant_step
from ..physics.robot import Robot
from ..physics.several import inside_flags
from ..physics.whole_arm import LinkSpheres, link_spheres, locate
from ..scenario.contact import CONTACT_OFF, ContactParams
from ..scenario.objects import Motion, ObjectState, at_rest
from ..scenario.params import ControlParams
from ..scenario.sensor import ObjectSensor, PerfectSensor, seen_position
from ..scenario.whole_arm import check_robot
from . import compiled_step
from .analysis import Cause, Concern, readout
from .line_of_sight import Sight
from .object_tracks import ObjectTrack, SummedLoad, join_link_spheres
from .step_sample import ObjectSample, StepSample

MAX_JOINT_SPEED = 100.0  # rad/s: beyond this a run is called diverged
MAX_TASK_SPEED = 100.0  # m/s: likewise for |Ẋ| + |Ẋ_v| (1-norms)
PLANT_DT_MAX = 0.001  # s: the plant substeps a longer control period to at most this


class Simulation:
    """The arm, an object motion and a sensor under one set of control parameters."""

    def __init__(
        self,
        robot: Robot,
        params: ControlParams,
        motion: Motion,
        dt: float = 0.001,
        q0: np.ndarray | None = None,
        sensor: ObjectSensor | None = None,
        contact: ContactParams = CONTACT_OFF,
        objects: tuple[ObjectTrack, ...] = (),
        sight: Sight | None = None,
    ) -> None:
        self.robot, self.params, self.motion = robot, params, motion
        self.objects = tuple(objects)  # objects 1 … n (the pure path steps them: the kernel has one)
        self.sight = sight  # the camera's line of sight (None: it sees every object)
        self.sensor_origin = None  # where the sensor is, world, m (set by ``factory``; a swapped sensor's ``place``)
        self._no_force = ZERO2 if robot.task_dim == 2 else (0.0,) * robot.task_dim  # F_ext without contact
        if robot.task_dim == 2:  # the planar fast path (scalars), or the general one for any d (numpy)
            self._control, self._ideal, self._diag = control_torque, ideal_step, diag
        else:
            self._control, self._ideal, self._diag = control_torque_nd, ideal_step_nd, _diag_nd
            if contact.enabled:
                _refuse_contact(robot)
        self.dt = dt
        self.substeps = max(1, math.ceil(dt / PLANT_DT_MAX - 1e-9))
        self.sensor: ObjectSensor = sensor or PerfectSensor()
        self.q0 = robot.q0.copy() if q0 is None else np.array(q0, dtype=float)
        self.x0_world: Vec2 = robot.tip_position(self.q0)
        self.contact = contact  # the object's body; may be swapped between steps
        self._x_d_for: ControlParams | None = None
        self._points_for: tuple[str, ...] | None = None  # whole_arm.points the located points are for
        self.compiled = compiled_step.for_robot(robot)  # the compiled step (None: pure)
        self.reset()

    @property
    def x_desired_world(self) -> Vec2:
        """X_d = X(0) + the preset's offset, m (cached per parameter set)."""
        if self._x_d_for is not self.params:
            offset = self.params.endpoint.x_desired_offset
            self._x_d = tuple(float(x) + float(o) for x, o in zip(self.x0_world, offset))
            self._x_d_for = self.params
        return self._x_d

    def reset(self) -> None:
        self.t = 0.0
        self.steps = 0
        self.joints = JointState(self.q0.copy(), np.zeros(self.robot.nq))
        self.ideal = TaskState(self.x0_world, (0.0,) * self.robot.task_dim)
        self.near_singular_steps = 0
        self.contact_peak = 0.0  # largest |F_c| of the current (or last) contact, N, over substeps
        self.contact_run_peak = 0.0  # largest |F_c| since the reset, N (the first bump of several may be the largest)
        self._touching = False
        self.sensor.reset()
        for track in self.objects:
            track.sensor.reset()
        if self.sight is not None:
            self.sight.reset()

    def step(self) -> StepSample:
        """One control period: measure, control, integrate the arm and X_v."""
        if self.compiled is not None and self.compiled.fits(self):
            sample = self.compiled.step(self)
            if sample is not None:  # (None: the law refused the step; the pure path raises the error naming it)
                return sample
        params, dt, x_d = self.params, self.dt, self.x_desired_world
        obj_true = self.motion.state(self.t)
        q, v = self.joints
        dyn = self.robot.task_dynamics(q, v)
        self.check_speeds(dyn.xdot_ee_world, v)
        obj_seen = self.sensor.measure(obj_true, self.t, dyn.x_ee_world, dyn.xdot_ee_world)
        trues = tuple(track.motion.state(self.t) for track in self.objects)
        seens = tuple(
            track.sensor.measure(true, self.t, dyn.x_ee_world, dyn.xdot_ee_world)
            for track, true in zip(self.objects, trues)
        )
        flags, law_objs, ideal_objs, shown = None, (obj_seen, *seens), (obj_true, *trues), obj_seen
        if self.sight is not None:  # a hidden object counts for nothing: a state far outside the sphere
            flags = self.sight.flags(self.robot, q, tuple(o.position for o in ideal_objs))
            kept = self.sight.keep(self.t, flags, law_objs)
            far = _far(dyn.x_ee_world)
            shown = obj_seen if kept[0] is None else kept[0]
            law_objs = tuple(far if state is None else state for state in kept)
            ideal_objs = tuple(state if seen else far for state, seen in zip(ideal_objs, flags))
        f_ext, load, substeps = self._no_force, None, self.substeps
        if self.contact.enabled:
            f_ext, load, substeps = self._contact(dyn, obj_true, trues)
        try:
            links = self._link_spheres(q, v, law_objs) if params.whole_arm.enabled else None
            tau_links = None if links is None else links.tau
            nullspace = params.whole_arm.priority == "nullspace"
            out = self._control(dyn, q, v, x_d, self.q0, law_objs[0], params, f_ext, tau_links, nullspace, law_objs[1:])
            ideal = self._ideal(self.ideal, x_d, ideal_objs[0], params, dt, self.substeps, f_ext, ideal_objs[1:])
        except SingularInertiaError as err:
            t = self.t
            self.reset()
            raise DivergenceError(t, Concern(Cause.SINGULAR_INERTIA, str(err))) from None
        contact = out.task.contact
        inside, extra, seen = contact.inside, (), True if flags is None else flags[0]
        if seens:
            x_ee, forces = dyn.x_ee_world, out.task.forces
            ins = inside_flags(x_ee, law_objs, params.virtual.r)
            inside = ins[0]
            sights = (True,) * len(seens) if flags is None else flags[1:]
            extra = tuple(
                ObjectSample(true.position, seen_position(seen, x_ee), flag, sight, force)
                for true, seen, flag, sight, force in zip(trues, seens, ins[1:], sights, forces[1:])
            )
        sample = StepSample(
            self.t,
            dyn.x_ee_world,
            obj_true.position,
            self.ideal.x,
            out.task.f_virtual,
            inside,
            q,
            self._diag(contact.M),
            self._diag(contact.B),
            self._diag(contact.K),
            out.near_singular,
            seen_position(shown, dyn.x_ee_world),
            f_ext,
            links,
            extra,
            seen,
        )
        self.joints = plant_step(self.robot, self.joints, out.tau, dt, substeps, load=load)
        self.ideal = ideal
        if load is not None:
            self._track_peak(load.peak)
        self.near_singular_steps += out.near_singular
        self.steps += 1
        self.t = self.steps * dt
        return sample

    def _contact(self, dyn, obj, others=()) -> tuple[Vec2, ContactLoad | None, int]:
        """F_ext = F_c now (an ideal force sensor; summed over every object), and the plant's contact
        load and substeps near contact."""
        cp, x, xdot = self.contact, dyn.x_ee_world, dyn.xdot_ee_world
        if len(x) != 2:  # swapped in after construction (the check in __init__ saw it off)
            _refuse_contact(self.robot)
        f_ext = contact_force(x, xdot, obj.position, obj.velocity, cp).force
        for other in others:
            fx, fy = contact_force(x, xdot, other.position, other.velocity, cp).force
            f_ext = (f_ext[0] + fx, f_ext[1] + fy)
        if not any(near(x, xdot, o.position, o.velocity, cp, self.dt) for o in (obj, *others)):
            self._touching = False
            return f_ext, None, self.substeps
        a, b, c, d = self.params.me  # λ_min of M_e's symmetric part: eq. 9 makes the end-point that light
        me_min = 0.5 * (a + d) - math.hypot(0.5 * (a - d), 0.5 * (b + c))
        mass = min(lightest_task_inertia(dyn.jac, dyn.m_inv), me_min)
        substeps = max(self.substeps, substeps_for(cp, mass, self.dt))
        load = ContactLoad(self.robot, self.motion, self.t, cp)
        if others:
            motions = (self.motion, *(track.motion for track in self.objects))
            load = SummedLoad([ContactLoad(self.robot, m, self.t, cp) for m in motions])
        return f_ext, load, substeps

    def _track_peak(self, peak: float) -> None:
        """``contact_peak``: the largest |F_c| since the balls last came into touch; ``contact_run_peak``:
        since the reset."""
        if peak > 0.0 and not self._touching:
            self.contact_peak = 0.0
        self._touching = peak > 0.0
        self.contact_peak = max(self.contact_peak, peak)
        self.contact_run_peak = max(self.contact_run_peak, peak)

    def _link_spheres(self, q: np.ndarray, v: np.ndarray, seens: tuple) -> LinkSpheres:
        """The link spheres' forces and τ against every object (points located once per ``whole_arm.points``)."""
        whole_arm = self.params.whole_arm
        if self._points_for != whole_arm.points:
            self._located = locate(self.robot, check_robot(self.robot.name, whole_arm))
            self._points_for = whole_arm.points
        parts = [link_spheres(self.robot, self._located, q, v, seen, whole_arm) for seen in seens]
        return parts[0] if len(parts) == 1 else join_link_spheres(parts)

    def check_speeds(self, xdot_ee: Vec2, v: np.ndarray) -> None:
        """Raise DivergenceError before anything non-finite is published; reset to rest at X_d.

        Checked every step on floats already at hand (end-point and X_v speeds; NaN fails
        the comparisons), and on the joint speeds every 64th step (null-space runaway).
        """
        ideal_xdot = self.ideal.xdot
        speed = abs(xdot_ee[0]) + abs(xdot_ee[1]) + abs(ideal_xdot[0]) + abs(ideal_xdot[1])
        if len(xdot_ee) > 2:
            speed += abs(xdot_ee[2]) + abs(ideal_xdot[2])
        if speed < MAX_TASK_SPEED and (self.steps & 63 or float(np.dot(v, v)) < MAX_JOINT_SPEED**2):
            return
        seen = Cause.RUNAWAY if math.isfinite(speed) and np.isfinite(v).all() else Cause.NON_FINITE
        t, cause = self.t, self.diagnose(seen)
        self.reset()
        raise DivergenceError(t, cause)

    def check_finite(self, sample: StepSample) -> None:
        """DivergenceError (and reset) if the state after the last step, or its force, is not finite.

        Once per rendered frame (not per step): ``check_speeds`` finds NaN only at the next step, and a
        paused session (single steps) would draw the state before that.
        """
        q, v = self.joints
        x, xdot = self.ideal.x, self.ideal.xdot
        f = sample.f_virtual
        if np.isfinite(q).all() and np.isfinite(v).all() and math.isfinite(sum(x) + sum(xdot) + sum(f)):
            return
        t, cause = self.t, self.diagnose(Cause.NON_FINITE)
        self.reset()
        raise DivergenceError(t, cause)

    def diagnose(self, seen: Cause = Cause.RUNAWAY) -> Concern:
        """The likely cause of a blow-up: the first of eq. 14's concerns, else what the run saw."""
        concerns = readout(self.params, self.dt).concerns
        if concerns:
            return concerns[0]
        if seen is Cause.NON_FINITE:
            return Concern(seen, "the state became non-finite (a parameter too large for double precision?)")
        return Concern(
            seen, f"joint speed above {MAX_JOINT_SPEED:g} rad/s (the arm was driven through a singular posture?)"
        )


def _far(x) -> ObjectState:
    """An object at rest 1 km from X along x: outside every sphere, so it adds no force (a hidden object)."""
    return at_rest((x[0] + 1e3, *x[1:]))


def _refuse_contact(robot: Robot) -> None:
    raise ParameterError("contact.enabled", f"contact is planar only (robot '{robot.name}' works in 3-D)")


def _diag_nd(m) -> tuple[float, ...]:
    """The diagonal of a (d, d) array, as floats."""
    return tuple(m.diagonal().tolist())
