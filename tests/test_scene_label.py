"""The X_d label stays clear of the end-point where the presets push it: Fig. 9's static balance puts
the end-point K_o (d - r) / (K_e + K_o) = -50 mm below X_d, where a label hanging below X_d sat."""

from __future__ import annotations

import viser

from vbic_demo.bench.sessions import free_port
from vbic_demo.physics.robot import Robot
from vbic_demo.scenario.preset import load
from vbic_demo.web.scene.scene import build_scene

END_POINT_RADIUS = 0.018  # m: the end-point's marker (scene.build_scene)


def test_the_x_d_label_sits_above_x_d_clear_of_fig_9s_displaced_end_point():
    case = load("fig9").cases[0]
    d = float(case.obj.position[1])  # the LED, straight above X(0) = X_d
    r, k_e, k_o = case.params.virtual.r, case.params.ke[3], case.params.ko_rot[3]
    static_dy = k_o * (d - r) / (k_e + k_o)  # eq. 14 at rest: the end-point's offset from X_d along y
    assert static_dy < -0.04  # (the LED pushes the end-point down)

    robot = Robot(case.robot)
    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        labels, add_label = {}, server.scene.add_label
        server.scene.add_label = lambda name, *a, **k: labels.setdefault(name, add_label(name, *a, **k))
        build_scene(server.scene, robot, case.q0, lambda p: None, lambda p: None, three_d=False)
        label = labels["/desired/label"]  # (a child of X_d's marker)
        assert label.anchor.startswith("bottom-")  # its text lies above its anchor, at any zoom
        above_x_d = float(label.position[1])
        assert above_x_d > END_POINT_RADIUS  # clear of the end-point at X_d too (Fig. 4 pushes it along x)
        assert static_dy + END_POINT_RADIUS < 0.0 < above_x_d
    finally:
        server.stop()
