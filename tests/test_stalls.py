"""The bench's stall report: a callback that blocks viser's loop for BLOCK_S shows as a wake-up at least
that late, and a full garbage collection during the window is counted as one, with its duration."""

from __future__ import annotations

import asyncio
import contextlib
import gc
import time

import viser

from vbic_demo.bench.sessions import free_port
from vbic_demo.bench.stalls import SLEEP_S, Stalls
from vbic_demo.web.viser_ext.pose_wire import event_loop

BLOCK_S = 0.08


@contextlib.contextmanager
def _probed():
    """A viser server's loop with a started ``Stalls`` on it: (loop, stalls)."""
    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        loop = event_loop(server.scene)
        stalls = Stalls()
        stalls.start(loop)
        yield loop, stalls
    finally:
        server.stop()


def test_a_blocked_loop_and_a_full_collection_show_in_the_report():
    with _probed() as (loop, stalls):
        time.sleep(0.2)
        loop.call_soon_threadsafe(time.sleep, BLOCK_S)  # a callback that holds the loop
        time.sleep(0.3)
        gc.collect()  # a full collection, from this thread
        time.sleep(0.1)
        report = stalls.stop()
    median, p99, worst = report.loop_ms
    assert worst >= 1e3 * (BLOCK_S - SLEEP_S)  # a sleep due during the block woke after it
    assert median <= p99 <= worst  # (how late the other wake-ups were is the machine's: not asserted)
    assert report.gc_passes[2] >= 1 and report.gc_longest_ms[2] > 0.0
    assert "stalls: viser's event loop" in report.line()


def test_stop_ends_the_probe_on_the_loop():
    """After ``stop`` the loop runs one task fewer than while probed (an idle server's own tasks stay), no
    probe is recorded any more and the collector's callback is gone."""

    async def tasks() -> int:
        return len(asyncio.all_tasks()) - 1  # (but this one)

    with _probed() as (loop, stalls):
        time.sleep(0.1)
        probed = asyncio.run_coroutine_threadsafe(tasks(), loop).result(5.0)
        stalls.stop()
        count = len(stalls.lags)
        time.sleep(0.1)
        assert len(stalls.lags) <= count + 1 and gc.callbacks.count(stalls.note_gc) == 0
        assert asyncio.run_coroutine_threadsafe(tasks(), loop).result(5.0) == probed - 1
