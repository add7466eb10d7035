"""The virtual sphere shows whether the object is inside it by which of its two colour pairs is
visible (the page applies a visibility change with the frame's poses; a colour change came a frame
or two later, and at software WebGL's frame rates the sphere stayed blue with the LED inside)."""

from __future__ import annotations

import numpy as np
import pytest
import viser

from vbic_demo.bench.sessions import free_port
from vbic_demo.colours import SPHERE_IN, SPHERE_OUT
from vbic_demo.physics.robot import Robot
from vbic_demo.web.scene.draw import draw
from vbic_demo.web.scene.scene import SceneFrame, build_scene


@pytest.mark.parametrize("name", ["planar4", "panda"])
def test_the_orange_sphere_shows_exactly_while_the_object_is_inside(name):
    robot = Robot(name)
    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        three_d = robot.task_dim == 3
        handles = build_scene(server.scene, robot, robot.q0, lambda p: None, lambda p: None, three_d=three_d)
        blue, orange = (handles.sphere, handles.ring), handles.inside
        assert tuple(blue[0].color) == SPHERE_OUT and tuple(orange[0].color) == SPHERE_IN
        x = tuple(float(c) for c in robot.tip_position(robot.q0))
        trail = np.zeros((0, robot.task_dim))

        def frame(inside: bool, r: float) -> SceneFrame:
            f = (0.0,) * robot.task_dim
            return SceneFrame(robot.body_poses(robot.q0), x, x, x, f, inside, r, trail, trail, True)

        for inside in (False, True, False, True):
            draw(handles, frame(inside, 0.25))
            assert blue[0].visible is not inside and orange[0].visible is inside
            assert blue[1].visible is (not inside and not three_d)  # (a 3-D sphere has no outline)
            assert orange[1].visible is (inside and not three_d)
        flatness = 1.0 if three_d else handles.flatness
        assert tuple(blue[0].scale) == tuple(orange[0].scale) == pytest.approx((0.25, 0.25, 0.25 * flatness))
        assert tuple(blue[1].scale) == tuple(orange[1].scale) == pytest.approx((0.25, 0.25, 0.25))
    finally:
        server.stop()
