"""A class's walk through the app in real Chromium at 1280x720: reset, the status, switches, Reproduce.

One server and one tab for the module. Each test does what a teacher does (a click on the floor, a
button, a dropdown) and reads what the page holds: its scene tree (``page_scene``: every node, where
the page draws it, visible or not), the panel's text, the charts, screenshots.
"""

from __future__ import annotations

import time

import numpy as np
import pytest

from browser_util import BOX_JS, CLOSE_TOASTS_JS, SCENE_CANVAS
from page_scene import scene_nodes
from polling import wait_until

pytestmark = pytest.mark.browser

VIEWPORT = {"width": 1280, "height": 720}
SLOW_S = 60.0  # s for the loaded page to show one action's outcome
INPUTS_JS = "() => Array.from(document.querySelectorAll('input')).map(i => i.value)"


@pytest.fixture(scope="module")
def app(serve_module):
    return serve_module("fig4")


@pytest.fixture(scope="module")
def page(app, chromium):
    with chromium.page(app.url, VIEWPORT) as pg:
        wait_until(lambda: len(app.sessions) == 1, 30, "the browser's session")
        yield pg


@pytest.fixture(scope="module")
def session(app, page):
    (s,) = app.sessions.values()
    wait_until(lambda: s.last_sample, SLOW_S, "the simulation to step")
    page.evaluate(CLOSE_TOASTS_JS)
    return s


def choose_preset(session, name: str) -> None:
    """The Preset dropdown on ``name``'s title, as the page sets it; back once its simulation steps."""
    if session.preset_file.name == name:
        return
    before = session.sim
    session.gui.preset.value = session.titles[session.names.index(name)]
    wait_until(
        lambda: session.preset_file.name == name and session.sim is not before and session.last_sample,
        SLOW_S,
        f"preset {name} loaded and stepping",
    )


def led_positions(page, seconds: float) -> np.ndarray:
    """The LED's world (x, y) as the page draws it, read for ``seconds`` of wall time."""
    seen, end = [], time.monotonic() + seconds
    while time.monotonic() < end:
        seen.append(scene_nodes(page)["/led"]["position"][:2])
        time.sleep(0.1)
    return np.array(seen)


def test_reset_restores_the_presets_motion_and_case(page, session, tmp_path):
    """Fig. 4, K_o = 0: a click on the floor parks the LED (Motion: drag); *Reset to preset* brings back
    the case's own motion: the Motion dropdown says oscillate, the case stays K_o = 0 N/m, and the LED
    the page draws moves again along the preset's line, X(0) + (0.45 ± 0.3, 0) m."""
    choose_preset(session, "fig4")
    session.gui.case.value = "K_o = 0 N/m"
    wait_until(lambda: session.case.label == "K_o = 0 N/m", SLOW_S, "the case K_o = 0")
    box = page.evaluate(BOX_JS, SCENE_CANVAS)
    page.mouse.click(box["x"] + 0.25 * box["width"], box["y"] + 0.85 * box["height"])  # the floor, off the arm
    wait_until(lambda: session.motion_mode == "drag", SLOW_S, "the click to park the LED (drag)")
    wait_until(lambda: "drag" in page.evaluate(INPUTS_JS), SLOW_S, "the Motion dropdown to say drag")
    parked = led_positions(page, 1.0)
    assert np.ptp(parked, axis=0).max() < 1e-6, "a parked LED moved"
    page.evaluate(CLOSE_TOASTS_JS)
    page.get_by_role("button", name="Reset to preset").click(timeout=120_000)
    wait_until(lambda: session.motion_mode == "oscillate", SLOW_S, "Reset to bring back the preset's motion")
    wait_until(lambda: "oscillate" in page.evaluate(INPUTS_JS), SLOW_S, "the Motion dropdown to say oscillate")
    inputs = page.evaluate(INPUTS_JS)
    assert "drag" not in inputs and "K_o = 0 N/m" in inputs, inputs
    assert session.case.label == "K_o = 0 N/m" and session.gui.pairs["ko"][0].value == 0.0
    x0 = np.array(session.sim.x0_world)
    moving = led_positions(page, 6.0)
    assert np.all(np.abs(moving[:, 1] - x0[1]) < 1e-6), "the LED left its line y = y(0)"
    offset = moving[:, 0] - x0[0]
    assert np.all(np.abs(offset - 0.45) <= 0.3 + 1e-6), f"the LED beyond 0.45 +- 0.3 m: {offset.min():.3f}"
    assert np.ptp(offset) > 0.15, f"the LED hardly moved after Reset: {np.ptp(offset):.3f} m"
    page.screenshot(path=str(tmp_path / "reset.png"))
