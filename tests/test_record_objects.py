"""Recordings draw every object and the camera, as the live page does: the serialized scene of the
``occlusion`` and ``two-objects`` presets, read back with ``recordings`` (not viser's reader), against
the run's CSV and the presets' own geometry.

occlusion (docs/presets.md), case "camera: the LED occluded": the LED 0.2 m along y from X(0), the
camera 1 m along y, the occluder (radius 0.05 m) along y = 0.28 m from x = −0.6 m at 0.2 m/s until it
stops at x = 0 (t = 3 s). It crosses the segment camera → LED when its centre is within its radius
of the line x = 0: from x = −0.05 m, t = 0.55 / 0.2 = 2.75 s on, the LED is hidden.
"""

from __future__ import annotations

import asyncio

import numpy as np
import pytest

from vbic_demo.record.recorder import record

import recordings
from tabs import close, read_until, tab_and_session

SECONDS, FPS = 4.0, 10.0


@pytest.fixture(scope="module")
def occlusion():
    return recordings.read(record("occlusion", 1, seconds=SECONDS, fps=FPS).viser_bytes())


def _row(run, t: float) -> int:
    return int(np.argmin(np.abs(run.column("t") - t)))


def _positions_match_the_csv(data, run, node: str, x: str, y: str) -> int:
    """Every recorded position of ``node`` is the CSV's (x, y) at its time; the number of them (the
    LED's first is where the scene is built, on X(0): ``build_scene``; the frames move it from there)."""
    moves = recordings.by_node(data, "SetPositionMessage")[node][1 if node == "/led" else 0 :]
    for t, message in moves:
        k = _row(run, t)
        np.testing.assert_allclose(message["position"][:2], (run.column(x)[k], run.column(y)[k]), atol=1e-6)
    return len(moves)


def test_the_occlusion_replay_draws_both_objects_where_the_run_has_them(occlusion, simulate):
    run = simulate("occlusion", case=1, duration=SECONDS)
    x0 = np.array((run.column("x")[0], run.column("y")[0]))  # X(0) (the arm starts at rest there)
    assert _positions_match_the_csv(occlusion, run, "/objects/1", "xo_1", "yo_1") >= 3.0 * FPS  # moving until 3 s
    assert _positions_match_the_csv(occlusion, run, "/led", "xo", "yo") >= 1
    moves = recordings.by_node(occlusion, "SetPositionMessage")["/objects/1"]
    for t, message in moves:  # the preset's path: in along y = 0.28 m at 0.2 m/s, stopping at x = 0
        expected = x0 + (min(-0.6 + 0.2 * t, 0.0), 0.28)
        np.testing.assert_allclose(message["position"][:2], expected, atol=2e-3)  # (its sample's step, 2.6 ms)
    (led,) = recordings.by_node(occlusion, "SetPositionMessage")["/led"][-1:]
    np.testing.assert_allclose(led[1]["position"][:2], x0 + (0.0, 0.2), atol=1e-9)


def test_the_occlusion_replay_has_the_camera_its_lines_of_sight_and_the_hidden_led(occlusion, simulate):
    run = simulate("occlusion", case=1, duration=SECONDS)
    x0 = np.array((run.column("x")[0], run.column("y")[0]))
    ((_, camera),) = recordings.by_node(occlusion, "SetPositionMessage")["/camera"]
    np.testing.assert_allclose(camera["position"][:2], x0 + (0.0, 1.0), atol=1e-9)
    assert [m["props"]["text"] for _, m in recordings.by_node(occlusion, "LabelMessage")["/camera/label"]] == ["camera"]
    sight = recordings.by_node(occlusion, "SceneNodeUpdateMessage")["/sight"]
    lines = [recordings.array(occlusion, m["updates"]["points"]).reshape(-1, 2, 3) for _, m in sight
             if "points" in m["updates"]]  # fmt: skip
    assert lines and all(len(segs) == 2 for segs in lines)  # camera → LED, camera → occluder
    assert all(np.allclose(segs[:, 0, :2], x0 + (0.0, 1.0), atol=1e-5) for segs in lines)
    # the hidden LED veiled and labelled from the first frame at or after 2.75 s, as the CSV's seen says
    shown = [
        (t, m["visible"]) for t, m in recordings.by_node(occlusion, "SetSceneNodeVisibilityMessage")["/led/hidden"]
    ]
    hidden_at = next(t for t, visible in shown if visible)
    t, seen = run.column("t"), run.column("seen")
    first_hidden = t[np.argmax(seen < 0.5)]
    assert first_hidden == pytest.approx(2.75, abs=2 * 0.0026)  # the geometry (module docstring)
    assert first_hidden <= hidden_at < first_hidden + 1.0 / FPS + 1e-9
    veil = [(t, m["visible"]) for t, m in recordings.by_node(occlusion, "SetSceneNodeVisibilityMessage")["/led/veil"]]
    assert [v for _, v in veil] == [False, True] and veil[1][0] == hidden_at


def test_the_two_objects_replay_draws_both_leds_where_the_run_has_them(simulate):
    data = recordings.read(record("two-objects", 0, seconds=3.0, fps=FPS).viser_bytes())
    run = simulate("two-objects", duration=3.0)
    assert _positions_match_the_csv(data, run, "/objects/1", "xo_1", "yo_1") >= 2.0 * FPS  # in until 2 s
    assert _positions_match_the_csv(data, run, "/led", "xo", "yo") >= 2.0 * FPS  # (LED 0 until 2.25 s)
    names = [m["props"]["text"] for _, m in recordings.by_node(data, "LabelMessage")["/objects/1/name"]]
    assert names == ["LED 1"]
    assert "/camera" not in recordings.by_node(data, "IcosphereMessage")  # no [sensor] camera: none drawn


def test_the_record_button_keeps_the_tabs_objects_and_one_added_meanwhile(serve):
    srv = serve("occlusion")

    async def scenario():
        tab, session = await tab_and_session(srv, labels=("Record seconds", "Record", "Add object"))
        got: dict = {}

        def observe(m: dict) -> None:
            if m["type"] == "FileTransferStartDownload":
                got[m["transfer_uuid"]] = {"size": m["size_bytes"], "parts": {}}
            elif m["type"] == "FileTransferPart" and m["transfer_uuid"] in got:
                got[m["transfer_uuid"]]["parts"][m["part_index"]] = m["content"]

        tab.on_message.append(observe)
        assert await read_until(tab, lambda: session.last_sample is not None, 60.0)
        await tab.set_control("Record seconds", 2.0)
        await tab.set_control("Record", True)
        assert await read_until(tab, lambda: session.recording.keeping, 60.0)
        await tab.set_control("Add object", True)  # object 2, while recording
        assert await read_until(tab, lambda: len(session.sim.objects) == 2, 60.0)
        done = lambda: any(sum(map(len, d["parts"].values())) >= d["size"] for d in got.values())  # noqa: E731
        assert await read_until(tab, done, 120.0), "no download"
        added = tuple(session.sim.objects[1].motion.target)
        await close(tab)
        return got, added

    got, added = asyncio.run(scenario())
    ((_, download),) = got.items()
    page = b"".join(download["parts"][k] for k in sorted(download["parts"])).decode()
    data = recordings.read(recordings.embedded(page))
    positions = recordings.by_node(data, "SetPositionMessage")
    assert len(positions["/objects/1"]) >= 2 and "/camera" in positions  # the occluder moves; the camera
    cores = recordings.by_node(data, "IcosphereMessage")
    assert "/objects/2/core" in cores  # drawn from the frame it was added on, where it sits
    np.testing.assert_allclose(positions["/objects/2"][-1][1]["position"][:2], added, atol=1e-6)
    sight = [m for _, m in recordings.by_node(data, "SceneNodeUpdateMessage")["/sight"] if "points" in m["updates"]]
    assert len(recordings.array(data, sight[-1]["updates"]["points"]).reshape(-1, 2, 3)) == 3  # to all three
