"""Tabs that open and close (reloads, a hostile client's churn) do not pile up in the server's memory.

A closed tab's viser ClientHandle (and the session drawn through it) sits in reference cycles that only a
full garbage collection frees, and a serving process runs those rarely (``GC_FULL_EVERY``): the server
runs one after every ``GC_AFTER_CLOSED`` closed tabs. (Without it, 3,592 of 3,600 closed tabs' handles
were still in memory, 1.2 GB, when a hostile client churned tabs.)"""

from __future__ import annotations

import asyncio
import gc

import viser

from vbic_demo.web.server import server as server_mod

from polling import wait_for
from tabs import close, open_tab


def _handles() -> int:
    """viser ClientHandles in memory, reachable or not (garbage waiting for a full collection too)."""
    return sum(isinstance(o, viser.ClientHandle) for o in gc.get_objects())


EVERY = 10  # GC_AFTER_CLOSED for this test: the mechanism is the same at 30, with a third of the tabs to open
CLOSED = 4 * EVERY + 5


def test_closed_tabs_are_freed_every_gc_after_closed_of_them(serve, monkeypatch):
    monkeypatch.setattr(server_mod, "GC_AFTER_CLOSED", EVERY)
    srv = serve("fig4")
    full: list = []

    def note(phase: str, info: dict) -> None:
        if phase == "stop" and info["generation"] == 2:
            full.append(info["collected"])

    async def churn(n: int) -> None:
        for start in range(0, n, 10):
            # ten tabs open until their panels have arrived (each session is made and draws: it holds its
            # scene and GUI, and the server counts its close), however long a loaded machine takes
            tabs = await asyncio.gather(*(open_tab(srv, gizmo=False, timeout=120.0) for _ in range(min(10, n - start))))
            # what a busy server's young collections do to open tabs' objects: move them to the oldest
            # generation (which only a full collection scans)
            gc.collect(1)
            await asyncio.gather(*(close(tab) for tab in tabs))

    before = _handles()
    gc.callbacks.append(note)
    try:
        asyncio.run(churn(CLOSED))
        # a disconnect's session stops, then its collection runs: however long a loaded machine takes (the
        # deadline only ends a hang)
        wait_for(lambda: not srv.sessions and len(full) >= 1, timeout=180.0, period=0.1)
    finally:
        gc.callbacks.remove(note)
    assert not srv.sessions
    assert full, f"no full collection for {CLOSED} closed tabs"
    assert max(full) > 1000, f"the full collections freed {full} objects: the closed tabs' cycles"
    left = _handles() - before
    # Without the server's collections every closed tab's handle stays (GC_FULL_EVERY makes the automatic
    # ones rare). With them, those closed since the last one stay, and those whose session was still being
    # torn down at one: few on a quiet machine (15 of 45), most on a loaded one (34 of 45 at load 12, their
    # teardown slower than the batches): at least a batch's worth is given back, whatever the load.
    assert left <= CLOSED - EVERY, f"{left} of {CLOSED} closed tabs' ClientHandles still in memory"
