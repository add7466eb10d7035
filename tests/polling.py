"""Waiting on a server or a page from a test: poll a condition until it holds or a time bound passes.

``wait_for`` answers whether it held (for ``assert wait_for(...)``); ``wait_until`` returns the
condition's truthy value or fails the test naming what it waited for; ``until`` is ``wait_for``
inside a coroutine (the tabs' websockets keep reading while it waits).
"""

from __future__ import annotations

import asyncio
import time

import pytest


def wait_for(predicate, timeout: float = 5.0, period: float = 0.02) -> bool:
    """Poll ``predicate()`` every ``period`` s for at most ``timeout`` s; its last answer (truthy or not)."""
    end = time.perf_counter() + timeout
    while time.perf_counter() < end:
        if predicate():
            return True
        time.sleep(period)
    return bool(predicate())


def wait_until(predicate, timeout: float, what: str, period: float = 0.02):
    """Poll ``predicate()`` until it answers something truthy; return that; fail naming ``what`` past ``timeout``."""
    end = time.perf_counter() + timeout
    while not (value := predicate()):
        if time.perf_counter() > end:
            pytest.fail(f"timed out after {timeout:.0f} s waiting for {what}")
        time.sleep(period)
    return value


async def until(predicate, timeout: float = 5.0, period: float = 0.02) -> bool:
    """``wait_for`` without blocking the event loop."""
    end = time.perf_counter() + timeout
    while time.perf_counter() < end:
        if predicate():
            return True
        await asyncio.sleep(period)
    return bool(predicate())
