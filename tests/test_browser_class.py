"""A class's walk through the app in real Chromium at 1280x720: reset, the status, switches, Reproduce.

One server and one tab for the module. Each test does what a teacher does (a click on the floor, a
button, a dropdown) and reads what the page holds: its scene tree (``page_scene``: every node, where
the page draws it, visible or not), the panel's text, the charts, screenshots.
"""

from __future__ import annotations

import time

import numpy as np
import pytest

from browser_util import BOX_JS, CLOSE_TOASTS_JS, SCENE_CANVAS, click_button, switched
from page_scene import scene_nodes, sphere_and_status
from polling import wait_for, wait_until

pytestmark = pytest.mark.browser

PRESET = "fig4"  # served once for the module (conftest: app, page, session)
VIEWPORT = {"width": 1280, "height": 720}
SLOW_S = 60.0  # s for the loaded page to show one action's outcome
INPUTS_JS = "() => Array.from(document.querySelectorAll('input')).map(i => i.value)"
# the value of each input labelled exactly ``label`` (the LED's "Motion", not the Objects folder's "Its motion")
LABELLED_JS = """label => Array.from(document.querySelectorAll("label[for]"))
    .filter(l => l.textContent.trim() === label)
    .map(l => document.getElementById(l.htmlFor)?.value ?? null)"""


def choose_preset(session, name: str) -> None:
    """The Preset dropdown on ``name``'s title, as the page sets it; back once its simulation steps."""
    if session.preset_file.name == name:
        return
    before = session.sim
    session.gui.preset.value = session.titles[session.names.index(name)]
    wait_until(
        lambda: session.preset_file.name == name and switched(session, before),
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
    wait_until(lambda: page.evaluate(LABELLED_JS, "Motion") == ["drag"], SLOW_S, "the Motion dropdown to say drag")
    parked = led_positions(page, 1.0)
    assert np.ptp(parked, axis=0).max() < 1e-6, "a parked LED moved"
    page.evaluate(CLOSE_TOASTS_JS)
    click_button(page, "Reset to preset", SLOW_S)
    wait_until(lambda: session.motion_mode == "oscillate", SLOW_S, "Reset to bring back the preset's motion")
    wait_until(
        lambda: page.evaluate(LABELLED_JS, "Motion") == ["oscillate"], SLOW_S, "the Motion dropdown to say oscillate"
    )
    inputs = page.evaluate(INPUTS_JS)
    assert "K_o = 0 N/m" in inputs, inputs
    assert session.case.label == "K_o = 0 N/m" and session.gui.pairs["ko"][0].value == 0.0
    x0 = np.array(session.sim.x0_world)
    # the page draws the LED moving (for as long as a loaded machine takes to show it sweep 0.15 m)
    seen: list = []
    swept = lambda: seen.append(scene_nodes(page)["/led"]["position"][:2]) or np.ptp(np.array(seen)[:, 0]) > 0.15  # noqa: E731
    wait_for(swept, SLOW_S, 0.1)
    moving = np.array(seen)
    assert np.all(np.abs(moving[:, 1] - x0[1]) < 1e-6), "the LED left its line y = y(0)"
    offset = moving[:, 0] - x0[0]
    assert np.all(np.abs(offset - 0.45) <= 0.3 + 1e-6), f"the LED beyond 0.45 +- 0.3 m: {offset.min():.3f}"
    assert np.ptp(offset) > 0.15, f"the LED hardly moved after Reset: {np.ptp(offset):.3f} m"
    page.screenshot(path=str(tmp_path / "reset.png"))


def _sphere_state(nodes: dict) -> tuple[bool, bool, bool]:
    """(orange sphere shown, blue sphere shown, spring shown) as the page holds its scene."""
    orange = next(n for name, n in nodes.items() if name.endswith("/virtual/sphere_in"))
    blue = next(n for name, n in nodes.items() if name.endswith("/virtual/sphere"))
    return orange["visible"], blue["visible"], nodes["/spring"]["visible"]


def test_the_status_says_what_the_scene_shows(page, session):
    """Fig. 4 oscillating: the LED enters and leaves the sphere each period (2 s). At every frame the page
    draws, the status line says "inside" exactly while the sphere the page shows is orange (a frame caught
    between the scene's update and the panel's render is followed by one that agrees)."""
    choose_preset(session, "fig4")
    frames, end = [], time.monotonic() + 180.0  # (a loaded machine's page draws a frame every few seconds)
    while time.monotonic() < end:
        frames += sphere_and_status(page, 5.0)
        says = [("object inside" in text) for _, _, text, _ in frames]
        if len(frames) >= 12 and set(says) == {True, False}:
            break
    assert set(says) == {True, False}, f"in {len(frames)} frames the LED never entered (or never left) the sphere"
    assert all(orange != blue for orange, blue, *_ in frames), "the sphere shown orange and blue at once (or neither)"
    wrong = [i for i, ((orange, *_), inside) in enumerate(zip(frames, says)) if orange != inside]
    lasting = [i for i in wrong if i + 1 in wrong]
    assert not lasting, (
        f"{len(wrong)} of {len(frames)} frames disagree, {len(lasting)} twice in a row: {frames[lasting[0]]!r}"
    )


def test_a_zero_virtual_impedance_draws_no_orange_sphere_nor_spring(app, page, session, tmp_path):
    """The contact preset's plain-impedance case (M_o = B_o = K_o = 0): the ball passes through the sphere
    and bumps the arm twice per pass (67 N, then 31 N). While the status says the LED is inside, the sphere
    the page draws stays blue and no spring is drawn; the status keeps the run's peak beside the last touch's."""
    choose_preset(session, "contact")
    assert session.case.label.startswith("plain impedance")
    frames, end = [], time.monotonic() + 240.0
    while time.monotonic() < end:
        frames += sphere_and_status(page, 5.0)
        inside = [f for f in frames if "object inside" in f[2]]
        if len(inside) >= 3 and session.sim.contact_run_peak > session.sim.contact_peak > 0.0:
            break
    assert inside, f"in {len(frames)} frames the ball never entered the sphere"
    assert all("virtual impedance zero" in text for _, _, text, _ in inside)
    assert not any(orange or spring for orange, _, _, spring in frames), "orange sphere or spring drawn"
    assert session.sim.contact_run_peak > session.sim.contact_peak > 0.0, "the run had no softer later touch"
    run_peak = f"peak of the run {session.sim.contact_run_peak:.1f} N"
    wait_until(lambda: any(run_peak in f[2] for f in sphere_and_status(page, 1.0)), SLOW_S, f"'{run_peak}' shown")
    page.screenshot(path=str(tmp_path / "contact_plain.png"))
