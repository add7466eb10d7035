"""A headless stand-in for a browser tab, speaking viser's websocket protocol.

For the session benchmark and the server tests: it connects, announces a camera
(which makes viser call ``on_client_connect``), reads every frame, remembers
GUI controls by label, and can move a slider or drag a transform control as
the page would. No rendering: a render request (the session's wait for a new arm's scene) is
answered at once with no picture, as a page that cannot capture answers it.
"""

from __future__ import annotations

import asyncio
import socket
import time

import msgspec
import numpy as np
import viser
import websockets
import zstandard

__all__ = ["CAMERA", "HeadlessClient", "decode", "decode_arrays"]

CAMERA = {
    "type": "ViewerCameraMessage",
    "wxyz": [1.0, 0.0, 0.0, 0.0],
    "position": [0.5, 0.2, 3.0],
    "fov": 1.0,
    "near": 0.01,
    "far": 1000.0,
    "image_height": 720,
    "image_width": 1280,
    "look_at": [0.5, 0.3, 0.0],
    "up_direction": [0.0, 0.0, 1.0],
}


def decode(frame: bytes) -> list[dict]:
    """Messages of one server → client frame: [u64 size][u64 compressed size][zstd(msgpack)]…"""
    size, compressed = int.from_bytes(frame[:8], "little"), int.from_bytes(frame[8:16], "little")
    body = zstandard.ZstdDecompressor().decompress(frame[16 : 16 + compressed], max_output_size=size)
    return msgspec.msgpack.decode(body)["messages"]


def decode_arrays(frame: bytes) -> list[dict]:
    """As ``decode``, with each binary placeholder ``{"__binary_index", "dtype"}`` replaced by its numpy
    array (the raw buffers appended after the msgpack, each 8-byte aligned)."""
    size, compressed = int.from_bytes(frame[:8], "little"), int.from_bytes(frame[8:16], "little")
    body = msgspec.msgpack.decode(
        zstandard.ZstdDecompressor().decompress(frame[16 : 16 + compressed], max_output_size=size)
    )
    buffers, offset = [], 16 + compressed
    for length in body.get("binaryBufferLengths", ()):
        offset += (8 - offset % 8) % 8
        buffers.append(frame[offset : offset + length])
        offset += length

    def resolve(value):
        if isinstance(value, dict):
            if "__binary_index" in value and "dtype" in value:
                return np.frombuffer(buffers[value["__binary_index"]], dtype=np.dtype(value["dtype"]))
            return {k: resolve(v) for k, v in value.items()}
        if isinstance(value, list):
            return [resolve(v) for v in value]
        return value

    return resolve(body["messages"])


class HeadlessClient:
    """One fake tab. Use ``async with HeadlessClient(port) as tab: await tab.read_for(1.0)``."""

    def __init__(
        self,
        port: int,
        host: str = "127.0.0.1",
        local_host: str | None = None,
        origin: str | None = None,
        host_name: str | None = None,
    ) -> None:
        """``origin``: the Origin header a browser page would send (none by default, as a script);
        ``host_name``: reach the server at ``host`` but name it so in the Host header (a LAN name)."""
        self.url = f"ws://{host_name or host}:{port}"
        self.address, self.origin = (host, port), origin
        self.on_message: list = []  # callables given every decoded message (binary arrays resolved)
        self.notifications: list[str] = []  # "title: body" of each notification shown to this tab
        self.local_addr = None if local_host is None else (local_host, 0)  # the tab's own address
        self.controls: dict[str, str] = {}  # label → uuid
        self.values: dict[str, object] = {}  # uuid → the control's last value sent by the server
        self.positions: dict[str, tuple[tuple, float]] = {}  # scene node → (last position, time received)
        self.owner = ""
        self.gizmos: dict[str, str] = {}  # transform control in the scene now → its owner (scene scope)
        self.frames = 0
        self.bytes = 0
        self.ws = None

    async def __aenter__(self) -> HeadlessClient:
        sock = None
        if self.url != f"ws://{self.address[0]}:{self.address[1]}":  # a Host name that need not resolve
            sock = socket.create_connection(self.address)
        self.ws = await websockets.connect(
            self.url,
            subprotocols=[f"viser-v{viser.__version__}"],
            max_size=None,
            max_queue=None,  # never pause reading: a closing handshake is not stuck behind unread frames
            open_timeout=10,
            ping_interval=None,  # a browser never pings (it answers the server's): nor does this tab
            origin=self.origin,
            **({"sock": sock} if sock else {"local_addr": self.local_addr}),
        )
        await self.send(CAMERA)
        return self

    async def __aexit__(self, *exc) -> None:
        await self.ws.close()

    async def send(self, message: dict) -> None:
        await self.ws.send(msgspec.msgpack.encode(message))

    async def read_for(self, seconds: float, count_only: bool = False) -> None:
        """Read and account every frame for ``seconds`` (``count_only``: without decoding them)."""
        end = time.perf_counter() + seconds
        while (left := end - time.perf_counter()) > 0:
            try:
                frame = await asyncio.wait_for(self.ws.recv(), timeout=left)
            except TimeoutError:
                return
            self.frames += 1
            self.bytes += len(frame)
            if count_only:
                continue
            for message in decode_arrays(frame) if self.on_message else decode(frame):
                for observe in self.on_message:
                    observe(message)
                if message["type"] == "NotificationShowMessage":
                    props = message.get("props", {})
                    self.notifications.append(f"{props.get('title')}: {props.get('body')}")
                if message["type"] == "SetPositionMessage":
                    self.positions[message["name"]] = (tuple(message["position"]), time.perf_counter())
                props = message.get("props")
                if message["type"].startswith("Gui") and isinstance(props, dict) and "label" in props:
                    self.controls[props["label"]] = message["uuid"]
                    if "value" in message:
                        self.values[message["uuid"]] = message["value"]
                if message["type"] == "GuiUpdateMessage" and "value" in message.get("updates", {}):
                    self.values[message["uuid"]] = message["updates"]["value"]
                if message["type"] == "TransformControlsMessage":
                    self.owner = self.gizmos[message["name"]] = message.get("owner", "")
                if message["type"] == "RemoveSceneNodeMessage":
                    self.gizmos.pop(message["name"], None)
                if message["type"] == "GetRenderRequestMessage":  # (no picture: "cannot capture", as a page may)
                    answer = {"type": "GetRenderResponseMessage", "payload": b"", "render_uuid": message["render_uuid"]}
                    await self.send(answer)

    def value(self, label: str):
        """The value the server last gave the control labelled ``label``."""
        return self.values[self.controls[label]]

    async def set_control(self, label: str, value) -> None:
        """Set the control labelled ``label`` as the page would; a tab that has not received it yet (the
        session can be up before its panel reached the tab) reads until it has."""
        end = time.perf_counter() + 30.0
        while label not in self.controls and time.perf_counter() < end:
            await self.read_for(0.05)
        if label not in self.controls:
            raise TimeoutError(f"the tab never received the control {label!r}")
        await self.send({"type": "GuiUpdateMessage", "uuid": self.controls[label], "updates": {"value": value}})

    async def drag(self, name: str, x: float, y: float, z: float = 0.0) -> None:
        """Drag the transform control ``name`` to (x, y, z) as a mouse drag would: start, update, end.
        The messages name the control's owner (its scene's scope), which viser checks; a tab that has
        not received the control yet (the panel can arrive first, an added object's handle after the
        session counts the object) reads until it has: viser drops a drag of a control it has not made."""
        end = time.perf_counter() + 30.0
        while name not in self.gizmos and time.perf_counter() < end:
            await self.read_for(0.05)
        if name not in self.gizmos:
            raise TimeoutError(f"the tab never received the transform control {name}")
        owner = self.gizmos[name]
        await self.send({"type": "TransformControlsDragStartMessage", "name": name, "owner": owner})
        await self.send(
            {
                "type": "TransformControlsUpdateMessage",
                "name": name,
                "wxyz": [1.0, 0.0, 0.0, 0.0],
                "position": [float(x), float(y), float(z)],
                "owner": owner,
            }
        )
        await self.send({"type": "TransformControlsDragEndMessage", "name": name, "owner": owner})
