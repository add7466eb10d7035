"""Waiting on a server from a test: poll a condition until it holds or a time bound passes."""

from __future__ import annotations

import time


def wait_for(predicate, timeout: float = 5.0, period: float = 0.02) -> bool:
    """Poll ``predicate()`` every ``period`` s for at most ``timeout`` s; its last answer (truthy or not)."""
    end = time.perf_counter() + timeout
    while time.perf_counter() < end:
        if predicate():
            return True
        time.sleep(period)
    return bool(predicate())
