"""Physics worker processes: the sessions' simulations, off the viser process's interpreter.

One worker per core; each session is pinned to one worker (the least loaded when it
opens). A worker steps its sessions round-robin in deadline order, every QUANTUM of
wall time each, so 30 simulations share a core without a thread each; it answers a
frame request with the session's ``Snapshot``. Messages are pickled tuples on a pipe:

    viser → worker   ("open", sid, (robot name, Simulation attributes), epoch, playing, speed)
                     ("close", sid)
                     ("do", sid, kind, value)    (a LivePhysics command)
                     ("frame", sid, n)           ("quit",)
    worker → viser   ("frame", sid, n, snapshot)   (the answer to frame request n)

Commands and frame requests of one session travel on one pipe in order, so a frame
always shows every command sent before it.
"""

from __future__ import annotations

import heapq
import itertools
import math
import signal
import sys
import time

from ..physics.robot import Robot
from .live_physics import LivePhysics, restore

LAG_TAU = 0.1  # s: the time constant of a worker's running average of its lateness (Lateness)
QUANTUM = 0.01  # s of wall time between two advances of one session (10 control steps at 1 ms): each
# advance costs a pipe poll and bookkeeping (~15 µs); a frame request advances its session to that moment anyway


def _warm() -> None:
    """One step of a planar simulation, so the compiled kernel (``run/compiled_step``) is built, or
    loaded from numba's cache, when the worker starts: on a tab's first step it stalled 0.5-2 s."""
    from ..run.factory import build_simulation
    from ..scenario.preset import load

    build_simulation(load("fig4").cases[0]).step()


class Lateness:
    """How late a worker has lately run its sessions' quanta (s): a running average of now −
    expected (QUANTUM after the session's previous advance began) over each advance it makes on
    its own clock, weighted by the wall time since the previous one (time constant LAG_TAU: a
    0.5 s stall counts as such with one session or thirty). A worker that gets its CPU runs them
    within a few ms; one starved of it (the machine full: the viser process, other programs)
    runs them late, and past ``pacing.MAX_CATCH_UP`` its simulations drop time (RTF < 1). Sent
    in every snapshot (``lag``): the viser process thins its frames on it, physics first."""

    def __init__(self) -> None:
        self.value = 0.0
        self._last = time.perf_counter()

    def add(self, late: float, now: float) -> None:
        weight = 1.0 - math.exp(-max(0.0, now - self._last) / LAG_TAU)
        self._last = now
        self.value += weight * (late - self.value)


def worker_main(conn, inherited=()) -> None:
    """The worker process's loop (until "quit" or the viser process goes away: EOF on ``conn``).

    inherited: the viser process's ends of the pipes, copied into this process by fork: closed here.
    A terminal's Ctrl-C reaches the whole process group: the worker ignores it and stops when the
    viser process, which owns the shutdown, sends "quit" or goes away. SIGTERM ends it at once, as
    multiprocessing's exit handler expects (fork copied the server's handler, which would raise).
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    _warm()
    for other in inherited:
        other.close()
    robots: dict[str, Robot] = {}  # one Pinocchio model per robot, shared by this worker's sessions
    physics: dict[int, LivePhysics] = {}
    heap: list[tuple[float, int, int, float]] = []  # (run at, order, session id, expected: see Lateness)
    order = itertools.count()
    lateness = Lateness()
    while True:
        timeout = None if not heap else max(0.0, heap[0][0] - time.perf_counter())
        try:
            if conn.poll(timeout):
                while True:
                    if not _handle(conn, conn.recv(), physics, robots, heap, order, lateness):
                        return
                    if not conn.poll(0):
                        break
        except (EOFError, OSError):
            return  # the viser process is gone
        now = time.perf_counter()
        while heap and heap[0][0] <= now:
            _, _, sid, expected = heapq.heappop(heap)
            lateness.add(now - expected, now)
            live = physics.get(sid)
            if live is not None:
                live.advance(now)
                # next at QUANTUM after this advance ends, expected QUANTUM after it began: a stall during
                # the advance (the process preempted, or stopped) counts as lateness too
                heapq.heappush(heap, (max(now, time.perf_counter()) + QUANTUM, next(order), sid, now + QUANTUM))


def _handle(conn, message: tuple, physics, robots, heap, order, lateness: Lateness) -> bool:
    try:
        return _dispatch(conn, message, physics, robots, heap, order, lateness)
    except (EOFError, OSError):
        raise
    except Exception as err:  # one session's bad command must not stop the worker's other sessions
        print(f"vbic-demo physics worker: {message[0]} failed: {type(err).__name__}: {err}", file=sys.stderr)
        return True


def _dispatch(conn, message: tuple, physics, robots, heap, order, lateness: Lateness) -> bool:
    kind, args = message[0], message[1:]
    if kind == "quit":
        return False
    if kind == "open":
        sid, (robot_name, state), epoch, playing, speed = args
        robot = robots.get(robot_name) or robots.setdefault(robot_name, Robot(robot_name))
        physics[sid] = LivePhysics(restore(robot, state), epoch, playing, speed)
        due = time.perf_counter() + QUANTUM
        heapq.heappush(heap, (due, next(order), sid, due))
    elif kind == "close":
        physics.pop(args[0], None)  # its heap entry is dropped when it comes up
    elif kind == "do":
        sid, command, value = args
        if sid in physics:
            physics[sid].apply(command, value)
    elif kind == "frame":
        sid, n = args
        live = physics.get(sid)
        if live is not None:
            live.advance(time.perf_counter())
            conn.send(("frame", sid, n, live.snapshot(lateness.value)))
    return True
