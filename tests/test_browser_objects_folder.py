"""The Objects folder in real Chromium: the user opens it, clicks *Add object*, drags the new object's own
handle into the sphere with the mouse, and the arm settles where the two-object static balance says;
*Remove object* takes it away; a fifth object is refused with a notice on the page.

fig9 (docs/presets.md): X(0) = X_d, K_e = K_o = 400 N/m, r = 0.3 m, the LED 0.2 m along y from X(0).
The balance K_e dX = Σ_k K_o dX_o,k (eq. 9 at rest, eq. 8's springs) is solved in ``reference`` for the
point the drag left the object at (the server's target), apart from the app.
"""

from __future__ import annotations

import numpy as np
import pytest

from vbic_demo.web.scene.scene import GIZMO_SCALE

import reference as ref
from browser_util import CLOSE_TOASTS_JS, FRAMES_JS, PAGE_TIMEOUT_MS, click_button
from page_camera import Projector
from page_scene import scene_nodes
from polling import wait_until

pytestmark = pytest.mark.browser

PRESET = "fig9"  # served once for the module (conftest: app, page, session)
VIEWPORT = {"width": 1400, "height": 900}
SLOW_S = 90.0  # s for the loaded page to show one action's outcome (every core may be busy)
DRAG_M = 0.25  # m the new object is dragged along +x: from 0.4 m to about 0.15 m before X(0)
SETTLE_S = 5.0  # s of simulated time after the drag (ζ ≈ 0.7, ω ≈ 5 rad/s)
OPEN_FOLDER_JS = """title => [...document.querySelectorAll("body *")]
    .find(el => [...el.childNodes].some(n => n.nodeType === 3 && n.textContent.trim() === title))
    .click()"""


def _press(page, label: str) -> None:
    click_button(page, label, SLOW_S)


def test_an_object_added_and_dragged_in_the_page_moves_the_arm_to_the_two_object_balance(
    app, page, session, screenshot_path
):
    ((client_id, _),) = app.sessions.items()
    cam = app.server.get_clients()[client_id].camera
    wait_until(lambda: cam.image_width > 0, SLOW_S, "the page's camera")
    x0 = np.array(session.sim.x0_world)
    page.evaluate(OPEN_FOLDER_JS, "Objects")
    _press(page, "Add object")
    wait_until(lambda: len(session.sim.objects) == 1, SLOW_S, "the added object in the simulation")
    start = np.array(session.sim.objects[0].motion.target)
    shown = lambda: "/object_gizmo/1" in (n := scene_nodes(page)) and n  # noqa: E731
    nodes = wait_until(shown, SLOW_S, "the new object's handle on the page")
    assert np.allclose(nodes["/object_gizmo/1"]["position"][:2], start, atol=1e-6)
    assert np.hypot(*(start - x0)) > session.sim.params.virtual.r  # it starts outside the sphere

    page.evaluate(CLOSE_TOASTS_JS)
    page.evaluate(FRAMES_JS, 3)
    projector = Projector.of(page, cam)
    grab = start + (0.6 * GIZMO_SCALE, 0.0)  # its x arrow
    page.mouse.move(*projector.pixel(grab))
    page.mouse.down()
    page.mouse.move(*projector.pixel(grab + (DRAG_M, 0.0)), steps=6)
    page.mouse.up()
    page.mouse.move(VIEWPORT["width"] // 2, VIEWPORT["height"] - 5)  # off the handle
    target = lambda: np.array(session.sim.objects[0].motion.target)  # noqa: E731
    wait_until(lambda: target()[0] > start[0] + DRAG_M - 0.05, SLOW_S, "the drag to reach the server")
    last = {"target": target(), "t": session.sim.t}  # the object's newest target and when it came
    assert abs(last["target"][1] - start[1]) < 0.01  # along x only (the x arrow)

    def settled():  # SETTLE_S of simulated time since the drag's last update reached the server
        s, now = session.last_sample, target()
        if not np.allclose(now, last["target"]):  # (a loaded page's last moves can come late)
            last.update(target=now, t=session.sim.t)
        return s if s is not None and s.t >= last["t"] + SETTLE_S else None

    sample = wait_until(settled, SLOW_S * 2, f"{SETTLE_S} s after the drag")
    dragged = last["target"]  # where the object has stood for SETTLE_S
    expected = ref.several_static_balance((400.0,) * 2, (400.0,) * 2, 0.3, [(0.0, 0.2), dragged - x0], "sum")
    assert expected[0] > 0.02  # the second object pushes the arm along +x (alone, the LED: along −y only)
    np.testing.assert_allclose(np.array(sample.x_ee_world) - x0, expected, atol=1e-3)
    assert sample.objects[0].inside and sample.inside
    page.evaluate(FRAMES_JS, 3)
    screenshot_path.parent.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(screenshot_path))

    _press(page, "Remove object")
    wait_until(lambda: not session.sim.objects, SLOW_S, "the object removed")
    wait_until(lambda: "/object_gizmo/1" not in scene_nodes(page), SLOW_S, "its handle gone from the page")

    for n in (1, 2, 3):  # three more (four in all), then one too many
        _press(page, "Add object")
        wait_until(lambda n=n: len(session.sim.objects) == n, SLOW_S, f"object {n} added")
        # as a user does: the next press once the page shows this object (the panel is rebuilt for it)
        wait_until(lambda n=n: f"/object_gizmo/{n}" in scene_nodes(page), SLOW_S, f"object {n}'s handle shown")
    page.evaluate(CLOSE_TOASTS_JS)
    _press(page, "Add object")
    page.get_by_text("at most 4 objects in all", exact=False).first.wait_for(timeout=PAGE_TIMEOUT_MS)
    assert len(session.sim.objects) == 3
