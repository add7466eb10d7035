"""A bounded fuzz of what a tab can send: 500 rounds of random, extreme and malformed slider values, drags,
clicks and raw frames over viser's websocket protocol. The server stays up with no traceback, no message it
sends holds a non-finite number, and a fresh tab still gets a working panel."""

from __future__ import annotations

import asyncio
import logging
import math
import random
import time

import msgspec
from test_nonfinite import Watch

from vbic_demo.bench.sessions import free_port
from vbic_demo.bench.ws_client import HeadlessClient
from vbic_demo.web.server.server import DemoServer

ROUNDS = 500
SKIP = {"Reproduce figure", "Download CSV"}  # a figure run is a separate process's minute, not input handling
EXTREME = [math.nan, math.inf, -math.inf, 1e308, -1e308, 5e-324, -0.0, 0.0, 2**64 - 1, -(2**63)]
MALFORMED = ["abc", "", None, [], {}, [1.0, 2.0], True, False, {"value": 1.0}, "1e3"]
PANEL = {"Preset", "Reset to preset", "Speed (x real time)", "K_n (N m/rad)"}


class Props:
    """The props of each control as the server created it (type, range, options), by label."""

    def __init__(self) -> None:
        self.by_label: dict[str, dict] = {}

    def __call__(self, message: dict) -> None:
        props = message.get("props")
        if message["type"].startswith("Gui") and isinstance(props, dict) and "label" in props:
            self.by_label[props["label"]] = {"type": message["type"], **props}


def a_value(rng: random.Random, props: dict):
    """A random, extreme or malformed value for one control (a valid one a third of the time)."""
    roll = rng.random()
    if roll < 0.35:
        if "options" in props and props["options"]:
            return rng.choice(list(props["options"]))
        if "min" in props and isinstance(props["min"], list):  # a vector control (R(phi)'s axis)
            return [rng.uniform(lo, hi) for lo, hi in zip(props["min"], props["max"])]
        if "min" in props and props["min"] is not None:
            return rng.uniform(props["min"], props["max"])
        return rng.choice([True, False])
    if roll < 0.55:
        return rng.uniform(-1e4, 1e4)
    if roll < 0.8:
        return rng.choice(EXTREME)
    return rng.choice(MALFORMED)


def a_message(rng: random.Random, tab: HeadlessClient, props: Props) -> bytes | str:
    roll = rng.random()
    if roll < 0.55:
        label = rng.choice([k for k in tab.controls if k not in SKIP])
        if label == "Preset" and rng.random() < 0.9:
            label = "Speed (x real time)"  # a preset load is a whole new simulation: keep them rare
        updates = {"value": a_value(rng, props.by_label.get(label, {}))}
        if rng.random() < 0.05:
            updates = {rng.choice(["min", "max", "options", "disabled"]): a_value(rng, {})}
        return msgspec.msgpack.encode({"type": "GuiUpdateMessage", "uuid": tab.controls[label], "updates": updates})
    if roll < 0.8:
        coordinate = lambda: rng.choice([rng.uniform(-3, 3), rng.uniform(-3, 3), *EXTREME, *MALFORMED[:3]])
        position = rng.choice([[coordinate(), coordinate(), 0.0], [coordinate()], [], "x", None, [0.5, 0.2, 0.0]])
        return msgspec.msgpack.encode(
            {
                "type": "TransformControlsUpdateMessage",
                "name": "/led_gizmo",
                "wxyz": [1.0, 0.0, 0.0, 0.0],
                "position": position,
                "owner": tab.owner,
            }
        )
    if roll < 0.92:
        ray = lambda: [rng.choice([rng.uniform(-3, 3), *EXTREME[:4]]) for _ in range(3)]
        return msgspec.msgpack.encode(
            {
                "type": "ScenePointerMessage",
                "event_type": "click",
                "ray_origin": rng.choice([ray(), [0.5, 0.2, 3.0]]),
                "ray_direction": rng.choice([ray(), [0.0, 0.05, -1.0]]),
                "screen_pos": [[0.5, 0.5]],
                "modifier": None,
            }
        )
    junk = [
        b"\xc1\xc1",
        bytes(rng.randrange(256) for _ in range(40)),
        "a text frame",
        msgspec.msgpack.encode({"type": "NoSuchMessage"}),
        msgspec.msgpack.encode([1, 2, 3]),
        msgspec.msgpack.encode({"type": "ViewerCameraMessage", "wxyz": [math.nan] * 4}),
    ]
    return rng.choice(junk)


def test_fuzz_500_rounds_keeps_the_server_up_finite_and_serving(caplog, capfd):
    caplog.set_level(logging.WARNING)
    srv = DemoServer(port=free_port(), preset="fig4")
    rng = random.Random(2026)
    watch, props = Watch(), Props()
    try:

        async def scenario():
            async with HeadlessClient(srv.port) as tab:
                tab.on_message += [watch, props]
                while not PANEL <= set(tab.controls):
                    await tab.read_for(0.1)
                t0 = time.perf_counter()
                for round_ in range(ROUNDS):
                    await tab.ws.send(a_message(rng, tab, props))
                    if round_ % 10 == 9:
                        await tab.read_for(0.02)
                await tab.read_for(1.0)
                fuzz_seconds = time.perf_counter() - t0
                sessions = list(srv.sessions.values())
                alive = [s.alive for s in sessions]
                errors = [s.error for s in sessions]
                notes = len(tab.notifications)
            # a fresh tab: a whole panel, and a slider that reaches its session (K_o = 100 N/m)
            async with HeadlessClient(srv.port) as fresh:
                while not PANEL <= set(fresh.controls):
                    await fresh.read_for(0.1)
                while not srv.sessions:  # (its panel is sent while the session is still being built)
                    await fresh.read_for(0.1)
                newest = max(srv.sessions.items())[1]
                await fresh.set_control("K_o (N/m)", 100.0)
                for _ in range(50):
                    await fresh.read_for(0.1)
                    if (applied := newest.sim.params.virtual.K[0, 0]) == 100.0:
                        break
            return fuzz_seconds, alive, errors, notes, applied

        fuzz_seconds, alive, errors, notes, applied = asyncio.run(scenario())
    finally:
        srv.close()
    out = capfd.readouterr()
    logs = caplog.text
    print(
        f"\nfuzz: {ROUNDS} rounds in {fuzz_seconds:.2f} s, {watch.messages} messages checked, "
        f"{len(srv.gate.refused)} refused, {notes} notifications, errors {errors}"
    )
    assert alive == [True], (alive, errors)
    assert not any(e and e.startswith("internal error") for e in errors), errors
    assert watch.messages > 500 and watch.bad == [], watch.bad[:5]
    assert "Traceback" not in out.out + out.err + logs, (out.err + logs)[-2000:]
    assert 0 < notes <= len(srv.gate.refused)
    assert applied == 100.0, "a fresh tab's K_o slider did not reach its session"
