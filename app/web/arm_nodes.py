"""The arm in the scene: one frame per URDF link carrying that link's visuals, posed every frame.

``add_arm`` creates, under ``/arm/<link>``, the link's boxes and cylinders (planar arms) or its
mesh parts (the Panda: ``meshes.link_meshes``, loaded once per process and shared by every tab);
a frame then sets one position and one orientation (``pose_wxyz``) per link (``scene.draw``).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import viser
from viser import transforms as tf

from ..physics.robot import LinkPose
from .meshes import link_meshes, rpy_matrix
from .urdf_visuals import link_visuals


def _wxyz_of(matrix: np.ndarray) -> tuple[float, float, float, float]:
    return tuple(float(c) for c in tf.SO3.from_matrix(matrix).wxyz)


def add_arm(
    scene: viser.SceneApi, urdf_path: Path, package_dirs: tuple[Path, ...] = ()
) -> dict[str, viser.FrameHandle]:
    """A frame per link with its visuals (primitives from the URDF, meshes from their files)."""
    visuals = link_visuals(urdf_path, package_dirs)
    has_mesh = any(v.shape == "mesh" for entries in visuals.values() for v in entries)
    meshes = link_meshes(urdf_path, package_dirs) if has_mesh else {}
    bodies = {}
    for link, entries in visuals.items():
        bodies[link] = scene.add_frame(f"/arm/{link}", show_axes=False)
        for k, vis in enumerate(v for v in entries if v.shape != "mesh"):
            name, wxyz = f"/arm/{link}/visual{k}", _wxyz_of(rpy_matrix(vis.origin_rpy))
            if vis.shape == "box":
                scene.add_box(name, color=vis.rgb, dimensions=vis.size, position=vis.origin_xyz, wxyz=wxyz)
            else:
                scene.add_cylinder(
                    name, radius=vis.size[0], height=vis.size[1], color=vis.rgb, position=vis.origin_xyz, wxyz=wxyz
                )
        for k, part in enumerate(meshes.get(link, ())):
            scene.add_mesh_simple(
                f"/arm/{link}/mesh{k}",
                part.vertices,
                part.faces,
                color=part.rgb,
                cast_shadow=False,
                receive_shadow=False,
            )
    return bodies


def pose_wxyz(pose: LinkPose) -> tuple[float, float, float, float]:
    """The link's orientation as a unit quaternion: its full rotation where it has one, else its yaw."""
    if pose.wxyz is not None:
        return tuple(float(c) for c in pose.wxyz)
    return (math.cos(pose.yaw / 2.0), 0.0, 0.0, math.sin(pose.yaw / 2.0))
