"""The viser process's end of the physics workers: a pool of processes, one link per session.

``WorkerPool`` starts one worker process per core (``worker.worker_main``) and a
receiver thread per worker that files each incoming ``Snapshot`` with its session's
``Link``. A link carries the typed messages of ``commands.py`` out, in order, and
files the snapshots that come back; a session's simulation talks through it
(``linked_simulation.LinkedSimulation``).
"""

from __future__ import annotations

import itertools
import multiprocessing
import os
import threading

from . import machine_load
from .commands import Close, Do, FrameRequest, FrameRequests, PhysicsCommand, ToWorker
from .snapshot import Snapshot
from .worker import worker_main

__all__ = ["Link", "Requests", "WorkerPool", "pool"]


class Link:
    """One session's end of its worker: commands out (in order), snapshots in."""

    def __init__(self, pool: WorkerPool, worker: int, sid: int) -> None:
        self.pool, self.worker, self.sid = pool, worker, sid
        self._arrived = threading.Condition()
        self._latest: Snapshot | None = None
        self._latest_n = 0  # number of the request the newest snapshot answers
        self._sent_n = 0
        self._taken_n = 0
        self._waiter: tuple[int, object] | None = None  # (request number, callable) for ``on_answer``
        self.closed = False

    def send(self, message: ToWorker) -> None:
        if not self.closed:
            self.pool.send(self.worker, message)

    def do(self, command: PhysicsCommand) -> None:
        """``command`` for our session's physics, after every message sent before it."""
        self.send(Do(self.sid, command))

    def request(self, fresh: bool = False, later=None) -> int:
        """Ask for a snapshot (one in flight, unless ``fresh``: then one that shows every command sent
        so far, sent at once); returns the request's number. ``later``: a request that is not fresh
        goes with the other sessions' in one message when ``later`` runs the job it is given
        (``Scheduler.later``; ``Requests``)."""
        with self._arrived:
            if self.closed or (not fresh and self._sent_n > self._latest_n):
                return self._sent_n
            self._sent_n += 1
            n = self._sent_n
        if fresh or later is None:  # (one thread, the scheduler's, requests: numbers go out in order)
            self.send(FrameRequest(self.sid, n, fresh))
        else:
            self.pool.requests.add(self.worker, self.sid, n, later)
        return n

    def take(self, at_least: int = 0, wait: float = 0.0) -> Snapshot | None:
        """The newest snapshot not taken yet, waiting up to ``wait`` s for the answer to request
        ``at_least``; None if there is none."""
        with self._arrived:
            if wait > 0.0:
                self._arrived.wait_for(lambda: self._latest_n >= at_least, wait)
            return self._take_locked()

    def _take_locked(self) -> Snapshot | None:
        if self._latest_n <= self._taken_n:
            return None
        self._taken_n = self._latest_n
        snapshot, self._latest = self._latest, None
        return snapshot

    def take_showing(self, n: int) -> tuple[Snapshot | None, bool]:
        """As ``take``, and whether the snapshots taken so far include the answer to request ``n`` (the
        one showing an input), read under one lock: an answer arriving just after is not counted as
        taken (it was, when a check after ``take`` counted it and the frame showed the snapshot before)."""
        with self._arrived:
            return self._take_locked(), self._taken_n >= n

    def on_answer(self, n: int, call) -> bool:
        """Have ``call()`` run (on the receiving thread) when the answer to request ``n`` arrives;
        False if it has arrived already (nothing to wait for)."""
        with self._arrived:
            if self._latest_n >= n:
                return False
            self._waiter = (n, call)
            return True

    def deliver(self, n: int, snapshot: Snapshot) -> None:
        call = None
        with self._arrived:
            if n > self._latest_n:
                self._latest, self._latest_n = snapshot, n
                self._arrived.notify_all()
                if self._waiter is not None and n >= self._waiter[0]:
                    call, self._waiter = self._waiter[1], None
        if call is not None:
            call()

    def close(self) -> None:
        if not self.closed:
            self.send(Close(self.sid))
            self.closed = True
            self.pool.forget(self)


class Requests:
    """Frame requests that are not fresh, filed per worker until the job given to ``later`` sends them:
    one pipe write, and one wake-up of the worker, for several sessions' requests (a write per frame
    costs the publishing thread: docs/performance.md). Such an answer is not needed before the tab's
    next frame, a period later; a fresh one (an input's) is sent at once."""

    def __init__(self, workers: int, send) -> None:
        self._send = send  # (worker, message)
        self._lock = threading.Lock()
        self._filed: list[list[tuple[int, int]]] = [[] for _ in range(workers)]  # per worker: (sid, n)

    def add(self, worker: int, sid: int, n: int, later) -> None:
        with self._lock:
            self._filed[worker].append((sid, n))
        later(self.send_all)

    def send_all(self) -> None:
        with self._lock:
            batches, self._filed = self._filed, [[] for _ in self._filed]
        for worker, batch in enumerate(batches):
            if batch:
                self._send(worker, FrameRequests(tuple(batch)))


class WorkerPool:
    """One physics process per core; sessions pinned to the least loaded one."""

    def __init__(self, workers: int | None = None) -> None:
        n = workers or _workers_from_env() or max(1, os.cpu_count() or 1)
        # fork: fast and before the viser server's threads exist (the first pool is made first thing)
        context = multiprocessing.get_context("fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn")
        self._conns, self._procs, self._locks = [], [], []
        for i in range(n):
            ours, theirs = context.Pipe()
            # The child closes its copies of our ends (fork inherits them): else it never sees EOF
            # when this process dies, and outlives it.
            inherited = (*self._conns, ours)
            process = context.Process(
                target=worker_main, args=(theirs, inherited), name=f"vbic-physics-{i}", daemon=True
            )
            process.start()
            theirs.close()
            self._conns.append(ours)
            self._procs.append(process)
            self._locks.append(threading.Lock())
        machine_load.register(self.pids())  # the server's own share of the machine (the frame pacing)
        self._links: dict[int, Link] = {}
        self.requests = Requests(n, self.send)
        self._lock = threading.Lock()
        self._ids = itertools.count()
        for i in range(n):
            threading.Thread(target=self._receive, args=(i,), name=f"vbic-physics-rx-{i}", daemon=True).start()

    def __len__(self) -> int:
        return len(self._conns)

    def link(self) -> Link:
        with self._lock:
            loads = [0] * len(self._conns)
            for link in self._links.values():
                loads[link.worker] += 1
            link = Link(self, loads.index(min(loads)), next(self._ids))
            self._links[link.sid] = link
            return link

    def forget(self, link: Link) -> None:
        with self._lock:
            self._links.pop(link.sid, None)

    def pids(self) -> list[int]:
        return [p.pid for p in self._procs]

    def send(self, worker: int, message: ToWorker) -> None:
        with self._locks[worker]:
            try:
                self._conns[worker].send(message)
            except (BrokenPipeError, OSError):
                pass  # the worker is gone (shutting down): nothing to deliver to

    def _receive(self, worker: int) -> None:
        conn = self._conns[worker]
        while True:
            try:
                answers = conn.recv().answers  # (an Answers)
            except (EOFError, OSError):
                return
            for sid, n, snapshot in answers:
                with self._lock:
                    link = self._links.get(sid)
                if link is not None:
                    link.deliver(n, snapshot)


def _workers_from_env() -> int | None:
    """VBIC_DEMO_WORKERS=N: N physics processes (several servers sharing one machine split its cores)."""
    value = os.environ.get("VBIC_DEMO_WORKERS", "")
    return max(1, min(64, int(value))) if value.isdigit() else None


_POOL: WorkerPool | None = None
_POOL_LOCK = threading.Lock()


def pool() -> WorkerPool:
    """The process's worker pool (started on first use: every server of the process shares it)."""
    global _POOL
    with _POOL_LOCK:
        if _POOL is None:
            _POOL = WorkerPool()
        return _POOL
