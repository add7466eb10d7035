"""pose_wire sends what viser's setters would, without their cast: what a handle reads back is what was sent,
the stored array is the node's own, and a removed handle takes nothing (no ghost node re-made on the page)."""

from __future__ import annotations

import numpy as np
import viser

from vbic_demo.bench.sessions import free_port
from vbic_demo.web.viser_ext import pose_wire
from vbic_demo.web.viser_ext.pose_wire import (
    markdown_shown,
    message_buffer,
    pose_message,
    send_chart_data,
    send_markdown,
    send_prop,
)

from tabs import read_until


def test_props_and_chart_data_read_back_and_a_removed_handle_takes_nothing():
    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        line = server.scene.add_line_segments("/line", np.zeros((1, 2, 3), np.float32), colors=(0, 0, 0))
        segments = np.arange(12, dtype=np.float32).reshape(2, 2, 3)
        send_prop(line, "points", segments)
        segments[0, 0, 0] = 99.0  # the caller's array changed afterwards: the node keeps what was sent
        np.testing.assert_array_equal(line.points, np.arange(12, dtype=np.float32).reshape(2, 2, 3))
        send_prop(line, "scale", (0.3, 0.3, 0.3))
        assert line.scale == (0.3, 0.3, 0.3)

        chart = server.gui.add_uplot((np.array([0.0, 1.0]), np.zeros(2)), ({"label": "t"}, {"label": "y"}))
        data = (np.linspace(-10.0, 0.0, 5), np.arange(5.0))
        send_chart_data(chart, data)
        np.testing.assert_array_equal(chart.data[1], np.arange(5.0))

        note = server.gui.add_markdown("before")
        send_markdown(note, "**t = 1.0 s** · rtf 1.000")
        assert note.content == "**t = 1.0 s** · rtf 1.000" and markdown_shown(note) == note.content
        note.content = "by viser's setter"  # the same prop both ways: what the page shows
        assert markdown_shown(note) == "by viser's setter"

        line.remove()
        note.remove()
        send_markdown(note, "after removal")  # no error, no update
        assert markdown_shown(note) == "by viser's setter"
        send_prop(line, "points", np.ones((1, 2, 3), np.float32))  # no error, no update
        np.testing.assert_array_equal(line.points[0, 0], [0.0, 1.0, 2.0])
    finally:
        server.stop()


def test_a_pose_message_goes_on_the_wire_as_viser_s_own_serializer_writes_it():
    """The pose messages' wire form is built directly (not by viser's walk over type hints): the same
    dict, owner included, as viser's generic serializer gives for the same message."""
    from vbic_demo.web.viser_ext.messages import Message, vm

    for attribute, cls, value in (
        ("position", vm.SetPositionMessage, (0.1, -2.0, 3.5)),
        ("wxyz", vm.SetOrientationMessage, (0.6, 0.0, 0.0, 0.8)),
    ):
        fast = pose_message(attribute, "/arm/base/link1", value)
        fast.owner = "client-7"
        plain = cls("/arm/base/link1", value)
        plain.owner = "client-7"  # (as a tab's scene stamps each message it queues)
        assert fast.as_serializable_dict([]) == Message.as_serializable_dict(plain, [])
        assert type(fast) is cls  # (viser's buffer coalesces by type and node: a later frame replaces it)


def test_a_prop_update_goes_on_the_wire_as_viser_s_own_serializer_writes_it(monkeypatch):
    """``send_prop``'s update (an array's bytes beside the dict, or a tuple inline) is the dict and the
    binary buffers viser's generic serializer gives for the same message."""
    from vbic_demo.web.viser_ext.messages import Message, vm

    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        line = server.scene.add_line_segments("/line", np.zeros((1, 2, 3), np.float32), colors=(0, 0, 0))
        sent = []
        monkeypatch.setattr(pose_wire, "queue_scene", lambda node, message: sent.append(message))
        segments = np.arange(12, dtype=np.float32).reshape(2, 2, 3)
        for attribute, value in (("points", segments), ("points", segments[:, ::-1]), ("scale", (0.3, 0.3, 0.1))):
            send_prop(line, attribute, value)
            plain = vm.SceneNodeUpdateMessage("/line", {attribute: value})
            fast_buffers, plain_buffers = [], []
            fast, generic = (
                sent[-1].as_serializable_dict(fast_buffers),
                Message.as_serializable_dict(plain, plain_buffers),
            )
            assert fast == generic
            assert [bytes(b) for b in fast_buffers] == [bytes(b) for b in plain_buffers]
            assert Message.as_serializable_dict(plain) == sent[-1].as_serializable_dict()  # (arrays inline)
    finally:
        server.stop()


class _Raising:
    """Stands in for an event's waiters: iterating them from another thread is viser's race."""

    def __iter__(self):
        raise RuntimeError("deque mutated during iteration")


def test_a_push_from_our_thread_never_touches_the_loop_s_waiters_and_still_wakes_the_sender():
    """viser's push sets its buffer's event on the pushing thread, iterating the waiters viser's loop
    may be adding to (the race: 'deque mutated during iteration'). Made loop-only, a set from our thread
    does nothing (viser's push sets it again on its loop), and a message pushed from here still reaches
    a connected tab."""
    import asyncio
    import concurrent.futures

    from vbic_demo.bench.ws_client import HeadlessClient
    from vbic_demo.web.viser_ext.pose_wire import wake_on_loop_only

    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        buffer = message_buffer(server.scene)
        event = buffer.message_event
        real_waiters, event._waiters = event._waiters, _Raising()
        event.clear()
        try:
            event.set()  # as viser's push does, off its loop
        except RuntimeError:
            pass  # the race, as it was
        else:
            raise AssertionError("an unpatched event did not iterate its waiters on our thread")
        event._waiters = real_waiters
        event.clear()  # (the failed set left its flag up, as the race did)
        real_waiters, event._waiters = event._waiters, _Raising()
        wake_on_loop_only(server.scene, server.gui)
        event.clear()
        event.set()  # from our thread again: no iteration, no flag
        assert not event.is_set()
        event._waiters = real_waiters

        async def woken_on_loop() -> bool:  # on viser's loop, set still wakes a waiter
            waiter = asyncio.ensure_future(event.wait())
            await asyncio.sleep(0)
            event.set()
            await asyncio.wait_for(waiter, 2.0)
            event.clear()
            return True

        future: concurrent.futures.Future = asyncio.run_coroutine_threadsafe(woken_on_loop(), buffer.event_loop)
        assert future.result(5.0)

        async def delivered() -> tuple:
            async with HeadlessClient(server.get_port()) as tab:
                await tab.read_for(0.5)
                await asyncio.to_thread(
                    lambda: server.scene.add_icosphere("/pushed", radius=0.1, position=(1.0, 2.0, 3.0))
                )
                deadline = asyncio.get_running_loop().time() + 5.0
                while "/pushed" not in tab.positions and asyncio.get_running_loop().time() < deadline:
                    await tab.read_for(0.1)
                return tab.positions.get("/pushed", (None,))[0]

        assert asyncio.run(delivered()) == (1.0, 2.0, 3.0)
    finally:
        server.stop()


def test_a_drag_is_read_back_as_dragged_while_frames_keep_moving_the_handle_on_the_page():
    """The LED's handle follows the LED (``show_pose``, from the scheduler's thread, as fast as it can)
    while a tab drags it to 20 places: each drag's callback reads the drag's own position (viser
    stores it in the handle, then runs the callbacks; nothing else writes the handle), and the
    follow moves reach the tab. (Written to the handle from our thread, a frame that came between
    the store and the callback made it read the LED's position: the lost drag of the suite.)"""
    import asyncio
    import threading
    import time

    from vbic_demo.bench.ws_client import HeadlessClient
    from vbic_demo.web.viser_ext.pose_wire import show_pose

    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    stop, read, gizmos = threading.Event(), [], []

    @server.on_client_connect
    def _(client) -> None:  # a tab's own handle, as a session makes it
        gizmo = client.scene.add_transform_controls("/gizmo", position=(0.0, 0.0, 0.0))

        @gizmo.on_update
        async def _(event) -> None:
            if event.phase != "start":  # (as the session's: a start reads where the last drag left it)
                read.append(tuple(float(c) for c in event.target.position))

        gizmos.append(gizmo)

    def follow() -> None:
        while not stop.is_set():
            for point in ((9.0, 9.0, 0.0), (8.0, 8.0, 0.0)):
                show_pose(gizmos[0], "position", point)
                time.sleep(0.0005)

    try:

        async def drags() -> list:
            async with HeadlessClient(server.get_port()) as tab:
                while not gizmos:
                    await tab.read_for(0.05)
                threading.Thread(target=follow, daemon=True).start()
                targets = [(0.01 * i, -0.02 * i, 0.0) for i in range(1, 21)]
                for x, y, z in targets:
                    await tab.drag("/gizmo", x, y, z)
                    await tab.read_for(0.02)
                await read_until(tab, lambda: len(read) >= 2 * len(targets))  # (an update and an end per drag)
                assert tab.positions.get("/gizmo", ((None,),))[0] in ((9.0, 9.0, 0.0), (8.0, 8.0, 0.0))
                stop.set()
                return targets

        targets = asyncio.run(drags())
        assert read[::2] == targets and read[1::2] == targets, read
        assert tuple(float(c) for c in gizmos[0].position) == targets[-1]  # the handle keeps the user's last drag
    finally:
        stop.set()
        server.stop()


def test_a_removed_handle_is_not_shown_again(monkeypatch):
    from vbic_demo.web.viser_ext.pose_wire import show_pose

    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        gizmo = server.scene.add_transform_controls("/gizmo", position=(0.0, 0.0, 0.0))
        queued: list = []
        real = pose_wire.queue_scene
        monkeypatch.setattr(pose_wire, "queue_scene", lambda node, m: (queued.append(m), real(node, m)))
        show_pose(gizmo, "position", (0.5, 0.5, 0.0))
        assert [type(m).__name__ for m in queued] == ["SetPositionMessage"]
        gizmo.remove()
        queued.clear()
        show_pose(gizmo, "position", (0.6, 0.5, 0.0))
        assert [type(m).__name__ for m in queued] == []
    finally:
        server.stop()


def test_frames_of_two_tabs_wait_for_one_wake_up_of_viser_s_loop_and_a_flush_sends_its_own_at_once():
    """Two tabs' frames queued in ``LoopWakeups`` atomic blocks are not sent while the wake-up is deferred
    (the tabs idle: viser's senders wait on their events), are sent to both after one ``wake``, which
    asks viser's loop once for both; a view's ``flush`` (an input's frame) wakes it at once for that tab
    alone, the other tab's frame still waiting for the deferred wake-up."""
    import asyncio

    from vbic_demo.bench.ws_client import HeadlessClient
    from vbic_demo.web.scene.view import View
    from vbic_demo.web.viser_ext.pose_wire import WAKEUPS, wake_on_loop_only

    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    deferred: list = []
    try:

        async def scenario() -> None:
            async with HeadlessClient(server.get_port()) as a, HeadlessClient(server.get_port()) as b:
                await until_two(server)
                await asyncio.gather(a.read_for(0.5), b.read_for(0.5))  # (the connection's backlog)
                for client in server.get_clients().values():  # as the server does for each tab
                    wake_on_loop_only(client.scene, client.gui)
                views = [View.of_client(c).waking_later(deferred.append) for c in server.get_clients().values()]
                loop = message_buffer(server.scene).event_loop
                calls: list = []
                real = loop.call_soon_threadsafe
                loop.call_soon_threadsafe = lambda *args: (calls.append(args), real(*args))[1]
                try:
                    for view in views:  # one frame per tab, as the scheduler's thread draws them
                        with view.atomic():
                            view.scene.add_icosphere("/frame", radius=0.1, position=(1.0, 2.0, 3.0))
                    await asyncio.gather(a.read_for(0.3), b.read_for(0.3))
                    assert "/frame" not in a.positions and "/frame" not in b.positions
                    assert calls == [] and deferred == [WAKEUPS.wake, WAKEUPS.wake]
                    deferred[0]()
                    assert len(calls) == 1  # one wake-up of the loop for both tabs
                    await asyncio.gather(*(read_until(t, lambda t=t: "/frame" in t.positions) for t in (a, b)))
                    assert a.positions["/frame"][0] == b.positions["/frame"][0] == (1.0, 2.0, 3.0)
                finally:
                    loop.call_soon_threadsafe = real
                deferred.clear()
                with views[0].atomic():  # an input's frame, while the other tab's frame waits too
                    views[0].scene.add_icosphere("/input", radius=0.1, position=(4.0, 5.0, 6.0))
                with views[1].atomic():
                    views[1].scene.add_icosphere("/other", radius=0.1, position=(7.0, 8.0, 9.0))
                views[0].flush()
                sent = lambda: any("/input" in t.positions for t in (a, b))  # noqa: E731
                await asyncio.gather(read_until(a, sent), read_until(b, sent))
                await asyncio.gather(a.read_for(0.3), b.read_for(0.3))  # (the other tab's frame: not sent)
                shown = [tab.positions.get("/input", (None,))[0] for tab in (a, b)]
                assert (4.0, 5.0, 6.0) in shown  # sent at once, alone:
                assert "/other" not in a.positions and "/other" not in b.positions
                deferred[-1]()  # the deferred wake-up sends the other tab's frame
                other = (a, b)[1 - shown.index((4.0, 5.0, 6.0))]
                await asyncio.gather(*(read_until(t, lambda: "/other" in other.positions) for t in (a, b)))
                assert other.positions["/other"][0] == (7.0, 8.0, 9.0)

        asyncio.run(scenario())
    finally:
        server.stop()


async def until_two(server) -> None:
    import asyncio

    for _ in range(250):
        if len(server.get_clients()) == 2:
            return
        await asyncio.sleep(0.02)
    raise AssertionError("two tabs did not connect")
