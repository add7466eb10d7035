"""Session lifecycle seen from outside: tabs that come and go leave no session, thread or CPU behind.

Observable behaviour only (how many sessions the server holds, which threads run, how much CPU the
idle process burns), so any scheduling of sessions must keep these passing.
"""

from __future__ import annotations

import asyncio
import random
import threading
import time

import pytest

from vbic_demo.bench.ws_client import HeadlessClient
from vbic_demo.web.server import server as server_mod

from polling import wait_for

IDLE_CPU_LIMIT = 0.05  # fraction of one core the idle server may use


@pytest.fixture
def server(serve):
    return serve("fig4")


def extra_threads(baseline: set[threading.Thread]) -> list[str]:
    """Threads started since ``baseline``, but not viser's own worker pool (bounded, kept warm by design)."""
    return [t.name for t in threading.enumerate() if t not in baseline and not t.name.startswith("ThreadPoolExecutor")]


def idle_cpu_fraction(seconds: float = 1.0) -> float:
    """Process CPU time (all threads) per wall second over a window."""
    cpu0, wall0 = time.process_time(), time.perf_counter()
    time.sleep(seconds)
    return (time.process_time() - cpu0) / (time.perf_counter() - wall0)


def settled_cpu_fraction(timeout: float = 30.0, window: float = 1.0) -> float:
    """The first 1 s window under the limit (set-ups queued for tabs already gone may still finish
    first), else the last one: a session left simulating keeps every window near a full core."""
    end = time.perf_counter() + timeout
    while (cpu := idle_cpu_fraction(window)) >= IDLE_CPU_LIMIT and time.perf_counter() < end:
        pass
    return cpu


async def brief_tab(port: int, close_after: float) -> None:
    """A tab that announces itself (viser then builds its session) and closes ``close_after`` s later."""
    async with HeadlessClient(port) as tab:
        await tab.read_for(close_after)


def test_fifty_tabs_closed_within_200_ms_leave_nothing_running(server):
    baseline = set(threading.enumerate())
    rng = random.Random(6)

    async def scenario():
        await asyncio.gather(*(brief_tab(server.port, rng.uniform(0.0, 0.2)) for _ in range(50)))

    asyncio.run(scenario())
    assert wait_for(lambda: not server.sessions and not extra_threads(baseline), timeout=30.0), (
        f"{len(server.sessions)} sessions and threads {extra_threads(baseline)} left after every tab closed"
    )
    cpu = settled_cpu_fraction()
    assert cpu < IDLE_CPU_LIMIT, f"idle server uses {100 * cpu:.1f} % of a core with no tab open"
    assert not server.sessions and not extra_threads(baseline)


def test_a_closed_tab_frees_its_session_and_thread_within_one_second(server):
    baseline = set(threading.enumerate())

    async def scenario():
        async with HeadlessClient(server.port) as tab:
            await tab.read_for(0.5)
            assert wait_for(lambda: len(server.sessions) == 1 and extra_threads(baseline), timeout=5.0)
        closed = time.perf_counter()
        assert wait_for(lambda: not server.sessions and not extra_threads(baseline), timeout=1.0)
        return time.perf_counter() - closed

    freed_after = asyncio.run(scenario())
    assert freed_after < 1.0


def test_a_tab_closed_while_its_session_is_being_built_leaves_nothing(server, monkeypatch):
    """The disconnect arrives during the session's construction (held open until the tab has gone)."""
    built, tab_gone = threading.Event(), threading.Event()

    class SlowSession(server_mod.Session):
        def __init__(self, *args, **kwargs):
            built.set()
            tab_gone.wait(5.0)
            super().__init__(*args, **kwargs)

    monkeypatch.setattr(server_mod, "Session", SlowSession)
    baseline = set(threading.enumerate())

    async def scenario():
        async with HeadlessClient(server.port) as tab:
            await tab.read_for(0.05)
            assert await asyncio.to_thread(built.wait, 5.0)
        assert wait_for(lambda: not server.server.get_clients(), timeout=2.0)
        tab_gone.set()

    asyncio.run(scenario())
    time.sleep(0.3)  # let the construction finish after the close
    assert wait_for(lambda: not server.sessions and not extra_threads(baseline), timeout=2.0)
    assert settled_cpu_fraction() < IDLE_CPU_LIMIT
