"""A preset switch clears every node of the old scene, in real Chromium at 1280x720.

Two switches a class makes, on one tab opened on Fig. 4: Fig. 4 → Fig. 6 (the same planar arm) while
the mouse is still dragging the LED's handle, and the Panda → whole-arm (a planar arm). Afterwards the
page's scene tree (``page_scene``) holds the new preset's nodes only: no Panda link, the X_d label beside
the new X_d, the LED in the new preset's own motion (the old drag does not carry over), and every trail
point drawn inside the canvas.
"""

from __future__ import annotations

import time

import numpy as np
import pytest

from vbic_demo.web.scene.scene import GIZMO_SCALE

from browser_util import CLOSE_TOASTS_JS, FRAMES_JS, switched
from page_camera import Projector
from page_scene import scene_nodes
from polling import wait_until
from tabs import led_target

pytestmark = pytest.mark.browser

PRESET = "fig4"  # served once for the module (conftest: app, page, session)
VIEWPORT = {"width": 1280, "height": 720}
SLOW_S = 90.0  # s for a loaded page to show one action's outcome
LABEL_OFFSET = np.array((0.03, 0.03))  # m: the X_d label's anchor from X_d, each sign (scene._floor_labels)


def _choose(session, name: str) -> None:
    """The Preset dropdown on ``name``, as the page sets it; back once the loop has finished the switch and
    the new simulation steps (not a moment of the old run: ``switched``)."""
    if session.preset_file.name == name:
        return  # already shown (choosing it again is no change of the dropdown)
    before = session.sim
    session.gui.preset.value = session.titles[session.names.index(name)]
    wait_until(lambda: session.preset_file.name == name and switched(session, before), SLOW_S,
               f"{name} loaded and stepping")  # fmt: skip


def _new_scene_only(page, session, projector: Projector) -> dict:
    """Wait until the page's tree holds only the new scene's arm, then check X_d's label and the trails."""
    arm = {body.name for body in session.scene.bodies.values()} | {session.scene.virtual.name}  # (the sphere's)

    seen = {}

    def arm_is_new():
        nodes = scene_nodes(page, points=True)
        seen["frames"] = frames = {n for n, v in nodes.items() if n.startswith("/arm/") and v["type"] == "FrameMessage"}
        return nodes if frames == arm else None

    try:
        nodes = wait_until(arm_is_new, SLOW_S, "the page's arm to be the new preset's, link for link")
    except pytest.fail.Exception:
        pytest.fail(f"the page's arm: old {sorted(seen['frames'] - arm)}, missing {sorted(arm - seen['frames'])}")
    assert not [n for n in nodes if "panda" in n], "a Panda node outlived the switch"
    x_d = np.array(session.sim.x_desired_world[:2])
    label = nodes["/desired/label"]
    offset = np.array(label["position"][:2]) - x_d  # one of its four places about X_d, or hidden (none clear)
    assert not label["visible"] or np.allclose(np.abs(offset), LABEL_OFFSET, atol=1e-3), (
        f"the X_d label at {label['position'][:2]}, X_d at {x_d}"
    )
    assert [n for n in nodes if n.endswith("/label") and nodes[n]["text"] == "X_d"] == ["/desired/label"]
    for trail in ("/trail_ee", "/trail_obj"):
        points = nodes[trail]["points"]
        off = [p for p in points if not projector.in_view(p)]
        assert not off, f"{len(off)} of {len(points)} points of {trail} drawn off the canvas, e.g. {off[0]}"
    return nodes


def _camera(app):
    ((client_id, _),) = app.sessions.items()
    return app.server.get_clients()[client_id].camera


def test_a_switch_mid_drag_leaves_no_trail_or_drag_of_the_old_scene(app, page, session):
    _choose(session, "fig4")  # (the module's tab opens on it: a no-op then)
    cam = _camera(app)
    wait_until(lambda: cam.image_width > 0, SLOW_S, "the page's camera")
    page.evaluate(FRAMES_JS, 3)
    projector = Projector.of(page, cam)
    # the LED parked by a click, then its handle's x arrow grabbed and dragged towards -x
    led = np.array(session.sim.x0_world) + (0.2, 0.25)
    page.mouse.click(*projector.pixel(led))
    wait_until(lambda: session.motion_mode == "drag", SLOW_S, "the click to park the LED")
    wait_until(lambda: np.allclose(scene_nodes(page)["/led_gizmo"]["position"][:2], led, atol=0.02), SLOW_S,
               "the handle on the parked LED")  # fmt: skip
    grab = led + (0.6 * GIZMO_SCALE, 0.0)
    page.mouse.move(*projector.pixel(grab))
    page.mouse.down()
    page.mouse.move(*projector.pixel(grab - (0.1, 0.0)), steps=4)
    wait_until(lambda: (led_target(session) or led)[0] < led[0] - 0.03, SLOW_S, "the drag to reach the server")
    _choose(session, "fig6")  # mid-drag: the mouse still down on the handle
    page.mouse.move(*projector.pixel(grab - (1.5, 0.0)), steps=6)  # on towards (and past) the edge
    page.mouse.up()
    time.sleep(2.0)  # (the drag's last updates reach the server)
    # Fig. 6's own motion, not the old drag: the LED oscillates along x about X(0) + (0.45, 0)
    assert session.motion_mode == session.case.obj.motion == "oscillate"
    t0 = session.sim.t
    wait_until(lambda: session.sim.t > t0 + 3.0, SLOW_S, "3 s of Fig. 6 (its trails)")
    x0 = np.array(session.sim.x0_world)
    nodes = _new_scene_only(page, session, Projector.of(page, cam))
    for p in nodes["/trail_obj"]["points"]:  # the LED's trail: Fig. 6's oscillation only
        assert abs(p[1] - x0[1]) < 1e-3 and abs(p[0] - x0[0] - 0.45) <= 0.3 + 1e-3, f"LED trail point {p}"
    assert session.motion_mode == "oscillate", "a late update of the old drag took the LED over"


def test_panda_to_whole_arm_leaves_no_panda_node(app, page, session, screenshot_path):
    _choose(session, "panda_side")  # the Panda's meshes on the page first
    wait_until(lambda: any("panda_link7" in n for n in scene_nodes(page)), SLOW_S, "the Panda on the page")
    _choose(session, "whole-arm")
    t0 = session.sim.t
    wait_until(lambda: session.sim.t > t0 + 3.0, SLOW_S, "3 s of whole-arm (its trails)")
    page.evaluate(CLOSE_TOASTS_JS)
    _new_scene_only(page, session, Projector.of(page, _camera(app)))
    screenshot_path.parent.mkdir(parents=True, exist_ok=True)
    screenshot_path.write_bytes(page.screenshot())
