"""An arm loaded from ``robots/<name>.urdf`` (or a package's URDF) with Pinocchio.

The URDF carries links, inertias and joint friction (``<dynamics damping>``);
``robots/<name>.toml`` carries the tip frame, the paper's initial posture, the task
dimension d (2: the planar arms, X = (x, y); 3: the Panda, X = (x, y, z)) and the
joints locked at 0 (``pin.buildReducedModel``: the Panda's fingers).
Pinocchio's ABA ignores URDF damping, so friction is applied here, by the
plant (``forward_dynamics``) and in the model the controller compensates
(``task_dynamics``: ``h`` includes it, eq. 1 and 5).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from ..exceptions import RobotError
from ..mat2 import Vec2
from ..scenario import resources
from ..scenario.resources import robot_names

_WORLD = pin.LOCAL_WORLD_ALIGNED


class TaskDynamics(NamedTuple):
    """Everything the control law needs at one state (world frame; d = 2: plane x-y, d = 3: space).

    x_ee_world:  X, end-point position, m (d floats)
    xdot_ee_world: Ẋ = J θ̇, m/s
    jac:         J, task Jacobian ∂X/∂θ (d, n)
    jdot_qdot:   J̇ θ̇, end-point acceleration at θ̈ = 0, m/s²
    m_inv:       M(θ)⁻¹ (n, n)
    h:           Coriolis/centrifugal + joint friction torque, N m (n,)  (eq. 1)
    g:           gravity torque, N m (n,); None for an arm in the horizontal plane (g ≡ 0)
    """

    x_ee_world: Vec2
    xdot_ee_world: Vec2
    jac: np.ndarray
    jdot_qdot: Vec2
    m_inv: np.ndarray
    h: np.ndarray
    g: np.ndarray | None


class FreeMotion(NamedTuple):
    """The arm at (θ, θ̇) under τ = 0 (world frame; g ≡ 0 arms, no friction in it). Views into the
    robot's Pinocchio data: valid until its next Pinocchio call.

    qdd:   θ̈_h = −M⁻¹ n(θ, θ̇) (n,);  acc: the tip's classical acceleration J θ̈_h + J̇ θ̇ (a pin.Motion:
           its ``.linear`` is a view that lives as long as it does)
    m_inv: M⁻¹ (n, n);  jac: the tip's frame Jacobian (6, n);  tip: its placement (a pin.SE3: X is
           ``.translation``, a view that lives as long as it does)
    """

    qdd: np.ndarray
    acc: pin.Motion
    m_inv: np.ndarray
    jac: np.ndarray
    tip: pin.SE3


BodyPose = tuple[str, tuple[float, float, float], float, "tuple[float, float, float, float] | None"]


@dataclass(frozen=True)
class LinkPose:
    """Pose of one body for drawing: world position (3,), rotation about z (rad; a planar arm's
    whole rotation) and the full rotation as a unit quaternion (w, x, y, z) (4,) (arrays, or the
    plain floats of a snapshot's ``body_pose_tuples``)."""

    name: str
    position: np.ndarray | tuple[float, ...]
    yaw: float
    wxyz: np.ndarray | tuple[float, ...] | None = None


class Robot:
    """Pinocchio model + data of one arm. Not thread-safe: one per simulation."""

    def __init__(self, name: str) -> None:
        if name not in robot_names():
            raise RobotError(f"unknown robot '{name}' (have: {', '.join(robot_names())})")
        self.name = name
        meta = resources.robot(name)  # RobotError naming the file and key
        self.urdf_path = meta.urdf
        try:
            self.model = pin.buildModelFromUrdf(str(self.urdf_path))
        except (ValueError, RuntimeError) as err:
            raise RobotError(f"{name}.urdf: Pinocchio cannot build it ({str(err).splitlines()[0]})") from None
        if meta.locked:  # the reduced model: these joints held at 0
            locked = [self.model.getJointId(joint) for joint in meta.locked]
            self.model = pin.buildReducedModel(self.model, locked, pin.neutral(self.model))
        self.task_dim: int = meta.task_dim
        self.package_dirs = meta.package_dirs  # where the URDF's package:// meshes resolve
        self.data = self.model.createData()
        self.nq: int = self.model.nq
        if not self.model.existFrame(meta.tip_frame) or self.nq != len(meta.q0):
            raise RobotError(
                f"{name}.urdf: Pinocchio reads nq = {self.nq}, frame '{meta.tip_frame}' "
                f"{'found' if self.model.existFrame(meta.tip_frame) else 'missing'}; "
                f"{name}.toml has {len(meta.q0)} q0 entries"
            )
        self.tip_frame_id: int = self.model.getFrameId(meta.tip_frame)
        self.tip_frame_name: str = meta.tip_frame
        self.q0 = np.array(meta.q0, dtype=float)
        self.friction = np.array(self.model.damping, dtype=float)  # N m s/rad
        self.has_friction = bool(np.any(self.friction))
        self._zero = np.zeros(self.nq)
        self._body_frames = [(i, f.name) for i, f in enumerate(self.model.frames) if f.type == pin.FrameType.BODY]
        self.reach: float = self._reach()
        self.gravity_free = self._gravity_free()
        if self.task_dim == 3:  # the spatial task: X, Ẋ, J with z (bound once; the planar methods stay lean)
            self.tip_position, self.tip_jacobian = self._tip_position_3d, self._tip_jacobian_3d
            self.task_dynamics = self._task_dynamics_3d

    def _gravity_free(self) -> bool:
        """True when gravity does no work on the joints (every axis along gravity: g(θ) ≡ 0)."""
        rng = np.random.default_rng(0)
        return all(
            np.allclose(pin.computeGeneralizedGravity(self.model, self.data, q), 0.0, atol=1e-12)
            for q in rng.uniform(-np.pi, np.pi, (8, self.nq))
        )

    def _reach(self) -> float:
        """Sum of the link lengths from the first joint to the tip (in the plane for d = 2), m."""
        d = self.task_dim
        placements = [self.model.jointPlacements[j].translation for j in range(2, self.model.njoints)]
        tip = self.model.frames[self.tip_frame_id].placement.translation
        if self.model.frames[self.tip_frame_id].parentJoint != self.model.njoints - 1:  # a frame on an earlier joint
            pin.framesForwardKinematics(self.model, self.data, self.q0)
            tip = self.data.oMi[-1].actInv(self.data.oMf[self.tip_frame_id]).translation
        return float(sum(np.linalg.norm(p[:d]) for p in placements) + np.linalg.norm(tip[:d]))

    def tip_position(self, q: np.ndarray) -> Vec2:
        """X(θ), m."""
        pin.forwardKinematics(self.model, self.data, q)
        x = pin.updateFramePlacement(self.model, self.data, self.tip_frame_id).translation
        return (float(x[0]), float(x[1]))

    def task_dynamics(self, q: np.ndarray, v: np.ndarray) -> TaskDynamics:
        """Evaluate eq. 1's terms and the end-point kinematics at (θ, θ̇)."""
        model, data, fid = self.model, self.data, self.tip_frame_id
        pin.forwardKinematics(model, data, q, v, self._zero)
        x = pin.updateFramePlacement(model, data, fid).translation.tolist()
        xdot = pin.getFrameVelocity(model, data, fid, _WORLD).linear.tolist()
        jdot_qdot = pin.getFrameClassicalAcceleration(model, data, fid, _WORLD).linear.tolist()
        jac = pin.computeFrameJacobian(model, data, q, fid, _WORLD)[:2]
        m_inv, h, g = self._joint_terms(q, v)
        return TaskDynamics((x[0], x[1]), (xdot[0], xdot[1]), jac, (jdot_qdot[0], jdot_qdot[1]), m_inv, h, g)

    def _joint_terms(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """M(θ)⁻¹, h (Coriolis/centrifugal + friction) and g(θ) (None when gravity does no work), eq. 1."""
        model, data = self.model, self.data
        m_inv = pin.computeMinverse(model, data, q)
        h = pin.nonLinearEffects(model, data, q, v)  # C θ̇ + g
        g = None
        if not self.gravity_free:
            g = pin.computeGeneralizedGravity(model, data, q)
            h = h - g
        if self.has_friction:
            h = h + self.friction * v
        return m_inv, h, g

    def _tip_position_3d(self, q: np.ndarray) -> tuple[float, float, float]:
        pin.forwardKinematics(self.model, self.data, q)
        return tuple(pin.updateFramePlacement(self.model, self.data, self.tip_frame_id).translation.tolist())

    def _task_dynamics_3d(self, q: np.ndarray, v: np.ndarray) -> TaskDynamics:
        """``task_dynamics`` for d = 3: X, Ẋ, J̇θ̇ with z, J (3, n); g(θ) as its own term (eqs. 3-5)."""
        model, data, fid = self.model, self.data, self.tip_frame_id
        pin.forwardKinematics(model, data, q, v, self._zero)
        x = tuple(pin.updateFramePlacement(model, data, fid).translation.tolist())
        xdot = tuple(pin.getFrameVelocity(model, data, fid, _WORLD).linear.tolist())
        jdot_qdot = tuple(pin.getFrameClassicalAcceleration(model, data, fid, _WORLD).linear.tolist())
        jac = pin.computeFrameJacobian(model, data, q, fid, _WORLD)[:3]
        return TaskDynamics(x, xdot, jac, jdot_qdot, *self._joint_terms(q, v))

    def _tip_jacobian_3d(self, q: np.ndarray) -> tuple[tuple[float, float, float], np.ndarray]:
        jac = pin.computeFrameJacobian(self.model, self.data, q, self.tip_frame_id, _WORLD)[:3]
        return tuple(self.data.oMf[self.tip_frame_id].translation.tolist()), jac

    def free_motion(self, q: np.ndarray, v: np.ndarray) -> FreeMotion:
        """The Pinocchio calls of a compiled step (``planar_kernel``): ABA at τ = 0, its tip acceleration."""
        model, data, fid = self.model, self.data, self.tip_frame_id
        jac = pin.computeFrameJacobian(model, data, q, fid, _WORLD)  # first: it places the joints (oMi)
        qdd = pin.aba(model, data, q, v, self._zero)
        acc = pin.getFrameClassicalAcceleration(model, data, fid, _WORLD)  # (reads oMi for the axes)
        m_inv = pin.computeMinverse(model, data, q)
        tip = pin.updateFramePlacement(model, data, fid)  # (a copy: 4x cheaper than reading data.oMf[fid])
        return FreeMotion(qdd, acc, m_inv, jac, tip)

    def tip_jacobian(self, q: np.ndarray) -> tuple[Vec2, np.ndarray]:
        """X(θ), m, and the task Jacobian J (2, n) in one pass (the contact's substeps)."""
        jac = pin.computeFrameJacobian(self.model, self.data, q, self.tip_frame_id, _WORLD)[:2]
        x = self.data.oMf[self.tip_frame_id].translation
        return (float(x[0]), float(x[1])), jac

    def forward_dynamics(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """θ̈ from eq. 1 with joint friction: M θ̈ = τ − h − g (ABA)."""
        return pin.aba(self.model, self.data, q, v, tau - self.friction * v if self.has_friction else tau)

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        return pin.crba(self.model, self.data, q).copy()

    def body_poses(self, q: np.ndarray) -> list[LinkPose]:
        """World pose of every URDF link (body frame), base to tip, for drawing (the locked fingers too)."""
        return [
            LinkPose(name, np.array(position), yaw, np.array(wxyz))
            for name, position, yaw, wxyz in self.body_pose_tuples(q, rotations=True)
        ]

    def body_pose_tuples(self, q: np.ndarray, rotations: bool) -> list[BodyPose]:
        """``body_poses`` as plain floats, what a snapshot carries: (name, (x, y, z), yaw, (w, x, y, z) or,
        without ``rotations``, None: a planar arm's links turn about z by their yaw alone). yaw =
        atan2(R₁₀, R₀₀) = atan2(2(wz + xy), 1 − 2(y² + z²)). 6x cheaper than building ``LinkPose`` arrays
        (~10 µs for the planar arms: a worker makes one per frame of each of its tabs)."""
        pin.framesForwardKinematics(self.model, self.data, q)
        oMf, poses = self.data.oMf, []
        for frame_id, name in self._body_frames:
            x, y, z, qx, qy, qz, qw = pin.SE3ToXYZQUAT(oMf[frame_id]).tolist()
            yaw = math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
            poses.append((name, (x, y, z), yaw, (qw, qx, qy, qz) if rotations else None))
        return poses
