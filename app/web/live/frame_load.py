"""The frame period of every tab, from the load the server itself causes.

The frame period follows the load: the viser process's CPU seconds per wall second (every thread: this
one, viser's event loop that serializes and sends, the snapshot receivers; one interpreter's worth at
most), measured over each ``LOAD_WINDOW``. Above ``HIGH_LOAD``, or with ticks starting more than a
period late on average (the process does not get the CPU), or with a physics worker late on its own
quanta (``PHYSICS_LAG_S``: it does not get the CPU), the period stretches, down to ``MIN_FRAME_HZ``
(``STARVED_FRAME_HZ`` for a late worker); below ``LOW_LOAD``, on time and with every worker well on time
(``LAG_HOLD``) it shrinks, up to ``FRAME_HZ``. Each step aims at the period that would make the process
``TARGET_LOAD`` busy (busy is about proportional to the frame rate), so the frames settle as high as the
CPU allows rather than where a fixed step left them.

The frames thin for what the server itself costs, never for other programs (``machine_load``): the
server's own share of the machine (this process and its physics workers, of every core) past
``MACHINE_HIGH`` stretches the period by what would give back the cores it lacks, and it shrinks only
while that leaves the share at most ``MACHINE_TARGET``, so that viser's event loop finds a core for a
tab's input. Late ticks and late workers count only while the server's share is at least
``OWN_LATE_SHARE``: below it, the cores are held by other programs (a browser rendering in software on a
teacher's laptop), Linux shares them fairly between the runnable threads whatever this server does, and
thinning the frames of a server using a few % of a core would only cost the tabs their motion. The
panel's notice says the server is busy only when it thins for its own share, and says that share. At the
longest period and still strained the server reports itself overloaded. CPU time is the measure, not
this thread's wall time, which counts its waits for the GIL as work (docs/performance.md).
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable

from .machine_load import MachineLoad, Shares

__all__ = [
    "FRAME_HZ",
    "HIGH_LOAD",
    "LAG_HOLD",
    "LOAD_WINDOW",
    "LOW_LOAD",
    "Load",
    "MACHINE_HIGH",
    "MACHINE_TARGET",
    "MIN_FRAME_HZ",
    "OWN_LATE_SHARE",
    "PHYSICS_LAG_S",
    "STARVED_FRAME_HZ",
    "TARGET_LOAD",
]

# Tuning constants: each line says what it trades; the measurements that chose the values are in
# docs/performance.md ("The tuning constants").
FRAME_HZ = 30.0  # frames/s per tab when the server keeps up: smooth motion, no more than a screen shows
MIN_FRAME_HZ = 10.0  # frames/s per tab the load may bring it down to: below, a drag stops looking continuous
STARVED_FRAME_HZ = 4.0  # ... and a starved worker (PHYSICS_LAG_S) lower still: the physics keeps real time first
LOAD_WINDOW = 0.5  # s of wall time per load measurement: long enough to average ticks, short enough to react
TARGET_LOAD = 0.85  # the busy fraction the frame period is sized for: CPU left for bursts (inputs, a new tab)
HIGH_LOAD, LOW_LOAD = 0.92, 0.8  # above: stretch the period; below (and on time): shrink it (a band, no saw)
PHYSICS_LAG_S = 0.03  # a worker this late on its own quanta (worker.Lateness) is starved: stretch the period
LAG_HOLD = 0.6  # a worker more than this fraction of PHYSICS_LAG_S late is nearly starved: the period holds
MACHINE_HIGH, MACHINE_TARGET = 0.85, 0.78  # the server's own share of every core (``machine_load``): above HIGH
# stretch the period so the process's frames would bring it to TARGET; shrink only while it stays at most TARGET
OWN_LATE_SHARE = 0.5  # late ticks or workers are the server's doing only while it holds this share of every core


class Load:
    """Busy fraction of the viser process (CPU seconds per wall second) and the frame period it implies."""

    def __init__(self, machine: Callable[[], Shares | None] | None = None, cores: int | None = None) -> None:
        self.period = 1.0 / FRAME_HZ
        self.busy = 0.0  # last window's busy fraction
        self.machine: float | None = None  # last window's busy fraction of every core (None: not known)
        self.own: float | None = None  # ... and the server's own share of it: this process and its workers
        self._machine = MachineLoad() if machine is None else machine
        self._cores = cores or os.cpu_count() or 1
        self.behind = 0.0  # last window's mean lateness of a tick, in frame periods
        self.starving = False  # in the last window, a physics worker ran late (``physics_late``)
        self.caused = False  # the last window thinned or held the frames for the server's own cost
        self._lag = 0.0  # the largest worker lag of this window's snapshots (s)
        self._busy_s = self._late_s = 0.0
        self._ticks = 0
        self.window_start = time.perf_counter()

    @property
    def frame_hz(self) -> float:
        return 1.0 / self.period

    @property
    def thinning(self) -> bool:
        """The frames are being thinned (below 90 % of FRAME_HZ): the sessions refresh their plots,
        trails and status less often too."""
        return self.frame_hz < 0.9 * FRAME_HZ

    @property
    def overloaded(self) -> bool:
        """At the longest frame period and still busy (the process, or the server's share of the
        machine): the physics itself is at risk."""
        return self.period >= 1.0 / MIN_FRAME_HZ - 1e-9 and (self._strained or self._machine_full)

    def every(self, period: float, frames: float) -> float:
        """``period`` (s), or while the frames are thinned the longer of it and ``frames`` frame periods:
        a tab's other refreshes (plots, status, trails) thin with its frames."""
        return max(period, frames * self.period) if self.thinning else period

    def notice(self) -> str | None:
        """What the panel says about the server's load: only when it thins the frames for its own cost,
        saying that cost and what it does (None otherwise, whatever other programs do)."""
        if not (self.thinning and self.caused):
            return None
        hz = f"{self.frame_hz:.0f} frames/s per tab"
        if self.overloaded:
            return f"server overloaded: {self._cost()}; {hz}, its fewest, and the simulations may fall behind"
        return f"server busy: {self._cost()}; frames thinned to {hz} so that the simulations keep real time"

    def _cost(self) -> str:
        """What the server uses: its share of the cores where known, else its process's share of one."""
        if self.own is None:
            return f"its process uses {100 * self.busy:.0f} % of a core"
        return f"it uses {100 * self.own:.0f} % of the {self._cores} cores"

    @property
    def _own_cause(self) -> bool:
        """Lateness is the server's own doing: its share of the machine is OWN_LATE_SHARE or more (or not
        known: then it is assumed to be)."""
        return self.own is None or self.own >= OWN_LATE_SHARE

    @property
    def _starved(self) -> bool:
        """A physics worker late on its quanta for the server's own cost."""
        return self.starving and self._own_cause

    @property
    def _strained(self) -> bool:
        """Busy past HIGH_LOAD, or (for the server's own cost) ticking more than a period late (the process
        cannot get the CPU) or a physics worker late on its quanta (it cannot: physics first)."""
        return self.busy > HIGH_LOAD or (self._own_cause and (self.behind > 1.0 or self.starving))

    @property
    def _machine_full(self) -> bool:
        return self.own is not None and self.own > MACHINE_HIGH

    def _machine_factor(self) -> float:
        """The period's stretch that would bring the server's share to MACHINE_TARGET by thinning this
        process's frames alone (its CPU about proportional to the frame rate): busy / (busy − excess), with
        excess = (own − MACHINE_TARGET) × cores the cores to give back."""
        excess = (self.own - MACHINE_TARGET) * self._cores
        return self.busy / max(self.busy - excess, 0.2 * self.busy, 1e-9)

    def physics_late(self, lag: float) -> None:
        """A snapshot's worker lag (s, ``worker.Lateness``): past PHYSICS_LAG_S, this window is strained;
        past LAG_HOLD of it, the period may not shrink (both for the server's own cost only)."""
        if lag > self._lag:
            self._lag = lag

    def _read_machine(self) -> None:
        shares = self._machine()
        if shares is None:
            self.machine = self.own = None
            return
        self.machine = shares.machine
        self.own = min(1.0, shares.workers + self.busy / self._cores)

    def add(self, busy_seconds: float, now: float, late: float = 0.0) -> None:
        """One tick: the process's CPU seconds since the last, and how late (s) the tick started."""
        self._busy_s += busy_seconds
        self._late_s += late
        self._ticks += 1
        wall = now - self.window_start
        if wall < LOAD_WINDOW - 1e-9:  # (ten ticks of LOAD_WINDOW / 10 sum to a hair under it in floats)
            return
        self.busy = self._busy_s / wall
        self.behind = self._late_s / self._ticks / self.period
        lag, self._lag = self._lag, 0.0
        self.starving = lag > PHYSICS_LAG_S
        self._read_machine()
        held = lag > LAG_HOLD * PHYSICS_LAG_S and self._own_cause
        self.caused = self._strained or self._machine_full or held
        # the busy fraction is about proportional to the frame rate: the period that would give TARGET_LOAD,
        # approached by at most 1.5x (stretching) or 1.1x (shrinking) a window (late ticks: 1.25x; late workers:
        # 1.2x, 1.5x past twice PHYSICS_LAG_S)
        if self._strained:
            starved = self._starved
            late_workers = 1.5 if lag > 2.0 * PHYSICS_LAG_S else 1.2
            factor = late_workers if starved else self.busy / TARGET_LOAD if self.busy > HIGH_LOAD else 1.25
            longest = 1.0 / (STARVED_FRAME_HZ if starved else MIN_FRAME_HZ)
            self.period = max(self.period, min(self.period * min(max(factor, 1.05), 1.5), longest))
        elif self._machine_full:  # the process keeps up, the server's processes together fill the machine
            factor = min(max(self._machine_factor(), 1.05), 1.5)
            self.period = max(self.period, min(self.period * factor, 1.0 / MIN_FRAME_HZ))
        elif self.busy < LOW_LOAD and not held and (self.behind < 0.5 or not self._own_cause):
            shrunk = max(self.period * max(self.busy / TARGET_LOAD, 1.0 / 1.1), 1.0 / FRAME_HZ)
            added = self.busy * (self.period / shrunk - 1.0) / self._cores  # the share the frames would add
            if self.own is None or self.own + added <= MACHINE_TARGET:
                self.period = shrunk
        self._busy_s = self._late_s = 0.0
        self._ticks, self.window_start = 0, now
