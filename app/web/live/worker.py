"""Physics worker processes: the sessions' simulations, off the viser process's interpreter.

One worker per core; each session is pinned to one worker (the least loaded when it
opens). A worker steps its sessions round-robin in deadline order, every QUANTUM of
wall time each, so 30 simulations share a core without a thread each; it answers a
frame request with the session's ``Snapshot``. Messages are the frozen dataclasses of
``commands.py``, pickled on a pipe:

    viser → worker   Open(sid, robot, state, epoch, playing, speed), Close(sid),
                     Do(sid, command)             (a PhysicsCommand for the session's LivePhysics)
                     FrameRequest(sid, n, fresh), FrameRequests(((sid, n), ...))  (several, not fresh)
    worker → viser   Answers(((sid, n, snapshot), ...))   (the answers to frame requests)

Commands and frame requests of one session travel on one pipe in order, so a frame
always shows every command sent before it. A ``fresh`` request (the frame showing an
input) is answered at once; any other when its session's quantum next comes up, with
the other answers of that wake-up in one message (one pipe write and one wake-up of the
viser process's receiving thread, not one per tab; the answer is ready long before the
tab's next frame).
"""

from __future__ import annotations

import heapq
import itertools
import math
import signal
import sys
import time

from ...physics.robot import Robot
from .commands import Answers, Close, Do, FrameRequest, FrameRequests, Open, ToWorker
from .live_physics import LivePhysics, restore
from .snapshot import Snapshot

__all__ = ["Lateness", "Worker", "due", "warm", "worker_main"]

# Tuning constants (what chose each value: docs/performance.md, "The tuning constants").
LAG_TAU = 0.1  # s: the time constant of a worker's lateness average: a 0.5 s stall shows, one late quantum not
QUANTUM = 0.01  # s between two advances of one session (10 steps at 1 ms): each advance has a fixed cost
SLACK = 0.005  # s: a wake-up also advances the sessions due within this: one wake-up per QUANTUM, not per session
POLL_EVERY = 0.001  # s: a long wake-up reads its pipe this often between sessions, so an input is not kept waiting


def warm() -> None:
    """One step of a planar simulation, so the compiled kernel (``run/compiled_step``) is built, or
    loaded from numba's cache, when the worker starts: on a tab's first step it stalled 0.5-2 s; and
    the live steps' compiled loop loaded if it is in the cache (``compiled_window.ready``).
    Best effort: a robot file refused at load (its presets are left out of the app) warms nothing."""
    from ...exceptions import VbicError
    from ...run import compiled_window
    from ...run.factory import build_simulation
    from ...scenario.preset import load

    try:
        build_simulation(load("fig4").cases[0]).step()
    except VbicError:
        pass
    compiled_window.ready()


class Lateness:
    """How late a worker has lately run its sessions' quanta (s): a running average of now −
    expected (QUANTUM after the session's previous advance began) over each advance it makes on
    its own clock, weighted by the wall time since the previous one (time constant LAG_TAU: a
    0.5 s stall counts as such with one session or thirty). A worker that gets its CPU runs them
    within a few ms; one starved of it (the machine full: the viser process, other programs)
    runs them late, and past ``pacing.MAX_CATCH_UP`` its simulations drop time (RTF < 1). Sent
    in every snapshot (``lag``): the viser process thins its frames on it, physics first."""

    def __init__(self, start: float | None = None) -> None:
        self.value = 0.0
        self._last = time.perf_counter() if start is None else start  # when the last advance began (s)

    def add(self, late: float, now: float) -> None:
        weight = 1.0 - math.exp(-max(0.0, now - self._last) / LAG_TAU)
        self._last = now
        self.value += weight * (late - self.value)


def worker_main(conn, inherited=()) -> None:
    """The worker process's loop (until the viser process goes away: EOF on ``conn``).

    inherited: the viser process's ends of the pipes, copied into this process by fork: closed here.
    A terminal's Ctrl-C reaches the whole process group: the worker ignores it and stops when the
    viser process, which owns the shutdown, goes away. SIGTERM ends it at once, as
    multiprocessing's exit handler expects (fork copied the server's handler, which would raise).
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    warm()
    for other in inherited:
        other.close()
    worker = Worker(conn)
    try:
        while True:
            worker.wait_and_handle()
            worker.advance_due()
    except (EOFError, OSError):
        return  # the viser process is gone


def due(heap: list, now: float) -> list[tuple[int, float]]:
    """Pop the sessions to advance at ``now``: every one due by ``now + SLACK``, as (session id, expected
    time of its advance), soonest first."""
    taken = []
    while heap and heap[0][0] <= now + SLACK:
        _, _, sid, expected = heapq.heappop(heap)
        taken.append((sid, expected))
    return taken


class Worker:
    """One worker's sessions, their schedule and the frame requests waiting for their quantum."""

    def __init__(self, conn) -> None:
        self.conn = conn
        self.robots: dict[str, Robot] = {}  # one Pinocchio model per robot, shared by this worker's sessions
        self.physics: dict[int, LivePhysics] = {}
        self.heap: list[tuple[float, int, int, float]] = []  # (run at, order, session id, expected: Lateness)
        self.order = itertools.count()
        self.lateness = Lateness()
        self.wanted: dict[int, int] = {}  # session id → the number of its frame request waiting for its quantum

    def wait_and_handle(self) -> None:
        """Wait for a message or the next quantum; handle every message there is."""
        heap, conn = self.heap, self.conn
        timeout = None if not heap else max(0.0, heap[0][0] - time.perf_counter())
        if conn.poll(timeout):
            self._handle_waiting()

    def _handle_waiting(self) -> None:
        """Handle every message there is (without waiting)."""
        conn = self.conn
        while conn.poll(0):
            self._handle(conn.recv())

    def advance_due(self) -> None:
        """Advance the sessions due now (``due``), answer their waiting frame requests in one message;
        between two sessions, at least every POLL_EVERY, handle the messages that came meanwhile (an
        input's fresh request is answered then, not after the whole wake-up)."""
        now = polled = time.perf_counter()
        answers = []
        for sid, expected in due(self.heap, now):
            if (moment := time.perf_counter()) - polled >= POLL_EVERY:
                polled = moment
                self._handle_waiting()
            self.lateness.add(max(0.0, now - expected), now)
            live = self.physics.get(sid)
            if live is None:
                continue
            try:
                live.advance(now)
                snap = live.snapshot(self.lateness.value) if sid in self.wanted else None
            except Exception as err:  # a bug in one session: pause it and say why, not stop the worker
                if (snap := self._paused(sid, live, err)) is None:
                    continue
            if snap is not None and sid in self.wanted:
                answers.append((sid, self.wanted.pop(sid), snap))
            # next at QUANTUM after this advance ends, expected QUANTUM after it began: a stall during
            # the advance (the process preempted, or stopped) counts as lateness too
            heapq.heappush(self.heap, (max(now, time.perf_counter()) + QUANTUM, next(self.order), sid, now + QUANTUM))
        if answers:
            self.conn.send(Answers(tuple(answers)))

    def _paused(self, sid: int, live: LivePhysics, err: Exception) -> Snapshot | None:
        """A session whose step, snapshot or command raised: paused with the reason, which its next
        snapshot carries to the tab ("internal error: …"); dropped (None) if it cannot even give one."""
        live.fail(f"internal error: {type(err).__name__}: {err}")
        try:
            return live.snapshot(self.lateness.value)
        except Exception as again:
            print(f"vbic-demo physics worker: session {sid} dropped: {type(again).__name__}: {again}", file=sys.stderr)
            self.physics.pop(sid, None)
            self.wanted.pop(sid, None)
            return None

    def _handle(self, message: ToWorker) -> None:
        try:
            self.dispatch(message)
        except (EOFError, OSError):
            raise
        except Exception as err:  # one session's bad command must not stop the worker's other sessions
            print(f"vbic-demo physics worker: {message!r} failed: {type(err).__name__}: {err}", file=sys.stderr)
            sid = getattr(message, "sid", None)
            if (live := self.physics.get(sid)) is not None:
                self._paused(sid, live, err)

    def dispatch(self, message: ToWorker) -> None:
        """Act on one message from the viser process (a ``TypeError`` if it is none of ``ToWorker``)."""
        physics = self.physics
        match message:
            case Open(sid, robot_name, state, epoch, playing, speed):
                robot = self.robots.get(robot_name) or self.robots.setdefault(robot_name, Robot(robot_name))
                reopened = sid in physics  # (another preset or case: its quanta go on, one heap entry per session)
                physics[sid] = LivePhysics(restore(robot, state), epoch, playing, speed)
                if not reopened:
                    at = time.perf_counter() + QUANTUM
                    heapq.heappush(self.heap, (at, next(self.order), sid, at))
            case Close(sid):
                physics.pop(sid, None)  # its heap entry is dropped when it comes up
                self.wanted.pop(sid, None)
            case Do(sid, command):
                if sid in physics:
                    physics[sid].apply(command)
            case FrameRequests(requests):
                for sid, n in requests:
                    if sid in physics:
                        self.wanted[sid] = n
            case FrameRequest(sid, n, fresh):
                live = physics.get(sid)
                if live is None:
                    pass
                elif fresh:
                    live.advance(time.perf_counter())
                    self.wanted.pop(sid, None)  # (answered by this one: numbers only grow)
                    self.conn.send(Answers(((sid, n, live.snapshot(self.lateness.value)),)))
                else:
                    self.wanted[sid] = n
            case _:
                raise TypeError(f"not a message to a physics worker: {message!r}")
