"""How busy the machine is, and how much of it the server's own processes take, between two readings.

The frame pacing (``frame_load.Load``) measures the viser process's own CPU. On a full machine that is
not the whole story: at 60 tabs on 2 cores the physics workers take a core, the viser process sized
its frames to 85 % of the other, and viser's event loop thread waited for a core on the run queue
(the worst drag of a bench took 30-121 ms). So the pacing also reads the share of the machine the
server's other processes (the physics workers, ``register``) take: the server's own share of the
machine is what its frames may be thinned for. Other programs are not: a teacher's laptop whose
browser keeps every core busy shares its cores fairly between its runnable threads (Linux's CFS),
and thinning the frames of a server that uses 8 % of a core gives nothing back that would matter.

Read from Linux's ``/proc``, both in clock ticks (``USER_HZ``), so that no wall clock enters:

    busy    = 1 − Δ(idle + iowait) / Δall,   all = user + nice + system + idle + iowait + irq + softirq + steal
    workers = Δ(utime + stime of each registered process) / Δall

over the first line of ``/proc/stat`` (the sum over cores: Δall = cores × wall × USER_HZ; guest time
is already counted in user) and ``/proc/<pid>/stat``. Both are fractions of the whole machine (1 = every
core). Elsewhere (no ``/proc/stat``) nothing is known and the pacing uses the process's CPU alone.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass

__all__ = ["PROC", "STAT", "MachineLoad", "Shares", "process_ticks", "read_ticks", "register", "server_pids"]

STAT = "/proc/stat"
PROC = "/proc"

_SERVER_PIDS: set[int] = set()  # the server's processes besides this one (``register``)


def register(pids: Iterable[int]) -> None:
    """Count these processes (the physics workers) as the server's own in every later reading."""
    _SERVER_PIDS.update(int(p) for p in pids if p)


def server_pids() -> list[int]:
    return sorted(_SERVER_PIDS)


@dataclass(frozen=True)
class Shares:
    """One reading: ``machine`` the busy fraction of every core (0..1); ``workers`` the fraction of every
    core the server's registered processes used (0..1; this process is not in it: the pacing counts its
    CPU itself)."""

    machine: float
    workers: float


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


def process_ticks(pid: int, proc: str = PROC) -> int | None:
    """utime + stime of process ``pid`` in clock ticks (fields 14 and 15 of ``/proc/<pid>/stat``, counted
    after the command name's closing parenthesis), or None when it cannot be read (gone)."""
    try:
        with open(f"{proc}/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return int(fields[11]) + int(fields[12])
    except (OSError, IndexError, ValueError):
        return None


class MachineLoad:
    """The machine's busy fraction and the server's processes' share since the previous call (``Shares``);
    None when not known."""

    def __init__(self, path: str = STAT, pids: Callable[[], Iterable[int]] = server_pids, proc: str = PROC) -> None:
        self._path, self._pids, self._proc = path, pids, proc
        self._last = read_ticks(path)
        self._last_pids = self._read_pids()

    def _read_pids(self) -> dict[int, int]:
        ticks = {pid: process_ticks(pid, self._proc) for pid in self._pids()}
        return {pid: t for pid, t in ticks.items() if t is not None}

    def __call__(self) -> Shares | None:
        now, pids = read_ticks(self._path), self._read_pids()
        last, self._last = self._last, now
        last_pids, self._last_pids = self._last_pids, pids
        if now is None or last is None or now[0] <= last[0]:
            return None
        span = now[0] - last[0]
        busy = min(1.0, max(0.0, 1.0 - (now[1] - last[1]) / span))
        used = sum(max(0, t - last_pids[pid]) for pid, t in pids.items() if pid in last_pids)
        return Shares(busy, min(1.0, used / span))
