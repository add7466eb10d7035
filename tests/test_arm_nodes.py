"""The arm's scene nodes are nested as the URDF's tree and posed relative to their parents.

Composing each link's relative pose with its parent's world pose (Pinocchio's SE3 product, an
independent composition) must give the link's world pose; and a link on a rigid chain sits at a
fixed offset in its parent's frame whatever the joint angles, so its position is sent only once.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from vbic_demo.physics.robot import Robot
from vbic_demo.web.arm_nodes import body_parents, relative_pose
from vbic_demo.web.urdf_visuals import link_parents, link_visuals


def _se3(position, wxyz) -> pin.SE3:
    w, x, y, z = wxyz
    return pin.SE3(pin.Quaternion(w, x, y, z).normalized().matrix(), np.asarray(position, float))


@pytest.fixture(params=["planar4", "panda"])
def robot(request):
    return Robot(request.param)


def _relative(robot, q):
    visuals = link_visuals(robot.urdf_path, robot.package_dirs)
    parent = body_parents(visuals, link_parents(robot.urdf_path))
    world = {p.name: p for p in robot.body_poses(q)}
    drawn = [name for name in visuals if name in world]
    return parent, world, {name: relative_pose(world.get(parent[name]), world[name]) for name in drawn}


def test_relative_poses_compose_back_to_the_world_poses(robot):
    rng = np.random.default_rng(3)
    q = robot.q0 + rng.uniform(-0.8, 0.8, robot.nq)
    parent, world, relative = _relative(robot, q)
    assert sum(p is not None for p in parent.values()) >= 4, "the links are nested, not flat"
    for name, (position, wxyz) in relative.items():
        up = parent[name]
        placed = _se3(position, wxyz) if up is None else _se3(*relative_pose(None, world[up])) * _se3(position, wxyz)
        truth = _se3(*relative_pose(None, world[name]))
        assert np.allclose(placed.translation, truth.translation, atol=1e-8), name
        assert np.allclose(placed.rotation, truth.rotation, atol=1e-9), name


def test_a_link_sits_at_a_fixed_offset_in_its_parent_whatever_the_joints(robot):
    rng = np.random.default_rng(4)
    _, _, first = _relative(robot, robot.q0 + rng.uniform(-0.8, 0.8, robot.nq))
    _, _, second = _relative(robot, robot.q0 + rng.uniform(-0.8, 0.8, robot.nq))
    moved = [name for name in first if first[name][0] != second[name][0]]
    assert not moved, f"relative positions changed with the joints: {moved}"
    turned = [name for name in first if not np.allclose(np.abs(first[name][1]), np.abs(second[name][1]))]
    assert len(turned) >= 3, "the joints turn the links in their parents' frames"
