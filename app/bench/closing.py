"""``vbic-demo bench``: how long the server takes to free a tab that closes (its session and thread).

A tab opens, waits until its session runs, and closes its websocket; the time measured runs from
that close until the server holds no session for it and no thread that was not there before it
opened (viser's worker pool aside).
The tests only check that this happens (``tests/test_lifecycle.py``); how soon is measured here,
with the bench's other tabs loading the server.
"""

from __future__ import annotations

import asyncio
import statistics
import threading
import time

from ..web.server.server import DemoServer
from .ws_client import HeadlessClient

__all__ = ["CLOSINGS", "close_to_freed_seconds", "closing_line"]

CLOSINGS = 5  # tabs opened and closed one after another
GIVE_UP_S = 60.0  # s past which a tab's session or thread counts as never freed (NaN)
POLL_S = 0.002  # s between two looks at the server's sessions and threads


def close_to_freed_seconds(server: DemoServer, closings: int = CLOSINGS) -> list[float]:
    """s from each tab's close to its session and thread freed (NaN: not within GIVE_UP_S)."""
    return asyncio.run(_closings(server, closings))


async def _closings(server: DemoServer, closings: int) -> list[float]:
    times = []
    for _ in range(closings):
        before_sessions, before_threads = set(server.sessions), _threads()
        async with HeadlessClient(server.port) as tab:
            end = time.perf_counter() + GIVE_UP_S
            while not set(server.sessions) - before_sessions and time.perf_counter() < end:
                await tab.read_for(0.05)
            await tab.read_for(0.2)  # (its session draws: as a tab that was looked at)
        closed = time.perf_counter()
        while time.perf_counter() - closed < GIVE_UP_S:
            if not set(server.sessions) - before_sessions and _threads() <= before_threads:
                times.append(time.perf_counter() - closed)
                break
            await asyncio.sleep(POLL_S)
        else:
            times.append(float("nan"))
    return times


def _threads() -> set[threading.Thread]:
    """This process's threads but viser's worker pool (bounded, kept warm by design)."""
    return {t for t in threading.enumerate() if not t.name.startswith("ThreadPoolExecutor")}


def closing_line(seconds: list[float]) -> str:
    """The bench's line: median and worst close-to-freed time, in ms (NaN counted apart)."""
    seen = sorted(1e3 * s for s in seconds if s == s)
    lost = len(seconds) - len(seen)
    if not seen:
        return f"closed tab to session and thread freed: none freed within {GIVE_UP_S:.0f} s ({lost} tabs)"
    never = f", {lost} never freed" if lost else ""
    return (
        f"closed tab to session and thread freed: median {statistics.median(seen):.0f} ms, "
        f"worst {seen[-1]:.0f} ms over {len(seen)} tabs{never}"
    )
