"""What stalls the serving process: how late viser's event loop runs, and its garbage collections.

The loop reads every tab's input and sends every frame, so its lateness is a floor under a drag's
latency. ``Stalls.start(loop)`` puts a probe on the loop (a SLEEP_S sleep, again and again, each
wake-up's lateness kept) and notes every garbage collection of the process (its generation and
duration) until ``stop()``, which returns a ``StallReport``. For ``vbic-demo bench``.
"""

from __future__ import annotations

import asyncio
import gc
import statistics
import time
from dataclasses import dataclass

__all__ = ["SLEEP_S", "StallReport", "Stalls", "percentile"]

SLEEP_S = 0.005  # s: the probe's sleep on the loop


@dataclass(frozen=True)
class StallReport:
    """loop_ms: the loop's lateness, ms: how much later than SLEEP_S a sleep of it woke (median, 99th
    percentile, max); gc_passes: collections per generation (0, 1, 2 = full); gc_longest_ms: the longest
    collection of each generation, ms (a collection stops every thread of the process)."""

    loop_ms: tuple[float, float, float]
    gc_passes: tuple[int, int, int]
    gc_longest_ms: tuple[float, float, float]

    def line(self) -> str:
        median, p99, worst = self.loop_ms
        passes = "/".join(str(n) for n in self.gc_passes)
        longest = "/".join(f"{ms:.0f}" for ms in self.gc_longest_ms)
        return (
            f"stalls: viser's event loop wakes {median:.1f} ms late at the median, {p99:.0f} ms at the 99th "
            f"percentile, {worst:.0f} ms at worst (a {1e3 * SLEEP_S:.0f} ms sleep); garbage collections "
            f"(gen 0/1/2) {passes}, the longest {longest} ms"
        )


class Stalls:
    def __init__(self) -> None:
        self.lags: list[float] = []  # each probe's wake-up delay past its sleep (s)
        self._gc: list[tuple[int, float]] = []
        self._gc_start = 0.0
        self._running = False
        self._future = None

    def start(self, loop: asyncio.AbstractEventLoop) -> None:
        self._running = True
        gc.callbacks.append(self.note_gc)
        self._future = asyncio.run_coroutine_threadsafe(self._probe(), loop)

    def stop(self) -> StallReport:
        self._running = False
        if self.note_gc in gc.callbacks:
            gc.callbacks.remove(self.note_gc)
        if self._future is not None:
            self._future.result(5.0)
        return _report(list(self.lags), list(self._gc))

    async def _probe(self) -> None:
        while self._running:
            start = time.perf_counter()
            await asyncio.sleep(SLEEP_S)
            self.lags.append(max(0.0, time.perf_counter() - start - SLEEP_S))

    def note_gc(self, phase: str, info: dict) -> None:
        if phase == "start":
            self._gc_start = time.perf_counter()
        else:
            self._gc.append((info["generation"], time.perf_counter() - self._gc_start))


def percentile(ordered: list[float], q: float) -> float:
    """The ``q``-quantile (0..1) of ``ordered`` (sorted, not empty), as the value at rank ⌊q n⌋."""
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))]


def _report(lags: list[float], passes: list[tuple[int, float]]) -> StallReport:
    lags = sorted(lags) or [0.0]
    p99 = percentile(lags, 0.99)
    counts = tuple(sum(1 for g, _ in passes if g == gen) for gen in range(3))
    longest = tuple(1e3 * max((d for g, d in passes if g == gen), default=0.0) for gen in range(3))
    return StallReport((1e3 * statistics.median(lags), 1e3 * p99, 1e3 * lags[-1]), counts, longest)
