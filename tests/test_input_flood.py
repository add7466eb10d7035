"""One tab flooding valid inputs (slider values, preset switches) leaves every other tab its frames, per tab
and with ``--shared``; once the flooder leaves, nothing of its flood is still being worked off.

The other tab's frames are counted while the flooder is quiet (the baseline) and while it floods, in the
same run and for the same time: a flood that took the loop (as 20,000 K_o values once did, for 12 s) leaves
it none. Quiet and flooded windows alternate (ROUNDS of each, a settling gap after each flood): other
programs that load the machine in bursts then thin both counts alike, as an A/B comparison's alternation
does. The flooder runs in a thread of its own, with its own event loop, sending as fast as its socket
takes the messages (bounded: at most FLOOD_MESSAGES in all).
"""

from __future__ import annotations

import asyncio
import socket
import struct
import threading
import time

import msgspec
import pytest

from vbic_demo.bench.ws_client import HeadlessClient

from tabs import close, open_tab, read_until, tab_and_session

WINDOW_S = 1.5  # s of frames counted per window, quiet and flooded (longer while a quiet one gets under QUIET_FRAMES)
ROUNDS = 3  # quiet and flooded windows, alternating
SETTLE_S = 0.5  # s after a flood before the next quiet window (a switch still debounced is applied then)
QUIET_FRAMES = 3  # the least a quiet window counts: on a loaded machine 1.5 s can hold 1, too few to compare
FLOOD_MESSAGES = 20_000
BATCH = 100  # frames written at once
KEPT = 1 / 3  # the share of its quiet frames the other tab keeps at least: a frozen tab kept under a tenth
# (3 of 29), a contained flood 43-100 % on a machine busy with other work (docs/performance.md)
PRESET = "fig10"  # the LED runs along a path: every frame moves it


class PoseFrames:
    """Counts the websocket frames of a tab that move the LED."""

    def __init__(self, tab: HeadlessClient) -> None:
        self.tab, self.seen = tab, set()
        tab.on_message.append(self)

    def __call__(self, message: dict) -> None:
        if message["type"] == "SetPositionMessage" and message["name"] == "/led":
            self.seen.add(self.tab.frames)

    async def count(self, seconds: float) -> int:
        before = len(self.seen)
        await self.tab.read_for(seconds)
        return len(self.seen) - before


class Flooder(threading.Thread):
    """A tab of its own (its own thread and event loop) that sets ``control`` to each of ``values`` in turn,
    as fast as its socket takes them, while ``go`` is set (at most FLOOD_MESSAGES in all); it leaves at
    ``done``."""

    def __init__(self, port: int, control: str, values: list) -> None:
        super().__init__(daemon=True)
        self.port, self.control, self.values = port, control, values
        self.ready, self.go, self.done = threading.Event(), threading.Event(), threading.Event()
        self.sent = 0
        self.error: BaseException | None = None

    def run(self) -> None:
        try:
            asyncio.run(self._main())
        except BaseException as err:  # (reported by the test)
            self.error = err
            self.ready.set()

    async def _main(self) -> None:
        tab = await HeadlessClient(self.port).__aenter__()
        # (it leaves by aborting its connection: no closing handshake behind its flood)
        assert await read_until(tab, lambda: self.control in tab.controls, 30), "the flooder got no panel"
        uuid = tab.controls[self.control]
        await tab.read_for(0.5)
        frames = [_masked(msgspec.msgpack.encode(_update(uuid, v))) for v in self.values]
        self.ready.set()
        while not self.done.is_set():
            if not self.go.is_set() or self.sent >= FLOOD_MESSAGES:
                await tab.read_for(0.02)  # (quiet: it reads what the server sends it, as a tab does)
                continue
            batch = min(BATCH, FLOOD_MESSAGES - self.sent)
            tab.ws.transport.write(b"".join(frames[(self.sent + i) % len(frames)] for i in range(batch)))
            self.sent += batch
            await tab.ws.drain()  # (as fast as the server's socket takes them)
        # the tab closes mid-flood, its socket reset (SO_LINGER 0): what it still held is dropped
        sock = tab.ws.transport.get_extra_info("socket")
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
        tab.ws.transport.abort()


def _update(uuid: str, value) -> dict:
    return {"type": "GuiUpdateMessage", "uuid": uuid, "updates": {"value": value}}


def _masked(payload: bytes) -> bytes:
    """A client's binary websocket frame of ``payload`` (masked with a zero key: any key is valid), built
    once: the flood then costs the test's process little CPU (it runs on the server's cores)."""
    head = bytes([0x82, 0x80 | len(payload)]) if len(payload) < 126 else bytes([0x82, 0xFE]) + len(payload).to_bytes(2)
    return head + b"\0\0\0\0" + payload


async def _until(predicate, timeout: float) -> bool:
    end = time.perf_counter() + timeout
    while not predicate() and time.perf_counter() < end:
        await asyncio.sleep(0.05)
    return bool(predicate())


def _flooded(srv, control: str, values: list) -> tuple[int, int, int]:
    """(the other tab's frames while the flooder is quiet, while it floods, the flood's messages)."""

    async def main():
        # (per tab: once its session is stored, the flooder's is the one added after; --shared: the one session)
        victim = await open_tab(srv) if srv.shared else (await tab_and_session(srv))[0]
        try:
            poses = PoseFrames(victim)
            before = set(srv.sessions)
            flooder = Flooder(srv.port, control, values)
            flooder.start()
            while not flooder.ready.is_set():
                await victim.read_for(0.05)
            assert flooder.error is None, f"the flooder failed: {flooder.error!r}"
            await victim.read_for(1.0)
            quiet = flooded = 0
            for _ in range(ROUNDS):
                # a quiet window: WINDOW_S, or as long as the quiet tab takes to get QUIET_FRAMES (a loaded
                # machine); then a flooded one as long
                start, first = time.perf_counter(), len(poses.seen)
                enough = lambda first=first: len(poses.seen) - first >= QUIET_FRAMES  # noqa: E731
                assert await read_until(victim, enough, 20), "no frames in a quiet window"
                await victim.read_for(WINDOW_S - (time.perf_counter() - start))
                window = time.perf_counter() - start
                quiet += len(poses.seen) - first
                flooder.go.set()
                flooded += await poses.count(window)
                flooder.go.clear()
                await victim.read_for(SETTLE_S)
            flooder.done.set()
            while flooder.is_alive():
                await victim.read_for(0.05)
            assert flooder.error is None, f"the flooder failed: {flooder.error!r}"
            # gone: its session stopped, nothing of its flood left to work off (a generous bound: it fails
            # only when the flood is still being handled long after the flooder left)
            assert await _until(lambda: set(srv.sessions) == before, 20), "the flooder's session stayed"
            assert await _until(lambda: all(s.events.empty() for s in srv.sessions.values()), 20), "inputs pending"
            assert await _until(lambda: len(srv.server.get_clients()) == 1, 20), "the flooder's client stayed"
            after = len(poses.seen)
            assert await read_until(victim, lambda: len(poses.seen) > after, 20), "no frame once the flooder left"
            return quiet, flooded, flooder.sent
        finally:
            await close(victim)

    return asyncio.run(main())


K_O = [100.0 + (i % 50) for i in range(50)]  # in range, each a change


@pytest.mark.parametrize("shared", [False, True], ids=["per tab", "--shared"])
def test_a_flood_of_slider_values_leaves_the_other_tab_its_frames(serve, shared):
    srv = serve(PRESET, shared=shared)
    quiet, flooded, sent = _flooded(srv, "K_o (N/m)", K_O)
    print(f"\nK_o flood ({'shared' if shared else 'per tab'}): {sent} values; other tab {quiet} -> {flooded} frames")
    assert sent > 1000, f"the flooder sent only {sent} values: it did not flood"
    assert flooded >= KEPT * quiet, f"the other tab got {flooded} frames while flooded, {quiet} before"
    assert quiet > 0


def test_a_flood_of_preset_switches_leaves_the_other_tab_its_frames(serve):
    srv = serve(PRESET)
    titles = [srv.titles[srv.names.index(n)] for n in ("fig4", "fig5", "fig6")]
    quiet, flooded, sent = _flooded(srv, "Preset", titles)
    print(f"\npreset flood: {sent} switches; other tab {quiet} -> {flooded} frames")
    assert sent > 60, f"the flooder sent only {sent} switches"
    assert flooded >= KEPT * quiet, f"the other tab got {flooded} frames while flooded, {quiet} before"
