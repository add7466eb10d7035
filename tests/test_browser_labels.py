"""Labels never cover the LED, its handle or a path, in real Chromium at 1280x720.

A planar arm's labels are drawn in scene units, so the page's scene tree says where each lies in metres:
its anchor point, its anchor (which side of the point the text is on) and its height; a text of n
characters is at most ``CHAR_WIDTH`` n high-units wide (sans-serif: 0.6 on average). The LED is parked
right next to X_d, where "X_d" used to sit on it; then Fig. 10, whose LED path ran under the scale
bar's label. Each label's box keeps clear of the LED's glow (0.045 m), its handle's arrows (0.15 m along
+x and +y from the LED) and the LED's path, as the page draws them, or the label is hidden.
"""

from __future__ import annotations

import time

import numpy as np
import pytest

from vbic_demo.web.panel import events as ev

from browser_util import FRAMES_JS, switched
from page_scene import scene_nodes
from polling import deadline, wait_until

pytestmark = pytest.mark.browser

PRESET = "fig4"  # served once for the module (conftest: app, page, session)
VIEWPORT = {"width": 1280, "height": 720}
SLOW_S = 120.0
CHAR_WIDTH = 0.6  # a character's width over the text's height (sans-serif)
LED_GLOW, ARROW = 0.045, 0.15  # m: the LED's glow radius and its handle's arrow length (the scene key)


def label_box(node) -> tuple[float, float, float, float]:
    """A scene-sized label's box (x0, x1, y0, y1), m, from what the page holds."""
    h = node["font"]
    w = CHAR_WIDTH * len(node["text"]) * h
    x, y = node["position"][:2]
    vertical, horizontal = node["anchor"].split("-")
    x0 = {"left": x, "right": x - w, "center": x - w / 2}[horizontal]
    y0 = {"bottom": y, "top": y - h, "center": y - h / 2}[vertical]
    return x0, x0 + w, y0, y0 + h


def distance_to_box(points, box) -> np.ndarray:
    x0, x1, y0, y1 = box
    p = np.atleast_2d(np.asarray(points, float))[:, :2]
    dx = np.maximum(np.maximum(x0 - p[:, 0], p[:, 0] - x1), 0.0)
    dy = np.maximum(np.maximum(y0 - p[:, 1], p[:, 1] - y1), 0.0)
    return np.hypot(dx, dy)


def handle_points(led) -> np.ndarray:
    along = np.linspace(0.0, ARROW, 16)[:, None]
    led = np.asarray(led, float)[:2]
    return np.vstack([led + along * (1.0, 0.0), led + along * (0.0, 1.0)])


def test_x_d_label_moves_off_the_led_parked_beside_x_d(page, session, tmp_path):
    x_d = np.array(session.sim.x_desired_world)
    led = x_d + (0.07, 0.05)  # where the label's first place (up and right of X_d) is
    session.post(ev.FloorClicked(tuple(led)))

    def settled():
        nodes = scene_nodes(page)
        at_led = np.allclose(nodes["/led"]["position"][:2], led, atol=2e-3)
        return nodes if at_led and np.allclose(nodes["/led_gizmo"]["position"][:2], led, atol=2e-3) else None

    nodes = wait_until(settled, SLOW_S, "the LED and its handle parked beside X_d")
    time.sleep(1.0)
    nodes = scene_nodes(page)
    label = nodes["/desired/label"]
    assert label["font"] is not None and label["text"] == "X_d"
    if label["visible"]:
        box = label_box(label)
        assert distance_to_box(led, box)[0] > LED_GLOW, f"X_d's label {box} on the LED at {led}"
        assert distance_to_box(handle_points(led), box).min() > 0.0, f"X_d's label {box} on the LED's handle"
        assert distance_to_box(x_d, box)[0] > 0.0, "the label hides X_d itself"
    page.evaluate(FRAMES_JS, 2)
    page.screenshot(path=str(tmp_path / "x_d_label.png"))


def test_fig10_scale_bar_label_clear_of_the_led_path(page, session, screenshot_path):
    before = session.sim
    session.gui.preset.value = next(t for t in session.titles if t.startswith("Fig. 10"))
    wait_until(lambda: session.preset_file.name == "fig10" and switched(session, before), SLOW_S, "Fig. 10 stepping")
    motion = session.sim.motion
    path = np.array([motion.state(t).position for t in np.linspace(0.0, session.case.duration, 400)])
    # the page's frames of Fig. 10 only: the first reads can still show the switch's old LED (parked at X_d)
    on_path = lambda nodes: np.linalg.norm(path[:, :2] - nodes["/led"]["position"][:2], axis=1).min() < 0.02  # noqa: E731
    t0, seen, end = session.sim.t, [], deadline(SLOW_S)
    # the page's labels and LED as the path goes round: 6 s of it, and 4 reads of it at least (a loaded
    # page can take seconds per read)
    while (session.sim.t < t0 + 6.0 or len(seen) < 4) and time.perf_counter() < end:
        nodes = scene_nodes(page)
        if on_path(nodes):
            seen.append(nodes)
        time.sleep(0.5)
    assert len(seen) >= 4, f"the page showed Fig. 10's LED on its path in {len(seen)} reads"
    for nodes in seen:
        for name in ("/scale_bar/label", "/desired/label"):
            label = nodes[name]
            if not label["visible"]:
                continue
            box = label_box(label)
            assert distance_to_box(path, box).min() > 0.0, f"{name} {box} lies on the LED's path"
            led = nodes["/led"]["position"]
            assert distance_to_box(led, box)[0] > LED_GLOW, f"{name} {box} on the LED at {led[:2]}"
    assert any(n["/scale_bar/label"]["visible"] for n in seen), "the scale bar's label never shown"
    page.evaluate(FRAMES_JS, 2)
    screenshot_path.parent.mkdir(parents=True, exist_ok=True)
    screenshot_path.write_bytes(page.screenshot())
