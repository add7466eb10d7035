"""Every value a client sends is checked at one boundary: refused with one notification naming the control,
the session goes on, and Reset to preset always recovers. Over viser's websocket protocol (headless tabs)."""

from __future__ import annotations

import asyncio
import dataclasses
import math

import msgspec
import numpy as np
import pytest

from vbic_demo.web.server.boundary import check_frame, conformance

from polling import wait_for
from tabs import close, led_target, read_until, tab_and_session

pytestmark = pytest.mark.xdist_group("boundary")  # one process: the module's server starts once

NAN, INF = float("nan"), float("inf")
CONTROLS = ("Reset to preset", "Speed (x real time)", "K_n (N m/rad)")  # the panel has come when these have


@pytest.fixture(scope="module")
def server(serve_module):
    return serve_module("fig4")


def run(coro):
    return asyncio.run(coro)


# Past defects, as a hostile page would send them: per control, values in a burst.
SLIDER_DEFECTS = {
    "Speed (x real time)": [NAN, 0.0, -1.0],  # NaN paused for good, 0 / -1 froze the loop
    "Amplitude (m)": [1e308],  # OverflowError, inf trails
    "Period (s)": [NAN],
    "Direction (deg from x)": [INF],  # "math domain error"
    "zeta (-)": [NAN],  # NaN adaptive gains "diverged" with a misleading cause
    "omega_n (rad/s)": [NAN],
    "M_max (kg)": [NAN],
    "Preset": ["not a preset of this app"],  # "internal error"
    "K_o (N/m)": [1e9],  # far outside the slider's range
    "B_e (N s/m)": [-1e6],
    "M_e (kg)": ["12"],
    "Adaptive (replaces M_o, B_o, K_o)": [1],
}


def test_bad_values_are_refused_with_one_notification_naming_the_control(server):
    async def scenario():
        tab, session = await tab_and_session(server, CONTROLS)
        speed, params = session.pacing.speed, session.sim.params
        seen = {}
        for label, values in SLIDER_DEFECTS.items():
            before, count = tab.value(label), len(tab.notifications)
            for value in values:
                await tab.set_control(label, value)
            # its refusal is shown and the server's value restored (however late a loaded machine sends
            # them), then no second notification follows
            await read_until(tab, lambda c=count, b=before, x=label: len(tab.notifications) > c and tab.value(x) == b)
            await tab.read_for(0.25)
            seen[label] = (tab.notifications[count:], tab.value(label) == before)
        await tab.read_for(0.3)
        state = (seen, session.pacing.speed, session.sim.params, session.alive, session.error, speed, params)
        await close(tab)
        return state

    seen, speed_after, params_after, alive, error, speed, params = run(scenario())
    for label, (notes, restored) in seen.items():
        assert len(notes) == 1 and label in notes[0], (label, notes)
        assert restored, label  # the tab is shown the server's value again
    assert speed_after == speed and params_after is params  # nothing reached the session
    assert alive and error is None


def test_a_malformed_drag_is_refused_and_reset_to_preset_recovers(server):
    """``"position": [1.0]`` made every frame raise IndexError, and Reset could not recover."""

    async def scenario():
        tab, session = await tab_and_session(server, CONTROLS)
        bad = [[1.0], [NAN, 0.0, 0.0], [1e308, 0.0, 0.0], [INF, INF, INF], "x", None, [0.1, 0.1, 0.0, 0.0]]
        for position in bad:
            await tab.send(
                {
                    "type": "TransformControlsUpdateMessage",
                    "name": "/led_gizmo",
                    "wxyz": [1.0, 0.0, 0.0, 0.0],
                    "position": position,
                    "owner": tab.owner,
                }
            )
        await read_until(tab, lambda: tab.notifications)  # (the refusal; then no other for the burst)
        await tab.read_for(0.5)
        gizmo = np.array(session.scene.gizmo.position)
        await tab.set_control("Reset to preset", True)
        await tab.read_for(0.5)
        x_d = session.sim.x_desired_world
        await tab.drag("/led_gizmo", x_d[0] + 0.1, x_d[1])  # a good drag still moves the LED
        moved = lambda: (t := led_target(session)) is not None and np.allclose(t, (x_d[0] + 0.1, x_d[1]))  # noqa: E731
        await read_until(tab, moved)
        state = (
            list(tab.notifications),
            gizmo,
            session.alive,
            session.error,
            led_target(session),
            session.pacing.playing,
            x_d,
        )
        await close(tab)
        return state

    notes, gizmo, alive, error, target, playing, x_d = run(scenario())
    assert gizmo.shape == (3,) and np.all(np.isfinite(gizmo))
    assert len(notes) == 1 and "drag of /led_gizmo" in notes[0]  # one notification, not one per frame
    assert alive and error is None and playing
    assert target == pytest.approx((x_d[0] + 0.1, x_d[1]))


def test_a_drag_beyond_the_floor_is_refused_naming_the_limit(server):
    async def scenario():
        tab, session = await tab_and_session(server, CONTROLS)
        await tab.set_control("Motion", "drag")  # (fig4 opens oscillating)
        await asyncio.to_thread(wait_for, lambda: session.motion_mode == "drag" and led_target(session) is not None)
        before = led_target(session)
        await tab.drag("/led_gizmo", 1e6, 0.0)
        await read_until(tab, lambda: tab.notifications)  # (the refusal, however late; then nothing else)
        await tab.read_for(0.5)
        state = list(tab.notifications), before, led_target(session)
        await close(tab)
        return state

    notes, before, after = run(scenario())
    assert len(notes) == 1 and "x = 1e+06 m is outside" in notes[0]
    assert after == before


def test_nothing_but_a_value_may_be_changed_and_disabled_controls_take_nothing(server):
    async def scenario():
        tab, session = await tab_and_session(server, CONTROLS)
        uuid = tab.controls["Speed (x real time)"]
        await tab.send({"type": "GuiUpdateMessage", "uuid": uuid, "updates": {"max": 1e308}})
        await tab.send({"type": "GuiUpdateMessage", "uuid": uuid, "updates": {"value": 1.5, "min": -1e9}})
        await tab.set_control("Download CSV", True)  # disabled until a figure was reproduced
        await read_until(tab, lambda: len(tab.notifications) >= 2)
        await tab.read_for(0.3)
        state = list(tab.notifications), session.gui.speed.max, session.gui.speed.min
        await close(tab)
        return state

    notes, hi, lo = run(scenario())
    assert (lo, hi) == (0.1, 2.0)
    assert len(notes) == 2 and "Download CSV: the control is disabled" in notes[1]


def test_a_good_value_still_goes_through(server):
    """The boundary is not a wall: Speed 0.5 (inside [0.1, 2]) reaches the session."""

    async def scenario():
        tab, session = await tab_and_session(server, CONTROLS)
        await tab.set_control("Speed (x real time)", 0.5)
        ok = await asyncio.to_thread(wait_for, lambda: session.pacing.speed == 0.5)
        state = ok, list(tab.notifications)
        await close(tab)
        return state

    ok, notes = run(scenario())
    assert ok and notes == []


def raw(message: dict) -> bytes:
    return msgspec.msgpack.encode(message)


class NoTargets:
    def control(self, uuid):
        return None

    def gizmo(self, name):
        return None


@pytest.mark.parametrize(
    "frame, problem",
    [
        ("text", "text frames"),
        (b"\xc1", "not valid msgpack"),
        (raw([1, 2]), "no message type"),
        (raw({"type": "FileTransferStartUpload"}), "not accepted"),
        (raw({"type": "ViewerCameraMessage"}), "missing"),
        (raw({"type": "TransformControlsDragStartMessage", "name": "/led_gizmo", "bogus": 1}), "unknown field"),
        (
            raw(
                {
                    "type": "ScenePointerMessage",
                    "event_type": "click",
                    "ray_origin": [0, 0, NAN],
                    "ray_direction": [0, 0, -1],
                    "screen_pos": [[0.5, 0.5]],
                    "modifier": None,
                }
            ),
            "not a finite",
        ),
        (
            raw(
                {
                    "type": "ScenePointerMessage",
                    "event_type": "click",
                    "ray_origin": [0, 0, 1],
                    "ray_direction": [0, 0, 0],
                    "screen_pos": [[0.5, 0.5]],
                    "modifier": None,
                }
            ),
            "no usable direction",
        ),
        (b"\x00" * 70_000, "larger than any control sends"),
    ],
)
def test_malformed_frames_are_named(frame, problem):
    refusal = check_frame(frame, NoTargets())
    assert refusal is not None and problem in str(refusal)


def test_conformance_follows_the_message_annotations():
    from typing import Literal

    assert conformance([1, 2.5, 3], tuple[float, float, float]) is None
    assert "expected 3 values" in conformance([1.0], tuple[float, float, float])
    assert "not a finite number" in conformance(math.inf, float)
    assert "expected a number" in conformance(True, float)  # a bool is not a number
    assert conformance(None, tuple[float, float] | None) is None
    assert "expected one of" in conformance("drag", Literal["click", "rect-select"])


def test_every_event_type_has_exactly_one_handler():
    """The session's dispatch is checked at import (``events.exhaustive``); a new event without its
    handler, or a handler for no event, is a TypeError naming it."""
    from vbic_demo.web.panel import events
    from vbic_demo.web.session.session import Session

    assert set(Session.HANDLERS) == set(events.EVENT_TYPES)

    @dataclasses.dataclass(frozen=True)
    class Unheard:
        pass

    with pytest.raises(TypeError, match="missing \\['ValuesEdited'"):
        events.exhaustive({t: None for t in events.EVENT_TYPES[1:]})
    with pytest.raises(TypeError, match="unknown \\['Unheard'\\]"):
        events.exhaustive({**Session.HANDLERS, Unheard: None})


def test_an_oversized_frame_is_refused_from_its_header_and_the_server_goes_on(server):
    """viser reads frames up to 50 MiB; a tab never sends more than MAX_FRAME_BYTES. A 20 MB frame is refused
    by the parser from its length (close 1009, message too big) before it is read whole; a fresh tab works."""
    import websockets

    from vbic_demo.web.server.boundary import MAX_FRAME_BYTES

    def rss_kib() -> int:
        with open("/proc/self/status") as f:
            return next(int(line.split()[1]) for line in f if line.startswith("VmRSS"))

    async def scenario():
        tab, _ = await tab_and_session(server, CONTROLS)
        before = rss_kib()
        await tab.ws.send(b"\x80" + b"\0" * 20_000_000)
        with pytest.raises(websockets.ConnectionClosed) as closed:
            for _ in range(200):
                await tab.ws.recv()
        after = rss_kib()
        fresh, session = await tab_and_session(server, CONTROLS)
        alive = session.alive
        await close(fresh)
        return closed.value.rcvd, before, after, alive

    rcvd, before, after, alive = run(scenario())
    assert rcvd is not None and rcvd.code == 1009  # websocket "message too big"
    assert after - before < 20_000_000 // 1024 // 2  # the 20 MB were not read into the server
    assert alive and MAX_FRAME_BYTES < 20_000_000
