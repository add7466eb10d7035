"""Jobs a tick defers (``Scheduler.later``: the wake-up of viser's loop for a frame) run once for
several ticks, before any of those tabs' next frame, and never get lost.

Five sessions added together tick back to back once per frame period: the job their
ticks defer must run about once per round, not once per tick, and after each tick before that
tab's next tick (its frame is sent before the next one is drawn).
"""

from __future__ import annotations

import threading
import time

from vbic_demo.web.live.scheduler import Scheduler

from polling import wait_until


class Deferring:
    def __init__(self, scheduler: Scheduler, job, ticks: list, name: int, leave_after: int | None = None) -> None:
        self.scheduler, self.job, self.ticks, self.name, self.leave_after = scheduler, job, ticks, name, leave_after

    def tick(self, now: float) -> None:
        self.ticks.append((self.name, time.perf_counter()))
        self.scheduler.later(self.job)
        if self.leave_after is not None and sum(n == self.name for n, _ in self.ticks) >= self.leave_after:
            self.scheduler.remove(self)


def test_jobs_deferred_by_a_round_of_ticks_run_once_before_any_of_them_ticks_again():
    scheduler, ticks, runs = Scheduler("test-later"), [], []
    job = lambda: runs.append(time.perf_counter())  # noqa: E731
    sessions = [Deferring(scheduler, job, ticks, i) for i in range(5)]
    for s in sessions:
        scheduler.add(s)
    try:
        wait_until(lambda: len(ticks) >= 5 * 20, 30, "20 rounds of ticks")
    finally:
        for s in sessions:
            scheduler.remove(s)
    done = list(ticks)
    # about one per round of 5, not one per tick: at most a third of the ticks on a quiet machine; a loaded
    # one splits a round where a tick runs late (39 jobs for 100 ticks at load 30), never into one per tick
    assert len(runs) <= len(done) / 2, (len(runs), len(done))
    for name in range(5):  # each tick's job ran before that session's next tick
        own = [t for n, t in done if n == name]
        for tick, following in zip(own, own[1:]):
            assert any(tick <= run <= following for run in runs), (name, tick, following)


def test_a_job_from_another_thread_runs_at_once():
    scheduler, ran = Scheduler("test-later-now"), []
    scheduler.later(lambda: ran.append(threading.current_thread()))
    assert ran == [threading.current_thread()]


def test_the_last_session_s_job_runs_when_it_leaves_the_schedule():
    """A tab that closes right after its frame: the scheduler's thread ends, the frame's wake-up still runs."""
    scheduler, ticks, runs = Scheduler("test-later-last"), [], []
    session = Deferring(scheduler, lambda: runs.append(time.perf_counter()), ticks, 0, leave_after=1)
    scheduler.add(session)
    wait_until(lambda: ticks, 10, "the tick")
    wait_until(lambda: runs, 10, "the deferred job after the last session left")
    assert len(ticks) == 1 and len(runs) == 1
