"""Several objects and occlusion in real Chromium: the occlusion preset's second object, its camera
with the lines of sight, the hidden LED drawn faded and labelled, one F_o,k arrow per object.

The preset (docs/presets.md): the LED 0.2 m along y, a camera 1 m along y, an occluder (radius 0.05 m)
coming in along x at y = 0.28 m and stopping on the line of sight, hiding the LED from t = 2.75 s.
What the page shows is compared with the sample the session drew it from.
"""

from __future__ import annotations

import numpy as np
import pytest

from page_scene import scene_nodes
from polling import wait_until

pytestmark = pytest.mark.browser

PRESET = "occlusion"  # served once for the module (conftest: app, page, session)
VIEWPORT = {"width": 1280, "height": 720}
SLOW_S = 90.0  # s for the loaded page to show one action's outcome (every core may be busy)


def _xy(node) -> np.ndarray:
    return np.asarray(node["position"][:2])


def _drawn(page) -> dict | None:
    """The page's nodes once the objects' and the camera's have arrived (None before)."""
    nodes = scene_nodes(page, points=True)
    return nodes if {"/camera", "/sight", "/objects/1", "/objects/1/name"} <= set(nodes) else None


def test_the_camera_and_the_second_object_are_drawn_where_they_are(session, page):
    nodes = wait_until(lambda: _drawn(page), SLOW_S, "the camera and the second object on the page")
    camera = np.asarray(session.sim.x0_world) + (0.0, 1.0)
    assert "/camera" in nodes and np.allclose(_xy(nodes["/camera"]), camera, atol=1e-6)
    assert nodes["/camera/label"]["text"] == "camera"
    assert nodes["/objects/1/name"]["text"] == "occluder" and nodes["/objects/1"]["visible"]
    lines = np.asarray(nodes["/sight"]["points"]).reshape(-1, 2, 3)
    assert len(lines) == 2  # camera → LED, camera → occluder
    assert np.allclose(lines[:, 0, :2], camera, atol=1e-5)


def test_the_hidden_led_is_faded_and_labelled_and_each_object_has_its_arrow(session, page):
    wait_until(lambda: session.last_sample is not None and session.last_sample.t > 3.6, SLOW_S * 2, "t > 3.6 s")

    def shown():
        nodes = scene_nodes(page, points=True)
        s = session.last_sample
        ok = nodes["/led/hidden"]["visible"] and nodes["/led/veil"]["visible"] and nodes["/object_force/1"]["visible"]
        return (nodes, s) if ok else None

    nodes, sample = wait_until(shown, SLOW_S, "the hidden LED and the occluder's arrow on the page")
    assert not sample.seen and sample.objects[0].seen  # what the page shows is what the run says
    assert nodes["/led/hidden"]["text"] == "hidden" and not nodes["/objects/1/hidden"]["visible"]
    assert not nodes["/object_force/0"]["visible"]  # the hidden LED pushes with nothing
    occluder = np.asarray(sample.objects[0].position)
    assert np.allclose(_xy(nodes["/objects/1"]), occluder, atol=0.02)  # (the page's frame may lag the sample)
    lines = np.asarray(nodes["/sight"]["points"]).reshape(-1, 2, 3)
    assert np.allclose(lines[1, 1, :2], _xy(nodes["/objects/1"]), atol=1e-5)  # the line ends on the occluder
