"""A tab's frame reaches the page as one websocket message, in viser's wire format, and never out of
viser's order: behind anything viser still holds for the tab, and without messages for nodes removed
meanwhile. Read by a headless client speaking viser's protocol (``ws_client``), as a browser does."""

from __future__ import annotations

import asyncio
import threading

import numpy as np
import pytest
import viser

from vbic_demo.bench.sessions import free_port
from vbic_demo.bench.ws_client import HeadlessClient
from vbic_demo.web.viser_ext import frame_channel
from vbic_demo.web.viser_ext.pose_wire import LoopWakeups, send_pose, send_prop

from tabs import read_until


@pytest.fixture
def served():
    """A viser server, and the handle of the one client that connects (set once it has)."""
    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    clients: list = []
    connected = threading.Event()
    server.on_client_connect(lambda client: (clients.append(client), connected.set()))
    try:
        yield server, clients, connected
    finally:
        server.stop()


def _run(server, connected, clients, scenario):
    """Run ``scenario(tab, client, seen)`` with a headless tab connected; ``seen`` lists every message
    the tab decoded, as (type, node name or uuid, the message)."""

    async def main():
        async with HeadlessClient(server.get_port()) as tab:
            seen: list = []
            tab.on_message.append(lambda m: seen.append((m["type"], m.get("name", m.get("uuid")), m)))
            while not connected.is_set():
                await tab.read_for(0.05)
            await tab.read_for(0.3)  # (the initial scene and panel)
            return await scenario(tab, clients[0], seen)

    return asyncio.run(main())


def test_a_frame_is_one_websocket_message_with_its_messages_in_order(served):
    server, clients, connected = served

    async def scenario(tab, client, seen):
        link = client.scene.add_frame("/link", show_axes=False)
        line = client.scene.add_line_segments("/line", np.zeros((1, 2, 3), np.float32), colors=(0, 0, 0))
        await read_until(tab, lambda: any(name == "/line" for _, name, _ in seen))  # (both made on the page)
        await tab.read_for(0.1)
        before, seen[:] = tab.frames, []
        segments = np.arange(12, dtype=np.float32).reshape(2, 2, 3)
        with LoopWakeups().atomic(client.scene, later=lambda wake: wake()):
            send_pose(link, "wxyz", (0.6, 0.0, 0.0, 0.8))
            send_prop(line, "points", segments)
            send_pose(link, "position", (0.1, 0.2, 0.0))
        await read_until(tab, lambda: len(seen) >= 3)  # (however late a loaded machine sends it)
        await tab.read_for(0.1)
        assert tab.frames == before + 1, "the frame came in one websocket message"
        assert [(kind, name) for kind, name, _ in seen] == [
            ("SetOrientationMessage", "/link"),
            ("SceneNodeUpdateMessage", "/line"),
            ("SetPositionMessage", "/link"),
        ]
        assert seen[0][2]["wxyz"] == [0.6, 0.0, 0.0, 0.8] and seen[2][2]["position"] == [0.1, 0.2, 0.0]
        np.testing.assert_array_equal(seen[1][2]["updates"]["points"].reshape(2, 2, 3), segments)
        assert seen[0][2]["owner"] == str(client.client_id)  # (the tab's scene scope, as viser stamps it)

    _run(server, connected, clients, scenario)


def test_a_frame_goes_behind_what_viser_still_holds_for_the_tab(served):
    """A node made through viser inside the frame's block (its creation waits in viser's buffer) is
    created on the page before the frame's pose of it arrives."""
    server, clients, connected = served

    async def scenario(tab, client, seen):
        seen[:] = []
        with LoopWakeups().atomic(client.scene, later=lambda wake: wake()):
            node = client.scene.add_icosphere("/late", radius=0.1)
            send_pose(node, "position", (0.3, 0.0, 0.0))
        await read_until(tab, lambda: ("SetPositionMessage", "/late") in [(kind, name) for kind, name, _ in seen])
        order = [kind for kind, name, _ in seen if name == "/late"]
        assert order[-1] == "SetPositionMessage" and order.index("SetPositionMessage") > 0, order
        assert seen[[n for _, n, _ in seen].index("/late")][0] != "SetPositionMessage"

    _run(server, connected, clients, scenario)


def test_a_frame_s_message_for_a_node_removed_before_it_is_sent_is_dropped(served):
    server, clients, connected = served

    async def scenario(tab, client, seen):
        node = client.scene.add_icosphere("/gone", radius=0.1)
        await read_until(tab, lambda: any(name == "/gone" for _, name, _ in seen))
        await tab.read_for(0.1)
        seen[:] = []
        deferred: list = []
        wakeups = LoopWakeups()
        with wakeups.atomic(client.scene, later=deferred.append):
            send_pose(node, "position", (0.3, 0.0, 0.0))
        node.remove()
        deferred[0]()  # (the wake-up comes after the removal)
        await read_until(tab, lambda: any(name == "/gone" for _, name, _ in seen))  # (the removal)
        await tab.read_for(0.3)  # (and anything after it)
        assert [kind for kind, name, _ in seen if name == "/gone"] == ["RemoveSceneNodeMessage"]

    _run(server, connected, clients, scenario)


def test_a_tab_with_a_full_socket_gets_its_frames_through_viser(served, monkeypatch):
    """Past MAX_UNSENT bytes waiting in the socket (here: any), a frame takes viser's path, paced by
    its flow control: the messages still arrive, in order."""
    server, clients, connected = served
    monkeypatch.setattr(frame_channel, "MAX_UNSENT", -1)
    written: list = []
    real = frame_channel.write
    monkeypatch.setattr(frame_channel, "write", lambda to, m: written.append(real(to, m)) or written[-1])

    async def scenario(tab, client, seen):
        link = client.scene.add_frame("/link", show_axes=False)
        await read_until(tab, lambda: any(name == "/link" for _, name, _ in seen))
        await tab.read_for(0.1)
        seen[:] = []
        for k in range(3):
            with LoopWakeups().atomic(client.scene, later=lambda wake: wake()):
                send_pose(link, "position", (0.1 * k, 0.0, 0.0))
            await tab.read_for(0.1)
        positions = lambda: [m["position"][0] for kind, name, m in seen if kind == "SetPositionMessage"]  # noqa: E731
        await read_until(tab, lambda: len(positions()) >= 3)  # (paced by viser's flow control: slow when loaded)
        positions = [m["position"][0] for kind, name, m in seen if kind == "SetPositionMessage"]
        assert positions == pytest.approx([0.0, 0.1, 0.2])
        assert written and not any(written), "every frame took viser's path"

    _run(server, connected, clients, scenario)
