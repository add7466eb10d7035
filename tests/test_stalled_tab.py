"""A tab that stops reading (a frozen laptop, a hostile client) costs the server a bounded amount of
memory and nothing of the other tabs' frames; when it reads again it gets the current scene."""

from __future__ import annotations

import asyncio
import socket

import viser
import websockets

from vbic_demo.bench.ws_client import CAMERA, HeadlessClient, decode
from vbic_demo.web.viser_ext import frame_channel, gate
from vbic_demo.web.viser_ext.pose_wire import message_buffer

from tabs import read_until

LIMIT = 64 * 1024  # MAX_UNSENT for this test: bytes unsent in a socket past which frames take viser's path
FRAMES = 150  # frames the other tab gets while the stalled one reads nothing (5 s at FRAME_HZ)


def test_a_tab_that_stops_reading_is_held_to_a_bound_and_the_others_keep_their_frames(serve, monkeypatch):
    monkeypatch.setattr(frame_channel, "MAX_UNSENT", LIMIT)
    srv = serve("fig4")
    written: list = []
    real = frame_channel.write
    monkeypatch.setattr(
        frame_channel, "write", lambda to, m: written.append((to.client_id, real(to, m))) or written[-1][1]
    )

    async def main():
        sock = socket.socket()
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)  # (before connecting: a small window)
        sock.connect(("127.0.0.1", srv.port))
        stalled = await websockets.connect(
            f"ws://127.0.0.1:{srv.port}", sock=sock, subprotocols=[f"viser-v{viser.__version__}"], max_size=None,
            max_queue=1,  # (its library stops reading once one message waits unread)
        )  # fmt: skip
        await stalled.send(__import__("msgspec").msgpack.encode(CAMERA))
        async with HeadlessClient(srv.port) as other:
            # both tabs open, their sessions running (however long a loaded machine takes to build them)
            both = lambda: len(srv.sessions) == 2 and len(srv.server.get_clients()) == 2 and other.frames  # noqa: E731
            assert await read_until(other, both, timeout=120.0), "the two tabs' sessions never ran"
            connections = {cid: gate.connection(srv.server, cid) for cid in srv.server.get_clients()}
            server_side = connections[min(connections)].transport.get_extra_info("socket")  # (it came first)
            server_side.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, 4096)  # a slow link: the kernel holds little
            worst = {cid: 0 for cid in connections}  # the most bytes unsent in each socket, all along the stall

            def unsent() -> int:
                for cid, c in connections.items():
                    worst[cid] = max(worst[cid], c.transport.get_write_buffer_size())
                return max(worst.values())

            # the stalled tab reads nothing all along: its socket fills, and then the other tab still gets
            # FRAMES frames (a tab held up behind it gets none; the bound only ends a hang)
            await read_until(other, lambda: unsent() > LIMIT // 2, timeout=120.0)
            frames = other.frames

            def got_them() -> bool:
                unsent()  # (still sampled)
                return other.frames >= frames + FRAMES

            await read_until(other, got_them, timeout=180.0)
            got = other.frames - frames
            buffers = {
                cid: len(message_buffer(client.scene).message_from_id)
                for cid, client in srv.server.get_clients().items()
            }
            # it reads again: what was queued for it arrives, and then new frames
            last = None
            while last is None:
                try:
                    frame = await asyncio.wait_for(stalled.recv(), timeout=120.0)
                except TimeoutError:
                    break
                last = [m for m in decode(frame) if m["type"] == "SetOrientationMessage"] or last
            await stalled.close()
            return got, worst, buffers, last

    got, unsent, buffers, last = asyncio.run(main())
    assert got >= FRAMES, f"the other tab got {got} frames in 180 s while one tab stalled"
    worst = max(unsent.values())
    assert worst > LIMIT // 2, f"the stalled tab's socket never filled ({unsent}): the test did not stall it"
    # (a frame is a few kB, a chart update ~8 kB each: past the limit, at most a frame's worth more; without
    # the limit this socket held 255 kB after 5 s, growing ~50 kB/s; the stall here lasts at least as long
    # on a quiet machine: FRAMES frames at FRAME_HZ after the socket filled)
    assert worst <= LIMIT + 64 * 1024, f"unsent bytes grew past the bound: {unsent}"
    assert max(buffers.values()) < 300, f"viser's buffer for the stalled tab grew: {buffers}"
    assert last, "the stalled tab got the arm's frames again once it read"
