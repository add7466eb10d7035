"""One real-browser test: headless Chromium opens the app, sees the scene and panel, and drags the LED.

The LED is dragged with the mouse on the viser transform-controls gizmo (its x arrow); the
server's own state says whether the drag arrived and whether the end-point was pushed away.
The screen position of scene points comes from projecting them with the camera the browser
reports to the server, cross-checked against the LED's red pixels in a screenshot.
Saves a screenshot (the arm pushed, the LED inside the orange sphere) to a temporary folder;
the README's picture is made by the same test:
``python -m pytest tests/test_browser.py --screenshot docs/screenshot.png``.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from playwright.sync_api import TimeoutError as PlaywrightTimeout
from viser import transforms as tf

from vbic_demo.colours import SPHERE_IN
from vbic_demo.web.panel import events as ev
from vbic_demo.web.panel.events import ValuesEdited
from vbic_demo.web.scene.scene import GIZMO_SCALE

from browser_util import BOX_JS, CLOSE_TOASTS_JS, FRAMES_JS, SCENE_CANVAS, pixels, switched
from polling import wait_until
from tabs import led_target

pytestmark = pytest.mark.browser  # each test here drives Chromium

VIEWPORT = {"width": 1400, "height": 900}
# the labels that are not the whole text of any rendered element (one with a box, not hidden)
MISSING_TEXTS_JS = """labels => {
    const shown = new Set();
    for (const el of document.querySelectorAll("body *")) {
        const text = (el.textContent || "").trim();
        if (labels.includes(text) && el.getClientRects().length && el.checkVisibility({visibilityProperty: true}))
            shown.add(text);
    }
    return labels.filter(label => !shown.has(label));
}"""
DRAG_M = 0.6  # how far left the LED is dragged (m): from 0.75 m to 0.15 m ahead of X(0)
# (an upper bound for a loaded 2-core machine; a fast one passes as soon as the condition holds)
SLOW_S = 60.0  # s for the server or the page to show one action's outcome


def _near(img: np.ndarray, rgb, tol: int) -> np.ndarray:
    return np.all(np.abs(img - np.array(rgb, np.int16)) <= tol, axis=-1)


@pytest.fixture
def demo(serve):
    return serve("fig4")


@pytest.fixture
def browser_page(demo, chromium):
    with chromium.page(demo.url, VIEWPORT) as page:
        yield page


def test_browser_drag_led_pushes_end_point(demo, browser_page, screenshot_path):
    app, page = demo, browser_page
    # 1. the tab connected: one session, and its camera (aimed by Session.aim) reported back
    wait_until(lambda: len(app.sessions) == 1, SLOW_S, "the browser's session")
    ((client_id, session),) = app.sessions.items()
    client = app.server.get_clients()[client_id]
    cam = client.camera
    sim = session.sim
    # read the state from the loop's last StepSample (immutable, swapped in whole): calling the
    # robot's kinematics from this thread would share its pinocchio data with the loop thread
    # fig4 opens with its LED oscillating: restart, and park it (drag mode) at its start, 0.75 m ahead
    before = session.sim
    session.post(ev.ResetPressed())
    session.post(ev.MotionEdited("drag"))
    # (the new run's own sample: until the loop has taken one, ``last_sample`` can be the old run's, its LED
    # elsewhere along its oscillation)
    wait_until(
        lambda: session.motion_mode == "drag" and switched(session, before) and session.sim.t < 1.0,
        SLOW_S,
        "the restart in drag mode",
    )
    sim = session.sim
    first = session.last_sample
    x0 = np.array(sim.x0_world)
    aimed = np.array(session.camera_target.position)  # what Session.aim → view.aim_camera set
    wait_until(
        lambda: cam.image_width > 0 and np.allclose(cam.position, aimed, atol=1e-3),
        SLOW_S,
        "the browser to report the top-down camera",
    )
    led0 = np.array(first.x_obj_world)
    r = sim.params.virtual.r
    assert np.allclose(x0, (0.966, 0.4), atol=0.01)
    assert np.allclose(first.x_ee_world, x0, atol=1e-3)
    assert np.hypot(*(led0 - x0)) > r + 0.3, "fig4 should open with the LED well outside the sphere"

    # 2. the panel: its main controls are shown
    # (one round trip: with software WebGL each Playwright action waits for a slow frame)
    labels = ["Reproduce figure", "K_o (N/m)", "M_e (kg)", "r (m)", "phi (deg)", "Pause"]
    try:
        page.wait_for_function(f"labels => ({MISSING_TEXTS_JS})(labels).length === 0", arg=labels)
    except PlaywrightTimeout:
        missing = page.evaluate(MISSING_TEXTS_JS, labels)
        pytest.fail(f"controls not shown in the panel: {missing}")
    # viser's own "Software WebGL rendering detected" toast covers the scene's top-left: close it
    page.evaluate(CLOSE_TOASTS_JS)

    # 3. the 3-D canvas is rendered, not blank
    box = page.evaluate(BOX_JS, SCENE_CANVAS)
    assert box and box["width"] > 600 and box["height"] > 600, f"scene canvas too small: {box}"
    page.evaluate(FRAMES_JS, 3)  # a few drawn frames after the camera settled
    # the canvas's pixels as shown (a clip of the page: an element screenshot also waits for the
    # element to keep one box over two animation frames, which a stalled page may not give in time)
    img = pixels(page.screenshot(clip=box))
    led0 = np.array(session.last_sample.x_obj_world)  # where the parked LED is now (drawn in those frames)
    background = np.median(img.reshape(-1, 3), axis=0)
    non_background = np.mean(np.any(np.abs(img - background) > 12, axis=-1))
    colours = len(np.unique((img // 8).reshape(-1, 3), axis=0))
    assert colours > 50 and non_background > 0.02, (
        f"the scene looks blank: {colours} colours, {100 * non_background:.1f}% non-background pixels"
    )

    def project(p) -> np.ndarray:
        """World point → page pixel (CSS px), with the camera the browser reported (OpenCV convention)."""
        R = tf.SO3(np.asarray(cam.wxyz)).as_matrix()
        pc = R.T @ (np.array([p[0], p[1], p[2] if len(p) > 2 else 0.0]) - np.asarray(cam.position))
        w, h = cam.image_width, cam.image_height
        f = 0.5 * h / math.tan(0.5 * cam.fov)
        u, v = 0.5 * w + f * pc[0] / pc[2], 0.5 * h + f * pc[1] / pc[2]
        return np.array([box["x"] + u * box["width"] / w, box["y"] + v * box["height"] / h])

    led_px = project(led0)
    px_per_m = np.linalg.norm(project((0.0, 0.0)) - project(x0)) / np.linalg.norm(x0)
    assert 100 < px_per_m < 1000, f"implausible scale {px_per_m:.0f} px/m"
    # cross-check the projection: the LED (and the gizmo's origin, drawn on it) is red where we project it
    cx, cy = (led_px - (box["x"], box["y"])).round().astype(int)
    patch = img[cy - 8 : cy + 9, cx - 8 : cx + 9]
    red = (patch[..., 0] > 180) & (patch[..., 1] < 150) & (patch[..., 2] < 150)
    assert red.sum() >= 10, f"no red LED pixels at the projected LED ({cx}, {cy}) px"

    # 4. static push: K_o = 100 N/m (the slider posts its own "values" event; post again to be sure)
    session.gui.pairs["ko"][0].value = 100.0
    session.post(ValuesEdited("test"))
    wait_until(lambda: sim.params.virtual.K[0, 0] == 100.0, SLOW_S, "K_o = 100 N/m to be applied")

    # drag with the mouse: press on the gizmo's x arrow (0.15 m along +x from the LED), move left 0.6 m
    grab = led_px + (0.6 * GIZMO_SCALE * px_per_m, 0.0)
    page.mouse.move(*grab)
    page.mouse.down()
    page.mouse.move(grab[0] - DRAG_M * px_per_m, grab[1], steps=6)
    page.mouse.up()
    page.mouse.move(VIEWPORT["width"] // 2, VIEWPORT["height"] - 5)  # off the gizmo: no hover highlight

    # 5. the server saw the drag: the LED is inside the sphere; the end-point is pushed away from it
    expected = led0 - (DRAG_M, 0.0)

    def dragged():
        target = led_target(session)  # (None: not in drag yet)
        return target is not None and abs(target[0] - expected[0]) < 0.08 and abs(target[1] - expected[1]) < 0.03

    try:
        wait_until(dragged, SLOW_S, "the drag to reach the server")
    except pytest.fail.Exception:
        pytest.fail(f"the mouse drag moved the LED's target to {led_target(session)}, expected about {expected}")

    def pushed():
        sample = session.last_sample
        x, obj = np.array(sample.x_ee_world), np.array(sample.x_obj_world)
        away = float((x - x0) @ (obj - x0)) < 0.0  # displaced against the object's side
        done = sample.inside and np.hypot(*(obj - x)) < r and x0[0] - x[0] > 0.01 and away
        return sample if done else None

    sample = wait_until(pushed, SLOW_S, "the end-point to be pushed away from the LED inside the sphere")
    assert np.hypot(*(np.array(sample.x_obj_world) - sample.x_ee_world)) < r
    assert x0[0] - sample.x_ee_world[0] > 0.01

    # 6. the picture for the docs: the arm pushed, the LED in the orange ("inside") sphere, the panel
    time.sleep(1.0)  # let the push settle towards its static displacement (about 75 mm)
    screenshot_path.parent.mkdir(parents=True, exist_ok=True)

    def orange_shot():
        png = page.screenshot(full_page=True)
        scene = pixels(png)[int(box["y"]) : int(box["y"] + box["height"]), int(box["x"]) : int(box["x"] + box["width"])]
        return png if _near(scene, SPHERE_IN, 30).sum() > 200 else None

    shot = wait_until(orange_shot, SLOW_S, "the sphere to be drawn orange (object inside)", period=0.2)
    screenshot_path.write_bytes(shot)
