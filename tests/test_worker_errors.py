"""A bug in one session's physics pauses that session and tells its tab why; it never leaves the tab
with a silent, stopped run, nor stops the worker's other sessions.

The tab learns of an error from a snapshot whose ``error_count`` grew (the session then notifies
"Simulation paused: internal error: …"), so each case checks the snapshot the worker answers with."""

from __future__ import annotations

import collections

from vbic_demo.run.factory import build_simulation
from vbic_demo.scenario.preset import load
from vbic_demo.web.live.commands import Answers, Do, FrameRequest, Open, Place
from vbic_demo.web.live.linked_simulation import LinkedSimulation
from vbic_demo.web.live.physics_link import Link, Requests
from vbic_demo.web.live.worker import Worker

from polling import wait_until


class _Pipe:
    """The worker's end of its pipe: what the viser process sent, and what the worker answers."""

    def __init__(self) -> None:
        self.inbox: collections.deque = collections.deque()
        self.sent: list = []
        self.requests = Requests(1, self.send)

    def poll(self, timeout=None) -> bool:
        return bool(self.inbox)

    def recv(self):
        return self.inbox.popleft()

    def send(self, *message) -> None:  # (a Link's: worker, message; the worker's pipe: message)
        self.sent.append(message[-1])

    def forget(self, link) -> None:
        pass


def _worker_with(*sids: int) -> tuple[Worker, _Pipe]:
    """A worker running Fig. 4's first case for each session id, opened as a session opens it."""
    pipe, worker = _Pipe(), None
    for sid in sids:
        LinkedSimulation(build_simulation(load("fig4").cases[0]), Link(pipe, 0, sid), 1, True, 1.0)
    opens = [m for m in pipe.sent if isinstance(m, Open)]
    pipe.sent.clear()
    worker = Worker(pipe)
    pipe.inbox.extend(opens)
    worker.wait_and_handle()
    assert sorted(worker.physics) == sorted(sids)
    return worker, pipe


def _answers(pipe: _Pipe) -> dict[int, object]:
    return {sid: snap for m in pipe.sent if isinstance(m, Answers) for sid, _, snap in m.answers}


def test_a_command_that_raises_pauses_its_session_with_the_reason():
    worker, pipe = _worker_with(5)
    pipe.inbox.append(Do(5, Place((0.3, 0.2))))  # fig4's LED oscillates: a place is a bug of the sender
    pipe.inbox.append(FrameRequest(5, 1, True))
    worker.wait_and_handle()
    snap = _answers(pipe)[5]
    assert snap.error_count == 1 and not snap.playing
    assert snap.error.startswith("internal error: ValueError:") and "not dragged" in snap.error


def test_a_snapshot_that_raises_once_pauses_the_session_and_the_next_one_says_why():
    worker, pipe = _worker_with(5, 6)
    live = worker.physics[5]
    real, calls = live.snapshot, []

    def flaky(lag: float = 0.0):
        calls.append(lag)
        if len(calls) == 1:
            raise RuntimeError("a bug in the snapshot")
        return real(lag)

    live.snapshot = flaky
    pipe.inbox.extend([FrameRequest(5, 1, False), FrameRequest(6, 1, False)])
    worker.wait_and_handle()
    wait_until(lambda: worker.advance_due() or len(_answers(pipe)) == 2, timeout=10, what="both sessions answered")
    answers = _answers(pipe)
    assert answers[5].error == "internal error: RuntimeError: a bug in the snapshot"
    assert answers[5].error_count == 1 and not answers[5].playing
    assert answers[6].error is None and answers[6].playing, "the worker's other session runs on"


def test_a_session_that_cannot_give_a_snapshot_is_dropped_and_the_others_run_on():
    worker, pipe = _worker_with(5, 6)

    def broken(lag: float = 0.0):
        raise RuntimeError("always")

    worker.physics[5].snapshot = broken
    pipe.inbox.extend([FrameRequest(5, 1, False), FrameRequest(6, 1, False)])
    worker.wait_and_handle()
    wait_until(lambda: worker.advance_due() or 6 in _answers(pipe), timeout=10, what="the other session answered")
    wait_until(lambda: worker.advance_due() or 5 not in worker.physics, timeout=10, what="the broken session dropped")
    assert 6 in worker.physics and _answers(pipe)[6].error is None
