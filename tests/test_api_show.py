"""``Run.show()``: the run's 3-D replay as a notebook shows it, opened in Chromium with no network: the arm is drawn."""

import numpy as np
import pytest

import vbic_demo as vb

from browser_util import FRAME_CAP_JS, FRAME_HZ, FRAMES_JS, PAGE_TIMEOUT_MS, SCENE_CANVAS, pixels

pytestmark = pytest.mark.browser

LINK_RGB = np.array([0.2, 0.45, 0.8]) * 255  # kobelco3's links 1 and 3 (robots/kobelco3.urdf), the Fig. 9 arm


def arm_pixels(png: bytes) -> int:
    """Pixels of the arm's blue, shaded: hue and proportions of (0.2, 0.45, 0.8) whatever the lighting."""
    rgb = pixels(png).astype(float)
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    ratio = LINK_RGB / LINK_RGB[2]
    lit = b > 60
    return int(
        np.sum(
            lit & (np.abs(r / np.maximum(b, 1) - ratio[0]) < 0.12) & (np.abs(g / np.maximum(b, 1) - ratio[1]) < 0.12)
        )
    )


def test_show_is_an_inline_player_that_draws_the_arm(chromium, tmp_path):
    run = vb.simulate("fig9", duration=1.0, case="B_o = 20 N s/m")[0]
    replay = run.show()
    assert "<iframe" in replay._repr_html_()  # what Jupyter puts in the cell's output
    page = replay.html()
    assert "__VISER_EMBED_DATA__" in page and len(page.encode()) < 4e6
    path = tmp_path / "replay.html"
    path.write_text(page)
    outside: list[str] = []
    context = chromium.browser().new_context(viewport={"width": 900, "height": 700})
    try:
        context.route(
            "**/*",
            lambda route: (
                route.continue_()
                if route.request.url.startswith(("file:", "data:", "blob:"))
                else (outside.append(route.request.url), route.abort())
            ),
        )
        tab = context.new_page()
        tab.add_init_script(FRAME_CAP_JS % FRAME_HZ)
        tab.set_default_timeout(PAGE_TIMEOUT_MS)
        errors: list[str] = []
        tab.on("pageerror", lambda err: errors.append(str(err)))
        tab.goto(path.as_uri())
        tab.wait_for_selector(SCENE_CANVAS)
        count = 0
        for _ in range(20):  # the player loads the recording, then draws: a few frames at the capped rate
            tab.evaluate(FRAMES_JS, 3)
            shot = tab.screenshot()
            count = arm_pixels(shot)
            if count > 500:
                break
        (tmp_path / "replay.png").write_bytes(shot)
        assert count > 500, f"no arm in the replay (see {tmp_path / 'replay.png'})"
        assert not errors, errors
        assert outside == []  # no request left the file
    finally:
        context.close()
