"""A student's phone, in real Chromium: 393x727 CSS px, touch, a mobile browser.

The page opens with the panel minimized (its bar at the bottom) and the camera on what matters: the
arm's base, X(0), the virtual sphere's rim and the LED along its opening motion are drawn inside the
canvas, above the panel's bar: at each one's projected pixel the page's topmost element is the
scene's canvas, not the panel. Then, the LED parked, a finger drags the LED's handle (touch events, as a phone sends
them) and the LED follows to where the finger let go.
"""

from __future__ import annotations

import numpy as np
import pytest

from vbic_demo.web.panel import events as ev
from vbic_demo.web.scene.narrow_view import frame_points
from vbic_demo.web.scene.scene import GIZMO_SCALE

from browser_util import CLOSE_TOASTS_JS, FRAMES_JS, SCENE_CANVAS
from page_camera import Projector
from page_scene import scene_nodes
from polling import wait_until
from tabs import led_target

pytestmark = pytest.mark.browser

PHONE = {"width": 393, "height": 727}
SLOW_S = 120.0
# the topmost element at page pixel (x, y) is the scene's canvas (nothing of the panel over it)
CANVAS_ON_TOP_JS = """([x, y, selector]) => {
    const el = document.elementFromPoint(x, y);
    if (!!el && el === document.querySelector(selector)) return true;
    return el ? `${el.tagName}.${el.className} "${(el.innerText || "").slice(0, 30)}"` : "nothing";
}"""


def _touch(cdp, kind: str, point=None) -> None:
    points = [] if point is None else [{"x": float(point[0]), "y": float(point[1]), "id": 1}]
    cdp.send("Input.dispatchTouchEvent", {"type": kind, "touchPoints": points})


def test_a_phone_opens_on_the_arm_and_a_finger_drags_the_led(serve, chromium, screenshot_path):
    app = serve("fig4")
    with chromium.page(app.url, PHONE, has_touch=True, is_mobile=True) as page:
        ((client_id, session),) = wait_until(lambda: list(app.sessions.items()), SLOW_S, "the tab's session")
        wait_until(lambda: session.last_sample, SLOW_S, "the simulation to step")
        cam = app.server.get_clients()[client_id].camera
        wait_until(lambda: cam.image_width > 0, SLOW_S, "the phone's camera report")
        # the camera the server fitted to the phone's canvas has reached the page
        aimed = lambda: session.aimed.get(client_id)  # noqa: E731
        wait_until(lambda: aimed() and np.allclose(cam.position, aimed()[1].position, atol=1e-3), SLOW_S,
                   "the camera fitted to the phone")  # fmt: skip
        page.evaluate(CLOSE_TOASTS_JS)
        page.evaluate(FRAMES_JS, 3)
        projector = Projector.of(page, cam)
        x0, r = session.sim.x0_world, session.sim.params.virtual.r
        points = frame_points(x0, r, session.sim.motion)  # base, X(0), the sphere's rim, the LED's swing
        covered = []
        for p in points:
            x, y = projector.pixel(p)
            if not (0 <= x < PHONE["width"] and 0 <= y < PHONE["height"]):
                covered.append((p, "off the screen"))
            elif (on_top := page.evaluate(CANVAS_ON_TOP_JS, [x, y, SCENE_CANVAS])) is not True:
                covered.append((p, f"under {on_top}"))
        screenshot_path.parent.mkdir(parents=True, exist_ok=True)
        screenshot_path.write_bytes(page.screenshot())
        assert not covered, f"{len(covered)} of {len(points)} points hidden: {covered[:3]}"
        scale = projector.metres_per_pixel(x0)
        assert 0.3 / scale > 40, f"the sphere's radius is {0.3 / scale:.0f} px across: too small to see"

        # a finger on the LED's handle (its x arrow), dragged 0.15 m towards -x, then lifted
        led = np.array(session.sim.x0_world) + (0.15, 0.2)
        session.post(ev.FloorClicked(tuple(led)))  # the LED parked there (a step input), to be grabbed
        wait_until(lambda: led_target(session) is not None and np.allclose(led_target(session), led, atol=0.02),
                   SLOW_S, "the LED parked")  # fmt: skip
        wait_until(lambda: np.allclose(scene_nodes(page)["/led_gizmo"]["position"][:2], led, atol=0.02), SLOW_S,
                   "the handle on the parked LED")  # fmt: skip
        page.evaluate(FRAMES_JS, 3)
        grab = led + (0.6 * GIZMO_SCALE, 0.0)
        cdp = page.context.new_cdp_session(page)
        _touch(cdp, "touchStart", projector.pixel(grab))
        for k in range(1, 9):
            _touch(cdp, "touchMove", projector.pixel(grab - (0.15 * k / 8, 0.0)))
        _touch(cdp, "touchEnd")
        goal = led - (0.15, 0.0)
        wait_until(lambda: np.allclose(led_target(session), goal, atol=0.03), SLOW_S,
                   f"the LED dragged by the finger to {goal}")  # fmt: skip
