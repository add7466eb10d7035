"""pose_wire sends what viser's setters would, without their cast: what a handle reads back is what was sent,
the stored array is the node's own, and a removed handle takes nothing (no ghost node re-made on the page)."""

from __future__ import annotations

import numpy as np
import viser

from vbic_demo.web.bench_sessions import free_port
from vbic_demo.web.pose_wire import send_chart_data, send_prop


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

        line.remove()
        send_prop(line, "points", np.ones((1, 2, 3), np.float32))  # no error, no update
        np.testing.assert_array_equal(line.points[0, 0], [0.0, 1.0, 2.0])
    finally:
        server.stop()


def test_after_viser_s_wakeup_race_rewake_wakes_the_sleeping_sender():
    """The state viser's race leaves (its buffer's event set, a sender still waiting on it, later sets
    returning early) is undone by ``rewake``: the waiter wakes, on viser's event loop."""
    import asyncio
    import concurrent.futures

    from vbic_demo.web.pose_wire import is_wakeup_race, rewake

    assert is_wakeup_race(RuntimeError("deque mutated during iteration"))
    assert not is_wakeup_race(RuntimeError("something else")) and not is_wakeup_race(ValueError("deque mutated"))
    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        buffer = server.scene._websock_interface.get_message_buffer()
        event = buffer.message_event

        async def stranded() -> bool:  # a sender asleep on a set event that never woke it
            event.clear()
            waiter = asyncio.ensure_future(event.wait())
            await asyncio.sleep(0)
            event._value = True  # what set() leaves when its loop over the waiters raised
            await asyncio.sleep(0.05)
            assert not waiter.done()
            event.set()  # a later push: returns early, the waiter sleeps on
            await asyncio.sleep(0.05)
            assert not waiter.done()
            rewake(server.scene, server.gui)
            await asyncio.wait_for(waiter, 2.0)
            return True

        future: concurrent.futures.Future = asyncio.run_coroutine_threadsafe(stranded(), buffer.event_loop)
        assert future.result(5.0)
    finally:
        server.stop()
