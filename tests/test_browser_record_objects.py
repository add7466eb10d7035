"""The occlusion preset's replay in real Chromium: the page ``vbic-demo record`` makes, opened from the disk,
draws both objects, the camera and its lines of sight as the live page does, and while the occluder stands
on the line of sight the LED veiled and labelled *hidden*. Read from the page's own scene (``page_scene``)
as it plays, against the preset's geometry: the camera 1 m along y from X(0), the LED 0.2 m, the occluder
(radius 0.05 m) along y = 0.28 m, hiding the LED while its centre is within 0.05 m of x = X(0)'s.
"""

from __future__ import annotations

import numpy as np
import pytest

from vbic_demo.record.recorder import record

from browser_util import CLOSE_TOASTS_JS, PAGE_TIMEOUT_MS
from page_scene import scene_nodes
from polling import wait_until

pytestmark = pytest.mark.browser

X0 = np.array((0.4, 0.0))  # m: the preset's X(0) (q0 of Fig. 9's arm), to 1 mm


def test_the_occlusion_replay_page_shows_both_objects_the_camera_and_the_hidden_led(
    chromium, tmp_path, screenshot_path
):
    path = tmp_path / "occlusion.html"
    path.write_text(record("occlusion", 1, seconds=4.0, fps=10.0).html())
    with chromium.page(path.resolve().as_uri(), {"width": 1100, "height": 750}) as page:

        def hidden():  # a frame of the replay with the LED hidden behind the occluder
            nodes = scene_nodes(page, points=True)
            wanted = {"/objects/1", "/camera", "/sight", "/led", "/led/hidden", "/led/veil"}
            if not wanted <= set(nodes) or not nodes["/led/hidden"]["visible"]:
                return None
            return nodes

        play = page.locator("button.mantine-ActionIcon-root").first  # the player's play/pause

        def paused_there():  # paused on such a frame (else played on past it: play again, wait for the next)
            if hidden() is None:
                return None
            play.click(timeout=PAGE_TIMEOUT_MS)
            nodes = hidden()
            if nodes is None:
                play.click(timeout=PAGE_TIMEOUT_MS)
            return nodes

        nodes = wait_until(paused_there, PAGE_TIMEOUT_MS / 1000, "the replay paused with the LED hidden")
        page.evaluate(CLOSE_TOASTS_JS)
        screenshot_path.parent.mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(screenshot_path))
    xy = {name: np.asarray(nodes[name]["position"][:2]) for name in ("/objects/1", "/camera", "/led")}
    np.testing.assert_allclose(xy["/camera"], X0 + (0.0, 1.0), atol=2e-3)
    np.testing.assert_allclose(xy["/led"], X0 + (0.0, 0.2), atol=2e-3)
    assert abs(xy["/objects/1"][1] - (X0[1] + 0.28)) < 2e-3  # on its path
    assert abs(xy["/objects/1"][0] - X0[0]) < 0.05 + 0.02 + 2e-3  # on the line of sight (the frame: 0.1 s, 2 cm)
    assert nodes["/led/veil"]["visible"] and nodes["/objects/1"]["visible"] and nodes["/camera"]["visible"]
    lines = np.asarray(nodes["/sight"]["points"]).reshape(-1, 2, 3)
    assert len(lines) == 2 and np.allclose(lines[:, 0, :2], xy["/camera"], atol=1e-5)  # camera → each object
