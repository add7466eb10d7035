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

from polling import until, wait_for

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


def settled_cpu_fraction(timeout: float = 120.0, window: float = 1.0) -> float:
    """The first 1 s window under the limit (set-ups queued for tabs already gone may still finish
    first, slowly on a loaded machine), else the last one: a session left simulating keeps every window
    well over it (a busy machine only lowers a process's share, never raises it)."""
    end = time.perf_counter() + timeout
    while (cpu := idle_cpu_fraction(window)) >= IDLE_CPU_LIMIT and time.perf_counter() < end:
        pass
    return cpu


async def brief_tab(port: int, close_after: float) -> None:
    """A tab that announces itself (viser then builds its session) and closes ``close_after`` s later."""
    async with HeadlessClient(port) as tab:
        await tab.read_for(close_after)


def test_fifty_tabs_each_closed_as_it_opens_leave_nothing_running(server):
    """Fifty tabs each closed 0-200 ms after it connects (most before their session is built)."""
    baseline = set(threading.enumerate())
    rng = random.Random(6)

    async def scenario():
        await asyncio.gather(*(brief_tab(server.port, rng.uniform(0.0, 0.2)) for _ in range(50)))

    asyncio.run(scenario())
    # (however long a loaded machine takes to build and tear down their sessions: the bound ends a hang)
    assert wait_for(lambda: not server.sessions and not extra_threads(baseline), timeout=180.0), (
        f"{len(server.sessions)} sessions and threads {extra_threads(baseline)} left after every tab closed"
    )
    cpu = settled_cpu_fraction()
    assert cpu < IDLE_CPU_LIMIT, f"idle server uses {100 * cpu:.1f} % of a core with no tab open"
    assert not server.sessions and not extra_threads(baseline)


def test_a_closed_tab_frees_its_session_and_thread(server):
    """One tab whose session runs (its own thread): closed, the server holds neither. (How soon is a
    latency: ``vbic-demo bench``; here the bound only ends a hang.)"""
    baseline = set(threading.enumerate())

    async def scenario():
        async with HeadlessClient(server.port) as tab:
            assert await until(lambda: len(server.sessions) == 1 and extra_threads(baseline), timeout=120.0), (
                "the tab's session never ran"
            )
            await tab.read_for(0.2)
        assert await until(lambda: not server.sessions and not extra_threads(baseline), timeout=120.0), (
            f"{len(server.sessions)} sessions and threads {extra_threads(baseline)} left after the tab closed"
        )

    asyncio.run(scenario())


def test_a_tab_closed_while_its_session_is_being_built_leaves_nothing(server, monkeypatch):
    """The disconnect arrives during the session's construction (held open until the tab has gone)."""
    built, tab_gone = threading.Event(), threading.Event()

    class SlowSession(server_mod.Session):
        def __init__(self, *args, **kwargs):
            built.set()
            tab_gone.wait(120.0)
            super().__init__(*args, **kwargs)

    monkeypatch.setattr(server_mod, "Session", SlowSession)
    baseline = set(threading.enumerate())

    async def scenario():
        async with HeadlessClient(server.port) as tab:
            await tab.read_for(0.05)
            assert await asyncio.to_thread(built.wait, 120.0)
        assert wait_for(lambda: not server.server.get_clients(), timeout=120.0)
        tab_gone.set()

    asyncio.run(scenario())
    # the construction finishes after the close, then finds the tab gone
    assert wait_for(lambda: not server.sessions and not extra_threads(baseline), timeout=120.0)
    assert settled_cpu_fraction() < IDLE_CPU_LIMIT
