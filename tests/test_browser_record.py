"""*Record* in real Chromium: the user opens the Record folder, picks 2 s and clicks Record; the page gets a
download, ``fig4-recording.html``, whose recording turns the arm's URDF links over the 2 s asked for; opened
from ``file://`` with every other request blocked, it plays (two screenshots of its scene differ) with no
page error."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from vbic_demo.scenario.resources import robot

import recordings
from browser_util import CLOSE_TOASTS_JS, FRAME_CAP_JS, FRAME_HZ, PAGE_TIMEOUT_MS, SCENE_CANVAS, click_button, pixels
from polling import wait_for, wait_until

pytestmark = pytest.mark.browser

SECONDS = 2.0
# ms for the page to come back: it is made in the figure pool's niced process, whose first job may compile
# the physics (numba) at a tenth of a core's share while other programs keep the cores busy: minutes
PAGE_MADE_MS = 600_000
# a click on the folder's title bar: the element whose own text is the title (viser puts an icon beside it)
OPEN_FOLDER_JS = """title => [...document.querySelectorAll("body *")]
    .find(el => [...el.childNodes].some(n => n.nodeType === 3 && n.textContent.trim() === title))
    .click()"""


SHOWS_JS = """text => [...document.querySelectorAll("input")].some(e => e.value === text)"""


def test_record_in_the_page_downloads_a_page_that_plays_offline(serve, chromium, tmp_path):
    app = serve("fig4")
    with chromium.page(app.url, {"width": 1280, "height": 800}) as page:
        wait_until(lambda: len(app.sessions) == 1, 60, "the browser's session")
        (session,) = app.sessions.values()
        wait_until(lambda: session.last_sample, 60, "the simulation to step")
        page.evaluate(CLOSE_TOASTS_JS)
        page.evaluate(OPEN_FOLDER_JS, "Record")  # a click on the folder's title: it opens
        session.gui.record.seconds.value = SECONDS  # (the slider, as the page shows it)
        # the slider's new value on the page first (its row is redrawn), then the press, as a user does
        wait_until(lambda: page.evaluate(SHOWS_JS, f"{SECONDS:g}"), 60, "the 2 s on the Record slider")
        status = lambda: session.gui.record.status.content  # noqa: E731
        name = "fig4-recording.html"
        with page.expect_download(predicate=lambda d: d.suggested_filename == name, timeout=PAGE_MADE_MS) as download:
            for _ in range(3):  # a press the server never heard (its status unchanged) is pressed again
                click_button(page, "Record")
                if wait_for(lambda: status() != "" or session.recording.busy, 30):
                    break
            # the server's side first: its status says how the recording ended (a hang names where it stood)
            wait_for(lambda: status().startswith("Record ") and not session.recording.busy, PAGE_MADE_MS / 1000)
            assert status().startswith("Record done"), f"the recording did not end with its page: {status()!r}"
        path = tmp_path / download.value.suggested_filename
        download.value.save_as(path)
    assert path.name == name
    data = recordings.read(recordings.embedded(path.read_text()))
    assert data["durationSeconds"] == pytest.approx(SECONDS, abs=1e-3)  # from the press on, 2 s
    turns = recordings.by_node(data, "SetOrientationMessage")
    links = [j.find("child").get("link") for j in ET.parse(robot("planar4").urdf).getroot().iter("joint")][:4]
    for link in links:
        (node,) = [n for n in turns if n.endswith(f"/{link}")]
        angles = [2.0 * math.atan2(m["wxyz"][3], m["wxyz"][0]) for _, m in turns[node]]
        assert np.ptp(angles) > 1e-3, f"{link} does not turn in the recording"

    # the downloaded page, opened from the disk with the network cut off
    context = chromium.browser().new_context(viewport={"width": 900, "height": 600})
    outside, errors = [], []
    prefix = tmp_path.resolve().as_uri() + "/"

    def route(r) -> None:
        if r.request.url.startswith((prefix, "data:", "blob:")):
            r.continue_()
        else:
            outside.append(r.request.url)
            r.abort()

    context.route("**/*", route)
    try:
        player = context.new_page()
        player.add_init_script(FRAME_CAP_JS % FRAME_HZ)
        player.set_default_timeout(PAGE_TIMEOUT_MS)
        player.on("pageerror", lambda err: errors.append(str(err)))
        player.goto(path.resolve().as_uri())
        canvas = player.locator(SCENE_CANVAS).last

        def drawn() -> list:
            shot = pixels(canvas.screenshot())
            return [shot] if float(np.mean(shot.max(axis=2) - shot.min(axis=2) > 60)) > 0.002 else []

        (first,) = wait_until(drawn, PAGE_TIMEOUT_MS / 1000, "the recording's scene drawn")
        moved = lambda: float(np.mean(np.abs(pixels(canvas.screenshot()) - first).max(axis=2) > 40)) > 0.001  # noqa: E731
        wait_until(moved, PAGE_TIMEOUT_MS / 1000, "the recording playing")
    finally:
        context.close()
    assert outside == [] and errors == []
