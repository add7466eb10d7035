"""A user's input jumps the scheduler's queue, even on an overloaded server, but a flood does not.

Twenty fake sessions that each take 3 ms to tick keep one scheduler behind (a round takes 60 ms,
the frame period is at most 100 ms): every session is always overdue. A hurried session must be
ticked next (after the tick in progress), not after the ~19 sessions due before it; a session
whose client floods inputs jumps the queue at most HURRY_HZ times a second.
"""

from __future__ import annotations

import contextlib
import threading
import time

from vbic_demo.web.live.scheduler import HURRY_HZ, Scheduler

from machines import unknown_machine
from polling import wait_until


class Busy:
    def __init__(self, log: list, name: int) -> None:
        self.log, self.name = log, name

    def tick(self, now: float) -> None:
        time.sleep(0.003)
        self.log.append((self.name, time.perf_counter()))


@contextlib.contextmanager
def _overloaded(n: int = 20):
    """A scheduler always behind: n sessions of 3 ms each (removed on leaving)."""
    log: list = []
    scheduler = Scheduler("test-scheduler")
    sessions = [Busy(log, i) for i in range(n)]
    for s in sessions:
        scheduler.add(s)
    try:
        wait_until(lambda: len(log) > 3 * n, 120, "the scheduler to run its sessions")
        yield scheduler, sessions, log
    finally:
        for s in sessions:
            scheduler.remove(s)


def _hurried(scheduler, session: Busy, log: list, answer_after: float | None = None) -> list[int]:
    """Hurry ``session`` (and ``answer_after`` s later once more, as its worker's answer, once its
    first tick is done); the sessions ticked since the (last) hurry, up to the hurried one's tick."""
    time.sleep(0.2)
    start = len(log)
    scheduler.hurry(session)
    if answer_after is not None:
        time.sleep(answer_after)
        wait_until(lambda: any(n == session.name for n, _ in log[start:]), 60, "the input's tick")
        start = len(log)  # (a loaded machine's sleep can be long: count from the answer, as it comes)
        scheduler.hurry(session, answer=True)
    wait_until(lambda: any(n == session.name for n, _ in log[start:]), 60, "the hurried tick")
    return [name for name, _ in log[start:]]


def test_a_hurried_session_is_ticked_next_on_an_overloaded_scheduler():
    with _overloaded() as (scheduler, sessions, log):
        for _ in range(5):
            after = _hurried(scheduler, sessions[7], log)
            assert after.index(7) <= 1, f"the hurried session came after {after.index(7)} other ticks"


def test_the_answer_to_an_input_jumps_the_queue_right_after_the_input_did():
    """An input's frame takes two jumps: one to drain the input (the session asks its worker for a
    snapshot showing it), one when that snapshot arrives a few ms later. The second must come next
    too, not behind the ~19 overdue sessions because the first used up the HURRY_HZ allowance."""
    with _overloaded() as (scheduler, sessions, log):
        for _ in range(5):
            after = _hurried(scheduler, sessions[7], log, answer_after=0.004)  # well within 1 / HURRY_HZ
            assert after.index(7) <= 1, f"the answer's tick came after {after.index(7)} other ticks: {after}"


def test_a_flood_of_inputs_jumps_the_queue_at_most_hurry_hz_times_a_second():
    """Flooded until every other session has ticked ROUNDS times (however long a loaded machine takes):
    the flooder's ticks are its fair share plus at most HURRY_HZ jumps per second of that wall time (a
    bound the load only loosens), and the flood starves no one."""
    rounds = 10
    with _overloaded() as (scheduler, sessions, log):
        stop = threading.Event()

        def flood():
            while not stop.is_set():
                scheduler.hurry(sessions[3])
                time.sleep(0.0002)

        flooder = threading.Thread(target=flood, daemon=True)
        start, t0 = len(log), time.perf_counter()
        flooder.start()
        others = lambda: [[n for n, _ in log[start:]].count(i) for i in range(len(sessions)) if i != 3]  # noqa: E731
        try:
            wait_until(lambda: min(others()) >= rounds, 120, f"every other session's {rounds} ticks in the flood")
        finally:
            stop.set()
            flooder.join(5)
        wall = time.perf_counter() - t0
        ticks = [name for name, _ in log[start:]]
        counts = others()
        # its fair share (as many ticks as any other) plus at most HURRY_HZ jumps a second
        assert ticks.count(3) <= max(counts) + HURRY_HZ * wall + 2, (ticks.count(3), max(counts), wall)


def _window(load, start: float, busy: float, late: float = 0.0, lag: float | None = None) -> float:
    """One load window of 10 ticks from ``start`` (the window's clock, driven by the test): each tick
    ``busy`` of its share of CPU, ``late`` s late, its snapshots carrying worker lag ``lag``. The last
    tick lands on start + LOAD_WINDOW exactly (a sum of tenths would fall short of it by a rounding,
    depending on the clock's magnitude, and leave the window open)."""
    from vbic_demo.web.live.scheduler import LOAD_WINDOW

    for k in range(1, 11):
        if lag is not None:
            load.physics_late(lag)
        load.add(busy * LOAD_WINDOW / 10, start + LOAD_WINDOW if k == 10 else start + LOAD_WINDOW * k / 10, late=late)
    return start + LOAD_WINDOW


def test_ticks_running_late_thin_the_frames_even_when_the_process_is_not_busy():
    """A process that gets little CPU (the machine is full) is not busy but its ticks start late:
    more than a period late on average stretches the frame period to MIN_FRAME_HZ and says so;
    on time again, back to FRAME_HZ."""
    from vbic_demo.web.live.scheduler import FRAME_HZ, MIN_FRAME_HZ, Load

    load = Load(machine=unknown_machine)
    now = load.window_start
    for _ in range(12):
        now = _window(load, now, 0.01, late=2.0 * load.period)
    assert load.busy < 0.05 and load.frame_hz == MIN_FRAME_HZ and load.overloaded
    for _ in range(30):
        now = _window(load, now, 0.01)
    assert load.frame_hz == FRAME_HZ and load.notice() is None


def test_a_late_physics_worker_thins_the_frames_though_this_process_is_idle():
    """Physics first: snapshots saying their worker runs its quanta late (it does not get the CPU) stretch
    the frame period, with this process idle and on time, past MIN_FRAME_HZ down to STARVED_FRAME_HZ;
    once the workers keep up, it shrinks back."""
    from vbic_demo.web.live.scheduler import FRAME_HZ, PHYSICS_LAG_S, STARVED_FRAME_HZ, Load

    load = Load(machine=unknown_machine)
    now = load.window_start
    for _ in range(12):
        now = _window(load, now, 0.01, lag=2.0 * PHYSICS_LAG_S)
    assert load.busy < 0.05 and load.frame_hz == STARVED_FRAME_HZ and load.overloaded
    for _ in range(30):
        now = _window(load, now, 0.01, lag=0.5 * PHYSICS_LAG_S)  # on time again
    assert load.frame_hz == FRAME_HZ and load.notice() is None


def _windows(load, count: int, lag: float) -> None:
    """``count`` load windows of an idle, on-time process whose snapshots carry worker lag ``lag``."""
    now = load.window_start
    for _ in range(count):
        now = _window(load, now, 0.01, lag=lag)


def test_workers_nearly_late_hold_the_frames_where_they_are():
    """A full machine's worker lag grows with the frame rate: a worker nearly late (past LAG_HOLD of
    PHYSICS_LAG_S) holds the frame period, neither thinning it nor letting it shrink back into the
    stall (which made the frames saw between 8 and 21 per second at 30 tabs); well on time, it shrinks."""
    from vbic_demo.web.live.scheduler import FRAME_HZ, LAG_HOLD, PHYSICS_LAG_S, Load

    load = Load(machine=unknown_machine)
    _windows(load, 4, 2.0 * PHYSICS_LAG_S)
    thinned = load.period
    assert load.frame_hz < 0.5 * FRAME_HZ
    _windows(load, 20, 0.5 * (1.0 + LAG_HOLD) * PHYSICS_LAG_S)  # between the band's edges
    assert load.period == thinned
    _windows(load, 30, 0.5 * LAG_HOLD * PHYSICS_LAG_S)
    assert load.frame_hz == FRAME_HZ


def test_a_slightly_late_worker_thins_the_frames_less_than_a_badly_late_one():
    """Thinning follows how late the workers run: a worker just past PHYSICS_LAG_S stretches the period
    by less per window than one far past it, and both stretch it."""
    from vbic_demo.web.live.scheduler import PHYSICS_LAG_S, Load

    slightly, badly = Load(machine=unknown_machine), Load(machine=unknown_machine)
    start = slightly.period
    _windows(slightly, 1, 1.2 * PHYSICS_LAG_S)
    _windows(badly, 1, 4.0 * PHYSICS_LAG_S)
    assert start < slightly.period < badly.period


def test_a_tabs_other_refreshes_thin_with_its_frames():
    """Plots, status and trails refresh at their own rate while the frames keep up; thinned, at it or
    once per so many frames, the slower: plots every 8 frames are 2.5 Hz at 20 frames/s, 0.5 Hz at 4."""
    from vbic_demo.web.live.scheduler import FRAME_HZ, Load

    load = Load(machine=unknown_machine)
    load.period = 1.0 / FRAME_HZ
    assert load.every(0.2, 8.0) == 0.2
    load.period = 1.0 / 20.0
    assert load.thinning and load.every(0.2, 8.0) == 0.4
    load.period = 1.0 / 4.0
    assert load.every(0.2, 8.0) == 2.0
