"""One thread ticks every live session, deadline-ordered: no thread per tab.

A thread per tab made 20 tabs queue for the GIL around short Pinocchio calls (the
convoy effect): the process burnt 1.2 cores while every simulation ran at under half
of real time. Here one thread takes the session whose next frame is due soonest,
ticks it (drain its events, advance its physics by the wall time it is owed, publish
one frame), and gives it its next deadline one frame period later.

Physics first, frames second: the physics runs in worker processes at normal priority
(they pace themselves by the wall clock), this thread at a lower one (``FRAMES_NICE``), so
a full machine thins the frames first.

The frame period follows the load (``frame_load.Load``: the server's own cost, never other
programs').

A tick may defer a job (``later``) by up to LATER_S: the wake-up of viser's event loop that sends its
frame, so that one wake-up sends the frames of every tab ticked meanwhile.

The thread starts with the first session and ends with the last one (an idle server
runs nothing).
"""

from __future__ import annotations

import heapq
import itertools
import math
import os
import sys
import threading
import time
from typing import Protocol

from .frame_load import (
    FRAME_HZ,
    HIGH_LOAD,
    LAG_HOLD,
    LOAD_WINDOW,
    LOW_LOAD,
    MACHINE_HIGH,
    MACHINE_TARGET,
    MIN_FRAME_HZ,
    OWN_LATE_SHARE,
    PHYSICS_LAG_S,
    STARVED_FRAME_HZ,
    TARGET_LOAD,
    Load,
)

__all__ = [
    "CPU_SAMPLE",
    "FRAMES_NICE",
    "FRAME_HZ",
    "Gates",
    "HIGH_LOAD",
    "HURRY_HZ",
    "LAG_HOLD",
    "LATER_S",
    "LOAD_WINDOW",
    "LOW_LOAD",
    "Load",
    "MACHINE_HIGH",
    "MACHINE_TARGET",
    "MIN_FRAME_HZ",
    "OWN_LATE_SHARE",
    "PHYSICS_LAG_S",
    "SCHEDULER",
    "STARVED_FRAME_HZ",
    "Scheduler",
    "TARGET_LOAD",
    "Tickable",
    "lower_priority",
]

# Tuning constants: each line says what it trades; the measurements that chose the values are in
# docs/performance.md ("The tuning constants").
LATER_S = 0.004  # s a deferred job (``later``: viser's loop's wake-up) may wait, so one wake-up sends many frames
HURRY_HZ = 60.0  # inputs/s one session may jump the queue with: a flooding client cannot starve the class
CPU_SAMPLE = 0.05  # s between two readings of the process's CPU time: each reading costs ~0.1 ms
FRAMES_NICE = 1  # the publishing thread's niceness above the process's: a full machine gives the physics the CPU


def lower_priority(step: int = FRAMES_NICE) -> None:
    """Raise the calling thread's niceness by ``step`` (Linux: per thread; elsewhere nothing)."""
    try:
        tid = threading.get_native_id()
        os.setpriority(os.PRIO_PROCESS, tid, min(19, os.getpriority(os.PRIO_PROCESS, tid) + step))
    except (AttributeError, OSError):
        pass


class Tickable(Protocol):
    def tick(self, now: float) -> None: ...


class Scheduler:
    """Ticks registered sessions in deadline order on one thread (started on demand)."""

    def __init__(self, name: str = "vbic-scheduler") -> None:
        self.name = name
        self.load = Load()
        self._lock = threading.Condition()
        self._heap: list[tuple[float, int, Tickable]] = []
        self._members: set[int] = set()  # id() of the registered sessions
        self._valid: dict[int, int] = {}  # id() → the order number of its one valid heap entry
        self._again: dict[int, bool] = {}  # id() → hurried during its tick (True: by an answer)
        self._late = 0.0  # s the tick being run started after it was due
        self._due = -math.inf  # when the tick being run was due (-inf: hurried)
        self._hurried: dict[int, float] = {}  # id() → when it last jumped the queue (``_urgent``)
        self._ticking: Tickable | None = None
        self._order = itertools.count()
        self._thread: threading.Thread | None = None
        self._later: dict = {}  # jobs deferred by ticks (``later``), run at _later_at or before a wait
        self._later_at = math.inf
        self._later_from: set[int] = set()  # id() of the sessions whose ticks deferred them (run before theirs)

    def __len__(self) -> int:
        return len(self._members)

    def _push(self, due: float, session: Tickable) -> None:
        """(Re)queue ``session`` at ``due``; any earlier entry of it becomes stale (lock held)."""
        order = next(self._order)
        self._valid[id(session)] = order
        heapq.heappush(self._heap, (due, order, session))

    def add(self, session: Tickable) -> None:
        with self._lock:
            self._members.add(id(session))
            self._push(time.perf_counter(), session)
            if self._thread is None or not self._thread.is_alive():
                self._thread = threading.Thread(target=self._run, name=self.name, daemon=True)
                self._thread.start()
            self._lock.notify()

    def remove(self, session: Tickable, timeout: float = 2.0) -> None:
        """Unregister; on return the session is not being ticked and never will be again."""
        with self._lock:
            self._members.discard(id(session))
            self._valid.pop(id(session), None)
            self._hurried.pop(id(session), None)
            self._lock.notify()
            if threading.current_thread() is not self._thread:
                self._lock.wait_for(lambda: self._ticking is not session, timeout)

    def hurry(self, session: Tickable, answer: bool = False) -> None:
        """Tick ``session`` before any other (a user's input: its frame should wait neither a period
        nor, on a loaded server, behind the sessions already due). ``answer``: the worker's snapshot
        showing that input has arrived; the input's second jump, not counted against HURRY_HZ (else
        it came a few ms after the first and waited behind every overdue session: 85 ms at 60 tabs)."""
        with self._lock:
            if id(session) not in self._members:
                return
            if self._ticking is session:  # during its tick: tick it again right after
                self._again[id(session)] = self._again.get(id(session), False) or answer
            else:
                self._push(self._urgent(session, answer), session)
                self._lock.notify()

    def _urgent(self, session: Tickable, answer: bool = False) -> float:
        """The due time of a hurried tick: before every other, at most HURRY_HZ times a second per
        session (a client flooding inputs gets its ticks in deadline order, as any other), an
        answer always (a session asks for one only after a tick that drained inputs); lock held."""
        if answer:
            return -math.inf
        now = time.perf_counter()
        if now - self._hurried.get(id(session), -math.inf) < 1.0 / HURRY_HZ:
            return now
        self._hurried[id(session)] = now
        return -math.inf

    def later(self, job) -> None:
        """Run ``job()`` on the ticking thread LATER_S after the first job deferred since the last run (the
        ticks due meanwhile go first, but never the deferring session's own next tick: its frame goes out
        before its next one is drawn), once however often the ticks asked meanwhile: one wake-up of
        viser's loop for several tabs' frames (``pose_wire.LoopWakeups``). From any other thread, now."""
        if threading.current_thread() is not self._thread:
            job()
            return
        if not self._later:
            self._later_at = time.perf_counter() + LATER_S
        self._later[job] = None
        self._later_from.add(id(self._ticking))

    def _run_later_unlocked(self) -> None:
        """Run the deferred jobs with the lock released (held on entry and on return)."""
        self._lock.release()
        try:
            self._run_later()
        finally:
            self._lock.acquire()

    def _run_later(self) -> None:
        jobs, self._later, self._later_at = list(self._later), {}, math.inf
        self._later_from.clear()
        for job in jobs:
            try:
                job()
            except Exception as err:  # a bug must not stop the ticks of every session
                print(f"vbic-demo scheduler: a deferred job failed: {type(err).__name__}: {err}", file=sys.stderr)

    def has(self, session: Tickable) -> bool:
        return id(session) in self._members

    def _next(self) -> Tickable | None:
        """The session due soonest, once it is due; None when no session is left."""
        with self._lock:
            while True:
                while self._heap and self._valid.get(id(self._heap[0][2])) != self._heap[0][1]:
                    heapq.heappop(self._heap)  # removed sessions and superseded entries leave lazily
                if not self._heap:
                    if self._later:  # (the last session's frame still goes out)
                        self._run_later_unlocked()
                        continue
                    self._thread = None
                    return None
                due, _, session = self._heap[0]
                now = time.perf_counter()
                wait = due - now
                # (math.inf while nothing is deferred; a late session due again before its own deferred job ran)
                if now >= self._later_at or (wait <= 0 and id(session) in self._later_from):
                    self._run_later_unlocked()
                    continue
                if wait <= 0:
                    heapq.heappop(self._heap)
                    self._ticking = session
                    self._late = -wait if due > -math.inf else 0.0  # (a hurried tick is not late)
                    self._due = due
                    return session
                self._lock.wait(min(wait, self._later_at - now))

    def _run(self) -> None:
        lower_priority()
        cpu, cpu_read = time.process_time(), time.perf_counter()
        while (session := self._next()) is not None:
            start = time.perf_counter()
            try:
                session.tick(start)
            finally:
                end, busy = time.perf_counter(), 0.0
                if end - cpu_read >= CPU_SAMPLE:  # the process's CPU since the last reading (see Load)
                    cpu_now, cpu_read = time.process_time(), end
                    busy, cpu = cpu_now - cpu, cpu_now
                self.load.add(busy, end, self._late)
                with self._lock:
                    self._ticking = None
                    if id(session) in self._members:
                        again = self._again.pop(id(session), None)
                        due = self._next_due(start, end) if again is None else self._urgent(session, again)
                        self._push(due, session)
                    self._lock.notify_all()

    def _next_due(self, start: float, end: float) -> float:
        """A period after the tick was due, not after it started: a thread that waits a few ms for a core
        at each wake-up (other programs hold the cores) keeps the frame rate, its waits do not add to
        every period (they had cost one tab beside busy programs 30 → 22 frames/s). A tick more than a
        period late, or hurried, restarts the cadence at its start; a tick longer than the period is
        followed at once."""
        period = self.load.period
        base = self._due if start - self._due < period else start
        return max(base + period, end)


class Gates:
    """Time-based gates of one session's publishing: ``due(name, now, period)`` is True at most
    once per ``period`` seconds (a frame rate that follows the load keeps each rate in seconds)."""

    def __init__(self) -> None:
        self._next: dict[str, float] = {}

    def due(self, name: str, now: float, period: float) -> bool:
        if now < self._next.get(name, 0.0):
            return False
        self._next[name] = now + period
        return True


SCHEDULER = Scheduler()  # the process's one scheduler: every session of every server
