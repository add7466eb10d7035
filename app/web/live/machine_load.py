"""How busy the whole machine is, every core, between two readings of Linux's ``/proc/stat``.

The frame pacing (``scheduler.Load``) measures the viser process's own CPU. On a full machine that is
not the whole story: at 60 tabs on 2 cores the physics workers take a core, the viser process sized
its frames to 85 % of the other, and with the tabs' clients the machine was 85-95 % busy. viser's
event loop thread then waited for a core on the run queue (58-60 % of the wall time of its long
callbacks) and the worst drag of a bench took 30-121 ms. Read here, the machine's busy fraction
thins the frames further (``scheduler.MACHINE_HIGH``).

busy = 1 − Δ(idle + iowait) / Δ(user + nice + system + idle + iowait + irq + softirq + steal)

over the first line of ``/proc/stat`` (the sum over cores; guest time is already counted in user).
Elsewhere (no ``/proc/stat``) nothing is known and the pacing uses the process's CPU alone.
"""

from __future__ import annotations

__all__ = ["MachineLoad", "STAT", "read_ticks"]

STAT = "/proc/stat"


def read_ticks(path: str = STAT) -> tuple[int, int] | None:
    """(all ticks, idle + iowait ticks) summed over the cores, or None where they cannot be read."""
    try:
        with open(path) as f:
            fields = f.readline().split()
    except OSError:
        return None
    if len(fields) < 5 or fields[0] != "cpu":
        return None
    try:
        ticks = [int(x) for x in fields[1:9]]
    except ValueError:
        return None
    return sum(ticks), ticks[3] + ticks[4]


class MachineLoad:
    """The machine's busy fraction (0..1, all cores) since the previous call; None when not known."""

    def __init__(self, path: str = STAT) -> None:
        self._path = path
        self._last = read_ticks(path)

    def __call__(self) -> float | None:
        now = read_ticks(self._path)
        last, self._last = self._last, now
        if now is None or last is None or now[0] <= last[0]:
            return None
        return min(1.0, max(0.0, 1.0 - (now[1] - last[1]) / (now[0] - last[0])))
