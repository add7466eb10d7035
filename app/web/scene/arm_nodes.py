"""The arm in the scene: one frame per URDF link carrying that link's visuals, nested as the URDF's tree.

``add_arm`` creates a frame per link with visuals, its boxes and cylinders (planar arms) or its
mesh parts (the Panda: ``meshes.link_meshes``, loaded once per process and shared by every tab),
each frame the child of its nearest ancestor link's (``/arm/base/link1/link2/…``). A frame then
gives each link its pose *relative to that parent* (``relative_pose``): for a revolute chain the
relative position never changes, so it is sent once, and a moving link costs one orientation
message per frame instead of a position and an orientation (the 30-tab publishing cost).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import viser
from viser import transforms as tf

from ...physics.robot import LinkPose
from .meshes import link_meshes, rpy_matrix
from .urdf_visuals import link_parents, link_visuals

__all__ = ["POSITION_QUANTUM", "ROTATION_QUANTUM", "add_arm", "body_parents", "pose_wxyz", "relative_pose"]

POSITION_QUANTUM = 1e-9  # m: a relative position is sent again only when it moves by more (rounding noise)
ROTATION_QUANTUM = 1e-7  # a relative quaternion's components are rounded to this (2e-7 rad, 0.1 µm at a 0.5 m
# link): a fixed joint's rotation (the tip's: 1e-16 apart in a third of the frames) and a link at rest are
# not sent again (at 30 tabs: one message in seven)


def _wxyz_of(matrix: np.ndarray) -> tuple[float, float, float, float]:
    return tuple(float(c) for c in tf.SO3.from_matrix(matrix).wxyz)


def body_parents(visuals: dict, parents: dict[str, str]) -> dict[str, str | None]:
    """Each drawn link's nearest ancestor that is drawn too (None: a root of the drawing)."""
    nearest = {}
    for link in visuals:
        up = parents.get(link)
        while up is not None and up not in visuals:
            up = parents.get(up)
        nearest[link] = up
    return nearest


def _node_path(link: str, parent: dict[str, str | None]) -> str:
    chain = [link]
    while (up := parent[chain[-1]]) is not None:
        chain.append(up)
    return "/arm/" + "/".join(reversed(chain))


def add_arm(
    scene: viser.SceneApi, urdf_path: Path, package_dirs: tuple[Path, ...] = (), poses: Sequence[LinkPose] = ()
) -> tuple[dict[str, viser.FrameHandle], dict[str, str | None]]:
    """A frame per link with its visuals (primitives from the URDF, meshes from their files), nested as
    the URDF's tree; returns the frames and each one's parent link (``body_parents``). Each frame is made
    at its link's pose in ``poses`` (world poses, e.g. ``Robot.body_poses(q0)``), relative to its parent:
    a page that draws the new arm before the first frame has posed it shows it at q0, never folded up."""
    visuals = link_visuals(urdf_path, package_dirs)
    parent = body_parents(visuals, link_parents(urdf_path))
    world = {pose.name: pose for pose in poses}
    has_mesh = any(v.shape == "mesh" for entries in visuals.values() for v in entries)
    meshes = link_meshes(urdf_path, package_dirs) if has_mesh else {}
    bodies = {}
    for link, entries in sorted(visuals.items(), key=lambda kv: _node_path(kv[0], parent).count("/")):
        path = _node_path(link, parent)  # (parents first: viser makes missing parents as empty frames)
        at = {}
        if link in world:
            position, wxyz = relative_pose(world.get(parent[link]), world[link])
            at = {"position": position, "wxyz": wxyz}
        bodies[link] = scene.add_frame(path, show_axes=False, **at)
        for k, vis in enumerate(v for v in entries if v.shape != "mesh"):
            name, wxyz = f"{path}/visual{k}", _wxyz_of(rpy_matrix(vis.origin_rpy))
            if vis.shape == "box":
                scene.add_box(name, color=vis.rgb, dimensions=vis.size, position=vis.origin_xyz, wxyz=wxyz)
            else:
                scene.add_cylinder(
                    name, radius=vis.size[0], height=vis.size[1], color=vis.rgb, position=vis.origin_xyz, wxyz=wxyz
                )
        for k, part in enumerate(meshes.get(link, ())):
            scene.add_mesh_simple(
                f"{path}/mesh{k}",
                part.vertices,
                part.faces,
                color=part.rgb,
                cast_shadow=False,
                receive_shadow=False,
            )
    return bodies, parent


def pose_wxyz(pose: LinkPose) -> tuple[float, float, float, float]:
    """The link's orientation as a unit quaternion: its full rotation where it has one, else its yaw."""
    if pose.wxyz is not None:
        return tuple(float(c) for c in pose.wxyz)
    return (math.cos(pose.yaw / 2.0), 0.0, 0.0, math.sin(pose.yaw / 2.0))


def _quat_mul(a, b) -> tuple[float, float, float, float]:
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    )


def _rotate(q, v) -> tuple[float, float, float]:
    """v rotated by the unit quaternion q: q ⊗ (0, v) ⊗ q*."""
    w, x, y, z = _quat_mul(_quat_mul(q, (0.0, *v)), (q[0], -q[1], -q[2], -q[3]))
    return (x, y, z)


def relative_pose(parent: LinkPose | None, child: LinkPose) -> tuple[tuple[float, float, float], tuple]:
    """The child's pose in its parent's frame: p = R_pᵀ (p_c − p_p), q = q_p* ⊗ q_c (unit quaternions,
    w first); with no parent, its world pose. The position is rounded to POSITION_QUANTUM and the
    quaternion (w ≥ 0) to ROTATION_QUANTUM, so that a joint's fixed offset, a fixed joint's rotation and a link
    at rest compare equal from frame to frame and are not sent again."""
    if parent is not None and parent.wxyz is None and child.wxyz is None:
        return _relative_yaw(parent, child)
    q_c = pose_wxyz(child)
    p_c = tuple(float(c) for c in child.position) + (0.0,) * (3 - len(child.position))
    if parent is None:
        return p_c, q_c
    q_p = pose_wxyz(parent)
    p_p = tuple(float(c) for c in parent.position) + (0.0,) * (3 - len(parent.position))
    inverse = (q_p[0], -q_p[1], -q_p[2], -q_p[3])
    offset = _rotate(inverse, tuple(c - p for c, p in zip(p_c, p_p)))
    position = tuple(round(c / POSITION_QUANTUM) * POSITION_QUANTUM + 0.0 for c in offset)
    turn = _quat_mul(inverse, q_c)
    sign = -1.0 if turn[0] < 0.0 else 1.0  # q and −q are one rotation: w ≥ 0, so that it compares equal too
    return position, tuple(round(sign * c / ROTATION_QUANTUM) * ROTATION_QUANTUM + 0.0 for c in turn)


def _relative_yaw(parent: LinkPose, child: LinkPose) -> tuple[tuple[float, float, float], tuple]:
    """``relative_pose`` of two links turned about z alone (a planar arm's, by yaw): p = R_z(−ψ_p)(p_c − p_p),
    q = (cos δ/2, 0, 0, sin δ/2) with δ = ψ_c − ψ_p, rounded alike (a sixth of the quaternion algebra's
    cost: at 30 tabs it was a fifth of ``scene.draw``)."""
    (cx, cy, *cz), (px, py, *pz) = child.position, parent.position
    dz = (float(cz[0]) if cz else 0.0) - (float(pz[0]) if pz else 0.0)
    dx, dy = float(cx) - float(px), float(cy) - float(py)
    c, s = math.cos(parent.yaw), math.sin(parent.yaw)
    offset = (c * dx + s * dy, c * dy - s * dx, dz)
    half = 0.5 * (child.yaw - parent.yaw)
    w, z = math.cos(half), math.sin(half)
    if w < 0.0:  # (w ≥ 0, as relative_pose)
        w, z = -w, -z
    position = tuple(round(v / POSITION_QUANTUM) * POSITION_QUANTUM + 0.0 for v in offset)
    w, z = (round(c / ROTATION_QUANTUM) * ROTATION_QUANTUM + 0.0 for c in (w, z))
    return position, (w, 0.0, 0.0, z)
