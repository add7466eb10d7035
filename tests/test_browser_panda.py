"""The Panda in a real browser: drawn from its meshes, the LED dragged down along z into the virtual
sphere with the mouse on its 3-axis handle, and the hand retreating below it.

One page, one preset (panda_side, the opening one), one drag. The LED is first placed 0.3 m above
X(0) and 0.12 m towards the camera (outside the sphere, r = 0.2 m); the mouse grabs the handle's
z arrow and moves it 0.2 m down. The server's state says where the drag put the LED and where the
hand went: away from the LED, by the static balance of eq. 9 (isotropic K_e, K_o: along the line
from X_d to the LED, |dX| = K_o (r − d) / (K_e + K_o), d = |X_o − X_d|). The screenshot
(1280×720) shows the arm, the sphere, the LED and the z chart.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from viser import transforms as tf

from vbic_demo.web.panel import events as ev
from vbic_demo.web.scene.scene import GIZMO_SCALE

from browser_util import BOX_JS, CHARTS_JS, CLOSE_TOASTS_JS, FRAMES_JS, SCENE_CANVAS, pixels
from polling import wait_until as wait_for
from tabs import led_target

pytestmark = pytest.mark.browser  # each test here drives Chromium

VIEWPORT = {"width": 1280, "height": 720}
SLOW_S = 60.0
START = np.array((0.0, -0.12, 0.3))  # m from X(0): above the hand, on the camera's side (in view, not behind it)
DRAG_M = 0.2  # m the LED is dragged down: to 0.16 m from X(0), inside the sphere (r = 0.2 m)


def test_drag_the_led_down_onto_the_panda_hand(serve, chromium, screenshot_path):
    app = serve("panda_side")
    with chromium.page(app.url, VIEWPORT) as page:
        _drag_and_see(app, page, screenshot_path)


def _drag_and_see(app, page, screenshot_path) -> None:
    ((client_id, session),) = wait_for(lambda: list(app.sessions.items()), SLOW_S, "the tab's session")
    cam = app.server.get_clients()[client_id].camera
    # the scene is the Panda's: a frame per link, with mesh parts; the camera is free (Orbit ticked)
    assert session.dim == 3 and session.gui.orbit.value
    assert {f"panda_link{i}" for i in range(8)} <= set(session.scene.bodies)
    x0 = np.array(session.sim.x0_world)
    led0 = x0 + START
    session.post(ev.FloorClicked(tuple(led0)))  # a step input: the LED parked above the hand (drag mode)
    parked = lambda: led_target(session) is not None and np.allclose(led_target(session), led0, atol=1e-6)
    wait_for(parked, SLOW_S, "the LED parked above the hand")
    aim = np.array(session.camera_target.position)
    wait_for(lambda: cam.image_width > 0 and np.allclose(cam.position, aim, atol=1e-3), SLOW_S, "the 3-D camera")
    page.evaluate(CLOSE_TOASTS_JS)
    box = wait_for(lambda: page.evaluate(BOX_JS, SCENE_CANVAS), SLOW_S, "the 3-D scene's canvas")
    page.evaluate(FRAMES_JS, 3)

    def project(p) -> np.ndarray:
        """World point → page pixel, with the camera the browser reported (OpenCV convention)."""
        pc = tf.SO3(np.asarray(cam.wxyz)).as_matrix().T @ (np.asarray(p, float) - np.asarray(cam.position))
        w, h = cam.image_width, cam.image_height
        f = 0.5 * h / math.tan(0.5 * cam.fov)
        return np.array([box["x"] + (0.5 * w + f * pc[0] / pc[2]) * box["width"] / w,
                         box["y"] + (0.5 * h + f * pc[1] / pc[2]) * box["height"] / h])  # fmt: skip

    # the LED is drawn red where we project it (the handle's centre is on it), once the page has drawn
    # the frame that moved it there (a page at 3 animation frames a second, on a loaded machine: one
    # screenshot had once come before it)
    cx, cy = (project(led0) - (box["x"], box["y"])).round().astype(int)

    def led_drawn() -> bool:
        patch = pixels(page.screenshot(clip=box))[cy - 8 : cy + 9, cx - 8 : cx + 9]
        return ((patch[..., 0] > 180) & (patch[..., 1] < 150) & (patch[..., 2] < 150)).sum() >= 10

    wait_for(led_drawn, SLOW_S, "the LED drawn red where it is projected")

    # the mouse on the handle's z arrow, moved along its screen image by DRAG_M down
    grab = led0 + (0.0, 0.0, 0.6 * GIZMO_SCALE)
    page.mouse.move(*project(grab))
    page.mouse.down()
    page.mouse.move(*project(grab - (0.0, 0.0, DRAG_M)), steps=8)
    page.mouse.up()
    page.mouse.move(5, VIEWPORT["height"] - 5)

    def dragged():
        target = led_target(session)  # (None: not in drag yet)
        if target is None:
            return None
        along_z = np.allclose(target[:2], led0[:2], atol=0.01)
        return tuple(target) if along_z and abs(target[2] - (led0[2] - DRAG_M)) < 0.08 else None

    try:
        target = np.array(wait_for(dragged, SLOW_S, "the drag along z to reach the server"))
    except pytest.fail.Exception:
        pytest.fail(f"the drag moved the LED's target to {led_target(session)}, expected z = {led0[2] - DRAG_M}")
    # eq. 9 at rest with isotropic K_e, K_o: the hand backs away from the LED along a0 = (X_o − X_d)/d
    # until K_e |dX| = K_o (r − |X_r|), |X_r| = d + |dX|: dX = −a0 K_o (r − d) / (K_e + K_o)
    virtual, endpoint = session.sim.params.virtual, session.sim.params.endpoint
    k_e, k_o = endpoint.K[0, 0], virtual.K[0, 0]
    assert np.allclose(endpoint.K, k_e * np.eye(3)) and np.allclose(virtual.K, k_o * np.eye(3)) and virtual.phi_deg == 0
    d = float(np.linalg.norm(target - x0))
    assert d < virtual.r, "the drag should bring the LED inside the sphere"
    settled = -(target - x0) / d * k_o * (virtual.r - d) / (k_e + k_o)

    def retreated():
        s = session.last_sample
        return s if s.inside and np.linalg.norm(np.array(s.x_ee_world) - x0 - settled) < 0.003 else None

    sample = wait_for(retreated, SLOW_S, f"the hand to settle at dX = {np.round(1e3 * settled, 1)} mm")
    retreat = np.array(sample.x_ee_world) - x0
    print(f"LED dragged to {np.round(1e3 * (target - x0))} mm from X(0); hand dX {np.round(1e3 * retreat, 1)} mm "
          f"(static eq. 9: {np.round(1e3 * settled, 1)} mm)")  # fmt: skip
    assert float(retreat @ (target - x0)) < 0.0 and retreat[2] < -0.01, "the hand moves away from the LED, down"

    # the z chart shows the retreat (dz in mm, its newest point the newest sample's)
    page.get_by_text("z - z_d, mm").first.scroll_into_view_if_needed()

    def z_chart():
        charts = [c for c in page.evaluate(CHARTS_JS) if c["title"].startswith("z - z_d")]
        dz = 1e3 * settled[2]
        return charts if charts and charts[0]["n"] > 2 and abs(charts[0]["last"][0] - dz) < 3.0 else None

    wait_for(z_chart, SLOW_S, "the z chart to show the hand's dz")
    page.evaluate(FRAMES_JS, 3)
    screenshot_path.parent.mkdir(parents=True, exist_ok=True)
    screenshot_path.write_bytes(page.screenshot())
