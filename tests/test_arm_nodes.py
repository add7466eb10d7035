"""The arm's scene nodes are nested as the URDF's tree and posed relative to their parents.

Composing each link's relative pose with its parent's world pose (Pinocchio's SE3 product, an
independent composition) must give the link's world pose; and a link on a rigid chain sits at a
fixed offset in its parent's frame whatever the joint angles, so its position is sent only once.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from vbic_demo.physics.robot import LinkPose, Robot
from vbic_demo.web.scene.arm_nodes import ROTATION_QUANTUM, body_parents, relative_pose
from vbic_demo.web.scene.urdf_visuals import link_parents, link_visuals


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
        # (each component of a relative quaternion is rounded to ROTATION_QUANTUM: a rotation error of a few)
        assert np.allclose(placed.rotation, truth.rotation, atol=4 * ROTATION_QUANTUM), name


def test_a_link_sits_at_a_fixed_offset_in_its_parent_whatever_the_joints(robot):
    rng = np.random.default_rng(4)
    _, _, first = _relative(robot, robot.q0 + rng.uniform(-0.8, 0.8, robot.nq))
    _, _, second = _relative(robot, robot.q0 + rng.uniform(-0.8, 0.8, robot.nq))
    moved = [name for name in first if first[name][0] != second[name][0]]
    assert not moved, f"relative positions changed with the joints: {moved}"
    turned = [name for name in first if not np.allclose(np.abs(first[name][1]), np.abs(second[name][1]))]
    assert len(turned) >= 3, "the joints turn the links in their parents' frames"
    # a link on a fixed joint does not turn in its parent's frame: the very same quaternion (sent once),
    # not one that differs in its last bits (the tip's was, in a third of the frames)
    fixed = _fixed_children(robot.urdf_path) & set(first)
    assert fixed, "the arm has a link on a fixed joint"
    for name in fixed:
        assert first[name][1] == second[name][1], (name, first[name][1], second[name][1])


def _fixed_children(urdf_path) -> set[str]:
    import xml.etree.ElementTree as ET

    joints = ET.parse(urdf_path).getroot().iter("joint")
    return {j.find("child").get("link") for j in joints if j.get("type") == "fixed"}


def test_a_snapshots_body_poses_are_pinocchios_placements(robot):
    """What a worker sends per frame (plain floats) against Pinocchio's own placement of each body frame:
    the position, the rotation (quaternion → matrix) and, for the planar view, yaw = atan2(R₁₀, R₀₀)."""
    q = robot.q0 + np.random.default_rng(5).uniform(-0.8, 0.8, robot.nq)
    poses = robot.body_pose_tuples(q, rotations=True)
    pin.framesForwardKinematics(robot.model, robot.data, q)
    bodies = [(i, f.name) for i, f in enumerate(robot.model.frames) if f.type == pin.FrameType.BODY]
    assert [name for name, *_ in poses] == [name for _, name in bodies]
    for (name, position, yaw, wxyz), (frame_id, _) in zip(poses, bodies):
        placement = robot.data.oMf[frame_id]
        assert np.allclose(position, placement.translation, atol=1e-12), name
        assert np.allclose(_se3(position, wxyz).rotation, placement.rotation, atol=1e-12), name
        assert np.isclose(yaw, np.arctan2(placement.rotation[1, 0], placement.rotation[0, 0]), atol=1e-12), name
    assert all(wxyz is None for *_, wxyz in robot.body_pose_tuples(q, rotations=False))


def test_a_planar_arms_yaw_only_poses_compose_back_to_the_world_poses():
    """A snapshot carries a planar arm's links by their yaw alone (no quaternion): those relative poses
    too, composed with the parent's world pose (Pinocchio's SE3 product), give each link's world pose."""
    robot = Robot("planar4")
    rng = np.random.default_rng(5)
    q = robot.q0 + rng.uniform(-2.5, 2.5, robot.nq)  # (past ±π between links: the w ≥ 0 flip)
    parent, _, _ = _relative(robot, q)
    yaw_only = {n: LinkPose(n, p, yaw, None) for n, p, yaw, _ in robot.body_pose_tuples(q, rotations=False)}
    pairs = [(name, up) for name, up in parent.items() if up is not None and name in yaw_only]
    assert any(abs(yaw_only[n].yaw - yaw_only[u].yaw) > np.pi for n, u in pairs), "a link's yaw wraps past ±π"
    for name, up in pairs:
        position, wxyz = relative_pose(yaw_only[up], yaw_only[name])
        assert wxyz[0] >= 0.0 and wxyz[1] == wxyz[2] == 0.0, name
        placed = _se3(*relative_pose(None, yaw_only[up])) * _se3(position, wxyz)
        truth = _se3(*relative_pose(None, yaw_only[name]))
        assert np.allclose(placed.translation, truth.translation, atol=1e-8), name
        assert np.allclose(placed.rotation, truth.rotation, atol=4 * ROTATION_QUANTUM), name


@pytest.mark.parametrize("name", ["planar4", "panda"])
def test_a_new_arm_is_made_at_its_initial_posture_before_any_frame(name):
    """A page draws a new arm as its nodes come, before the first frame poses them: each link's frame is
    made at q0, so the end-point's marker, composed along the tree, is at X(0) = Pinocchio's tip placement
    (not at the origin: the Panda's first frame once showed its hand 575 mm from X(0))."""
    import viser

    from vbic_demo.bench.sessions import free_port
    from vbic_demo.web.scene.scene import build_scene

    robot = Robot(name)
    q0 = robot.q0 + 0.3  # (not the preset's: any posture the arm is built at)
    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        handles = build_scene(server.scene, robot, q0, lambda *a: None, lambda p: None, three_d=robot.task_dim == 3)
        placement, link = pin.SE3.Identity(), robot.tip_frame_name
        while link is not None:  # the tip's frame up to the root, each frame's own (relative) pose
            body = handles.bodies[link]
            placement = _se3(body.position, body.wxyz) * placement
            link = handles.body_parent.get(link)
        marker = placement * np.asarray(handles.end_point.position, float)
        pin.framesForwardKinematics(robot.model, robot.data, q0)
        tip = robot.data.oMf[robot.model.getFrameId(robot.tip_frame_name)].translation
        assert np.allclose(marker[:2], tip[:2], atol=1e-6), f"end-point drawn at {marker}, X(q0) = {tip}"
        if robot.task_dim == 3:
            assert abs(marker[2] - tip[2]) < 1e-6
    finally:
        server.stop()
