"""Link spheres (the paper's ref. [15]): eqs. 6-8 on points of the arm, mapped by J_kᵀ.

For each sphere-carrying point P_k (``scenario.whole_arm``), with the object X_o:

    X_r,k = X_o − P_k,  dX_o,k = X_r,k − r a_k                          (6-7)
    F_k   = B (Ẋ_o − J_k θ̇) + K dX_o,k   if |X_r,k| < r, else 0         (8, no M)
    τ_links = Σ_k J_kᵀ F_k

J_k = ∂P_k/∂θ (2, n) is the point's Jacobian: Pinocchio's joint Jacobian of
the link's joint, shifted to the point (v_P = v_O + ω × (P − O)). The controller
projects τ_links by (I − Jᵀ J̄ᵀ) ("nullspace": J M⁻¹ (I − Jᵀ J̄ᵀ) = 0, so the
end-point keeps eq. 9 exactly) or adds it as it is ("sum": the end-point
acceleration changes by J M⁻¹ τ_links).

``clearance``: distance from the LED to the nearest point of the measured links,
links 1..n−1 (from the base to the last joint; the last link ends at the
end-point, which has its own sphere) and any other link carrying a point
past its joint ("link4:0.5"; "joint4", link 4's origin, is also link 3's end).
"""

from __future__ import annotations

import math
import os
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from ..mat2 import Vec2
from ..scenario.objects import ObjectState
from ..scenario.whole_arm import ArmPoint, WholeArm, chain
from .robot import Robot

_WORLD = pin.LOCAL_WORLD_ALIGNED


class PointModel(NamedTuple):
    """An ArmPoint located on the Pinocchio model: P = oMi[joint_id] · offset."""

    joint_id: int
    offset: np.ndarray  # (3,), in the joint's frame, m


class LinkSpheres(NamedTuple):
    """The link spheres at one instant.

    positions: P_k, world, m;  inside: |X_o − P_k| < r
    forces:    F_k on each point, N (0 outside)
    tau:       Σ J_kᵀ F_k, N m (n,); None when the object is in no sphere
    """

    positions: tuple[Vec2, ...]
    inside: tuple[bool, ...]
    forces: tuple[Vec2, ...]
    tau: np.ndarray | None


def link_joints(robot: Robot) -> tuple[int, ...]:
    """Pinocchio joint id of each link 1..n (the joint the link hangs on), by the URDF's names."""
    return tuple(robot.model.getJointId(name) for name in chain(robot.name).joints)


def link_vector(robot: Robot, link: int) -> np.ndarray:
    """Link ``link`` (1-based) from its joint to the next joint or, for the last, the tip; in its joint's frame."""
    ids = link_joints(robot)
    if link < len(ids):
        return robot.model.jointPlacements[ids[link]].translation.copy()
    return robot.model.frames[robot.tip_frame_id].placement.translation.copy()


def locate(robot: Robot, points: tuple[ArmPoint, ...]) -> tuple[PointModel, ...]:
    ids = link_joints(robot)
    return tuple(PointModel(ids[p.link - 1], p.fraction * link_vector(robot, p.link)) for p in points)


def point_positions(robot: Robot, located: tuple[PointModel, ...]) -> tuple[Vec2, ...]:
    """P_k from the kinematics in ``robot.data`` (after ``pin.forwardKinematics`` at θ)."""
    out = []
    for joint_id, offset in located:
        pose = robot.data.oMi[joint_id]
        p = pose.translation + pose.rotation @ offset if offset.any() else pose.translation
        out.append((float(p[0]), float(p[1])))
    return tuple(out)


def point_jacobian(robot: Robot, point: PointModel, position: Vec2) -> np.ndarray:
    """J_k (2, n) after ``pin.computeJointJacobians``: J_O shifted by ω × (P − O)."""
    jac = pin.getJointJacobian(robot.model, robot.data, point.joint_id, _WORLD)
    o = robot.data.oMi[point.joint_id].translation
    dx, dy, dz = position[0] - o[0], position[1] - o[1], -float(o[2])
    jx = jac[0] + dz * jac[4] - dy * jac[5]  # (ω × d)_x = ω_y d_z − ω_z d_y
    jy = jac[1] + dx * jac[5] - dz * jac[3]  # (ω × d)_y = ω_z d_x − ω_x d_z
    return np.stack((jx, jy))


def link_spheres(
    robot: Robot, located: tuple[PointModel, ...], q: np.ndarray, v: np.ndarray, obj: ObjectState, params: WholeArm
) -> LinkSpheres:
    """Eqs. 6-8 (B, K) at every point and τ_links = Σ J_kᵀ F_k.

    The Jacobians are computed only when the object is inside some sphere.
    """
    pin.forwardKinematics(robot.model, robot.data, q)
    positions = point_positions(robot, located)
    r, (ox, oy), (ovx, ovy) = params.r, obj.position, obj.velocity
    inside, forces, tau = [], [], None
    b, k = params.b, params.k
    for point, (px, py) in zip(located, positions):
        rx, ry = ox - px, oy - py
        dist = math.hypot(rx, ry)
        if dist >= r:
            inside.append(False)
            forces.append((0.0, 0.0))
            continue
        if tau is None:
            pin.computeJointJacobians(robot.model, robot.data, q)
            tau = np.zeros(robot.nq)
        jac = point_jacobian(robot, point, (px, py))
        vx, vy = np.dot(jac, v).tolist()
        scale = 1.0 - r / dist if dist > 0.0 else 0.0  # dX_o = X_r − r a (a = 0 at the centre)
        dx, dy = rx * scale, ry * scale
        wx, wy = ovx - vx, ovy - vy  # Ẋ_o − Ṗ_k
        fx = b[0] * wx + b[1] * wy + k[0] * dx + k[1] * dy
        fy = b[2] * wx + b[3] * wy + k[2] * dx + k[3] * dy
        tau += fx * jac[0] + fy * jac[1]
        inside.append(True)
        forces.append((fx, fy))
    return LinkSpheres(positions, tuple(inside), tuple(forces), tau)


def measured_links(n_links: int, points: tuple[ArmPoint, ...]) -> tuple[int, ...]:
    """Links (1-based) the clearance is measured to: 1..n−1 and any link carrying a point past its joint."""
    return tuple(sorted(set(range(1, n_links)) | {p.link for p in points if p.fraction > 0.0}))


def chain_positions(robot: Robot, q: np.ndarray) -> np.ndarray:
    """Joint origins of links 1..n and the tip, world x-y (x-y-z for a 3-D task), m ((n + 1, d))."""
    pin.forwardKinematics(robot.model, robot.data, q)
    d = robot.task_dim
    out = [robot.data.oMi[j].translation[:d] for j in link_joints(robot)]
    out.append(pin.updateFramePlacement(robot.model, robot.data, robot.tip_frame_id).translation[:d])
    return np.array(out)


def clearance(chain_xy: np.ndarray, links: tuple[int, ...], x_obj) -> float:
    """min over ``links`` of the distance from X_o to the segment chain_xy[i−1] → chain_xy[i], m: with
    d = P_i − P_{i−1}, w = X_o − P_{i−1} and s = clip(w·d / d·d, 0, 1), |w − s d| (a few links: plain
    floats, a fifth of numpy's cost on these short rows; ``clearance_series`` vectorizes over a run)."""
    chain = chain_xy.tolist() if isinstance(chain_xy, np.ndarray) else chain_xy
    obj = [float(c) for c in x_obj]
    best = math.inf
    for i in links:
        a, b = chain[i - 1], chain[i]
        d = [q - p for p, q in zip(a, b)]
        w = [o - p for p, o in zip(a, obj)]
        s = min(1.0, max(0.0, sum(x * y for x, y in zip(w, d)) / max(sum(x * x for x in d), 1e-300)))
        best = min(best, math.sqrt(sum((x - s * y) ** 2 for x, y in zip(w, d))))
    return best


def clearance_series(robot: Robot, q_rows: np.ndarray, obj_rows: np.ndarray, links: tuple[int, ...]) -> np.ndarray:
    """``clearance`` at every row of a run (θ rows (N, n), X_o rows (N, d)), m; the distances vectorized over
    rows (a 3-D arm's joint origins by one forward kinematics per row, a planar chain's in closed form)."""
    chains = _planar_chains(robot, q_rows)
    if chains is None:  # a spatial arm: its compiled chain (``chain_kernel``) if it packs as one
        chains = _compiled_chains(robot, q_rows)
    if chains is None:  # not a chain of revolute joints: one Pinocchio FK per row
        chains = np.array([chain_positions(robot, q) for q in q_rows]).reshape(len(q_rows), -1, robot.task_dim)
    idx = np.array(links)
    a, d = chains[:, idx - 1], chains[:, idx] - chains[:, idx - 1]  # (N, L, d): segment starts, vectors
    w = obj_rows[:, None, :] - a
    s = np.clip(np.einsum("nlj,nlj->nl", w, d) / np.maximum(np.einsum("nlj,nlj->nl", d, d), 1e-300), 0.0, 1.0)
    gap = w - s[..., None] * d
    return np.min(np.sqrt(np.einsum("nlj,nlj->nl", gap, gap)), axis=1)


def _compiled_chains(robot: Robot, q_rows: np.ndarray) -> np.ndarray | None:
    """Joint origins and tip for every row ((N, n + 1, d)) by ``chain_kernel``'s compiled kinematics, or None
    (numba absent or ``VBIC_DEMO_PURE`` set, the arm not a serial revolute chain, links not joints 1 … n)."""
    from . import chain_kernel, planar_kernel

    if os.environ.get("VBIC_DEMO_PURE") or not planar_kernel.available():
        return None
    chain = chain_kernel.pack(robot)
    if chain is None or link_joints(robot) != tuple(range(1, robot.nq + 1)):
        return None
    return chain_kernel.chain_origins(chain, q_rows)[:, :, : robot.task_dim]


def _planar_chains(robot: Robot, q_rows: np.ndarray) -> np.ndarray | None:
    """Joint origins and tip for every row ((N, n + 1, 2)) of a planar arm, or None if it is not one.

    P_1 = its placement; P_{i+1} = P_i + R(θ_1 + … + θ_i) l_i with l_i link i's vector (``link_vector``).
    """
    model, ids = robot.model, link_joints(robot)
    placements = [model.jointPlacements[j] for j in ids]
    if any(model.joints[j].shortname() != "JointModelRZ" for j in ids) or not all(
        np.allclose(p.rotation, np.eye(3)) for p in placements[1:]
    ):
        return None
    phi = np.cumsum(q_rows, axis=1) + math.atan2(placements[0].rotation[1, 0], placements[0].rotation[0, 0])
    c, s = np.cos(phi), np.sin(phi)
    out = np.empty((len(q_rows), len(ids) + 1, 2))
    out[:, 0] = placements[0].translation[:2]
    for i in range(len(ids)):
        lx, ly = link_vector(robot, i + 1)[:2]
        out[:, i + 1, 0] = out[:, i, 0] + c[:, i] * lx - s[:, i] * ly
        out[:, i + 1, 1] = out[:, i, 1] + s[:, i] * lx + c[:, i] * ly
    return out
