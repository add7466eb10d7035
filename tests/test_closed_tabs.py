"""Tabs that open and close (reloads, a hostile client's churn) do not pile up in the server's memory.

A closed tab's viser ClientHandle (and the session drawn through it) sits in reference cycles that only a
full garbage collection frees, and a serving process runs those rarely (``GC_FULL_EVERY``): the server
runs one after every ``GC_AFTER_CLOSED`` closed tabs. (Without it, 3,592 of 3,600 closed tabs' handles
were still in memory, 1.2 GB, when a hostile client churned tabs.)"""

from __future__ import annotations

import asyncio
import gc
import time

import viser

from vbic_demo.bench.ws_client import HeadlessClient
from vbic_demo.web.server.server import GC_AFTER_CLOSED


def _handles() -> int:
    """viser ClientHandles in memory, reachable or not (garbage waiting for a full collection too)."""
    return sum(isinstance(o, viser.ClientHandle) for o in gc.get_objects())


CLOSED = 3 * GC_AFTER_CLOSED + 5


def test_closed_tabs_are_freed_every_gc_after_closed_of_them(serve):
    srv = serve("fig4")
    full: list = []

    def note(phase: str, info: dict) -> None:
        if phase == "stop" and info["generation"] == 2:
            full.append(info["collected"])

    async def one() -> None:
        async with HeadlessClient(srv.port) as tab:
            await tab.read_for(0.6)  # (its session is made and draws: it holds its scene and GUI)

    async def promote() -> None:
        """What a busy server's young collections do to a tab's objects while it is open: move them to
        the oldest generation (which only a full collection scans)."""
        await asyncio.sleep(0.4)
        gc.collect(1)

    async def churn(n: int) -> None:
        for start in range(0, n, 10):
            await asyncio.gather(promote(), *(one() for _ in range(min(10, n - start))))

    before = _handles()
    gc.callbacks.append(note)
    try:
        asyncio.run(churn(CLOSED))
        end = time.perf_counter() + 10.0  # (a disconnect's session stops, then its collection runs)
        while (srv.sessions or len(full) < 3) and time.perf_counter() < end:
            time.sleep(0.1)
    finally:
        gc.callbacks.remove(note)
    assert not srv.sessions
    assert len(full) >= 3, f"{len(full)} full collections for {CLOSED} closed tabs"
    assert max(full) > 1000, f"the full collections freed {full} objects: the closed tabs' cycles"
    left = _handles() - before
    # (those closed since the last collection, and those still being torn down at one: not all of them)
    assert left <= 2 * GC_AFTER_CLOSED, f"{left} of {CLOSED} closed tabs' ClientHandles still in memory"
