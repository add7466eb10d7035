"""Waiting on a server or a page from a test: poll a condition until it holds or a time bound passes.

``wait_for`` answers whether it held (for ``assert wait_for(...)``); ``wait_until`` returns the
condition's truthy value or fails the test naming what it waited for; ``until`` is ``wait_for``
inside a coroutine (the tabs' websockets keep reading while it waits).

A wait's bound only ends a hang, it never measures: every wait here lasts up to at least ``HANG_S``
whatever bound its caller names (a 2-core machine kept busy by other programs takes tens of seconds
for what takes one on a quiet machine, and a condition that holds returns at once either way).
"""

from __future__ import annotations

import asyncio
import time

import pytest

HANG_S = 120.0  # s: the least any wait here waits before it gives up


def deadline(timeout: float) -> float:
    """The ``time.perf_counter()`` past which a wait of ``timeout`` s gives up (at least ``HANG_S`` away)."""
    return time.perf_counter() + max(timeout, HANG_S)


def wait_for(predicate, timeout: float = 5.0, period: float = 0.02) -> bool:
    """Poll ``predicate()`` every ``period`` s until it holds, for at most ``timeout`` s (at least
    ``HANG_S``); its last answer (truthy or not)."""
    end = deadline(timeout)
    while time.perf_counter() < end:
        if predicate():
            return True
        time.sleep(period)
    return bool(predicate())


def wait_until(predicate, timeout: float, what: str, period: float = 0.02):
    """Poll ``predicate()`` until it answers something truthy; return that; fail naming ``what`` past
    ``timeout`` (at least ``HANG_S``)."""
    end = deadline(timeout)
    while not (value := predicate()):
        if time.perf_counter() > end:
            pytest.fail(f"timed out after {max(timeout, HANG_S):.0f} s waiting for {what}")
        time.sleep(period)
    return value


async def until(predicate, timeout: float = 5.0, period: float = 0.02) -> bool:
    """``wait_for`` without blocking the event loop."""
    end = deadline(timeout)
    while time.perf_counter() < end:
        if predicate():
            return True
        await asyncio.sleep(period)
    return bool(predicate())
