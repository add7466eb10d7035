"""A tab's frame as one websocket message, written by viser's event loop itself when nothing of viser's
is waiting to go to that tab.

viser 1.1 sends a tab's messages through its per-client buffer: every push takes the buffer's lock
and computes its coalescing keys, and the buffer's sender task wakes, windows, serializes and writes
them, with an ``asyncio.wait``, a timer and, after a flush, a new task per window. Measured by thread
CPU time at 30 tabs (2 cores): ~300 µs of viser's loop thread per frame sent, and ~50 µs of pushes
in the scheduler's. Here the messages ``pose_wire`` makes while a frame is drawn are collected
(``collecting``, ``collected_for``), and on viser's loop (``deliver``) encoded as viser's sender encodes a window
(msgpack of the messages' dicts, zstd, the binary buffers 8-byte aligned behind) and written to the
tab's websocket in one call.

Only when that keeps viser's order: if the tab's buffer holds anything not yet sent (a scene being
rebuilt, a viser setter's message in the frame, an atomic block open), or a slow client has more than
``MAX_UNSENT`` bytes waiting in its socket, or a scene serializer records the tab, the frame's
messages are pushed into the buffer behind the rest and go out in viser's order and pace. A message
for a node or GUI element removed since it was made is dropped (no ghost node re-made on the page).
A server-wide view (``--shared``) is never collected: viser replays its broadcast buffer to every tab
that connects.

Private viser names used here: ``viser.infra._infra._append_aligned_buffers``, ``_owner``,
``_websock_interface``, ``_viser_server``, ``_websock_server``, ``_live_connections``, ``_record_handles``,
the message buffer's ``done``, ``atomic_counter``, ``generator_cursors``, ``message_counter``.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import NamedTuple

import msgspec
import viser
import zstandard
from viser.infra._infra import _append_aligned_buffers
from websockets.protocol import State

from . import contract

__all__ = ["MAX_UNSENT", "PRIVATE", "Route", "collected_for", "collecting", "deliver", "encode", "route", "write"]

PRIVATE = (
    "viser.infra._infra._append_aligned_buffers",
    "_owner",
    "_websock_interface",
    "_viser_server",
    "_websock_server",
    "_live_connections",
    "_record_handles",
)

MAX_UNSENT = 1 << 20  # bytes waiting in a tab's socket past which its frames take viser's path (flow control)


class Route(NamedTuple):
    """Where one tab's frames go: its message buffer and interface, and its websocket's key."""

    buffer: object  # viser's AsyncMessageBuffer of the client
    interface: object  # its WebsockClientConnection (what queue_message pushes into the buffer)
    client_id: int
    server: object  # viser's WebsockServer (its live connections: the websockets)


def route(scene_api) -> Route | None:
    """The route of a client's scene API; None for the server's (a ``--shared`` view), or without viser's
    contract (``contract.fast()``)."""
    if not contract.fast():
        return None
    owner = scene_api._owner
    if not isinstance(owner, viser.ClientHandle):
        return None
    interface = scene_api._websock_interface
    return Route(interface.get_message_buffer(), interface, owner.client_id, owner._viser_server._websock_server)


_collecting = threading.local()  # .frame: (route, [(element state, message), …]) being drawn on this thread


@contextmanager
def collecting(to: Route, frame: list) -> Iterator[list]:
    """Collect the messages made on this thread for ``to``'s tab (``collected_for``) into ``frame``."""
    outer = getattr(_collecting, "frame", None)
    _collecting.frame = (to, frame)
    try:
        yield frame
    finally:
        _collecting.frame = outer


def collected_for(api) -> list | None:
    """The frame being collected on this thread for the tab of ``api`` (its scene or GUI API), or None:
    a message made now for that tab is appended there as (its node's or element's state, message)."""
    current = getattr(_collecting, "frame", None)
    if current is not None and current[0].interface is getattr(api, "_websock_interface", None):
        return current[1]
    return None


def deliver(to: Route, frames: list[list]) -> None:
    """Send ``frames`` (oldest first) to ``to``'s tab: each in one websocket message if viser has
    nothing waiting for it, else pushed into viser's buffer. Runs on viser's event loop."""
    for frame in frames:
        messages = [message for state, message in frame if not state.removed]
        if messages and not write(to, messages):
            for message in messages:
                to.interface.queue_message(message)


def write(to: Route, messages: list) -> bool:
    """Write ``messages`` to the tab's websocket as one window; False if they must take viser's path."""
    buffer, connection = to.buffer, to.server._live_connections.get(to.client_id)
    if connection is None or buffer.done or connection.protocol.state is not State.OPEN:
        return True  # the tab left, or is leaving: nothing more reaches it (dropped)
    drained = buffer.atomic_counter == 0 and buffer.generator_cursors.get(to.client_id) == buffer.message_counter - 1
    if not drained or to.interface._record_handles or connection.transport.get_write_buffer_size() > MAX_UNSENT:
        return False
    connection.protocol.send_binary(encode(messages))
    try:
        connection.send_data()
    except OSError:  # the socket broke: viser's receiver sees it and closes the tab
        pass
    return True


_zstd = threading.local()  # a compressor per event loop thread (one is not safe to share between threads)


def encode(messages: list) -> bytes:
    """One window of ``messages`` in viser's wire format: [8-byte msgpack size][8-byte compressed size]
    [zstd(msgpack of {messages, timestampSec, binaryBufferLengths})][padding][8-byte-aligned buffers]."""
    compressor = getattr(_zstd, "compressor", None)
    if compressor is None:
        compressor = _zstd.compressor = zstandard.ZstdCompressor(level=1)
    binary: list[memoryview] = []
    serialized = tuple(message.as_serializable_dict(binary) for message in messages)
    inner = msgspec.msgpack.encode(
        {
            "messages": serialized,
            "timestampSec": time.perf_counter(),
            "binaryBufferLengths": tuple(b.nbytes for b in binary),
        }
    )
    compressed = compressor.compress(inner)
    parts: list = [len(inner).to_bytes(8, "little"), len(compressed).to_bytes(8, "little"), compressed]
    _append_aligned_buffers(parts, binary, 16 + len(compressed))
    return b"".join(parts)
