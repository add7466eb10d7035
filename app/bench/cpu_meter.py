"""CPU seconds of the bench's processes: the viser process (this one), the physics workers, the tabs."""

from __future__ import annotations

import os
import resource

from ..web.live import physics_link
from ..web.live.machine_load import process_ticks

__all__ = ["CpuMeter"]


def _cpu_seconds() -> float:
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def _process_cpu_seconds(pid: int) -> float:
    """user + system CPU seconds of another live process (Linux /proc; NaN elsewhere)."""
    ticks = process_ticks(pid)
    return float("nan") if ticks is None else ticks / os.sysconf("SC_CLK_TCK")


class CpuMeter:
    """CPU seconds of the viser process (this one), the physics workers and the tabs' processes."""

    def __init__(self, tabs_pids: list[int]) -> None:
        self.tabs_pids = tabs_pids
        self.worker_pids = physics_link.pool().pids()

    def read(self) -> tuple[float, float, float]:
        workers = sum(_process_cpu_seconds(pid) for pid in self.worker_pids)
        return _cpu_seconds(), workers, sum(_process_cpu_seconds(pid) for pid in self.tabs_pids)
