"""A physics worker's own clock: which sessions one wake-up advances, how late it says it runs, and the
real-time factor its tab shows."""

from __future__ import annotations

import heapq
import math
import time

from vbic_demo.web.live.commands import Close, Do, Drag, FrameRequest, FrameRequests, Open, Place, Speed
from vbic_demo.web.live.worker import LAG_TAU, POLL_EVERY, QUANTUM, SLACK, Lateness, Worker, due


def test_a_wake_up_advances_every_session_due_within_the_slack_and_no_later_one():
    """Sessions whose quanta end within SLACK of each other are advanced on one wake-up (15 of them
    woke the worker 15 times per QUANTUM: on a VM a sleep and a wake-up cost more than 10 steps)."""
    now = 100.0
    offsets = [-0.002, 0.0, 0.3 * SLACK, 0.9 * SLACK, 1.1 * SLACK, QUANTUM]
    heap: list = []
    for order, offset in enumerate(offsets):
        heapq.heappush(heap, (now + offset, order, order, now + offset))
    taken = due(heap, now)
    assert [sid for sid, _ in taken] == [0, 1, 2, 3]
    assert [expected for _, expected in taken] == [now + o for o in offsets[:4]]
    assert [entry[2] for entry in sorted(heap)] == [4, 5]
    assert due([], now) == []


def test_lateness_is_a_time_weighted_average_with_time_constant_lag_tau():
    """Late by L on every advance for many time constants: the average is L; then on time for one
    LAG_TAU of wall time in small steps: e^-1 of it is left, however many advances that took."""
    lateness, t = Lateness(start=0.0), 0.0
    for _ in range(2000):
        t += 0.005
        lateness.add(0.04, t)
    assert math.isclose(lateness.value, 0.04, rel_tol=1e-9)
    for _ in range(100):
        t += LAG_TAU / 100
        lateness.add(0.0, t)
    assert math.isclose(lateness.value, 0.04 * math.exp(-1.0), rel_tol=1e-9)


class _Pipe:
    """The worker's end of its pipe, recording what it sends; ``arriving`` are (time, message) that
    it receives from that time on (the viser process writing while the worker is busy)."""

    def __init__(self) -> None:
        self.sent: list = []
        self.arriving: list = []

    def send(self, message) -> None:
        self.sent.append(message)

    def poll(self, timeout=0.0) -> bool:
        return bool(self.arriving) and self.arriving[0][0] <= time.perf_counter()

    def recv(self):
        return self.arriving.pop(0)[1]


def _open(worker, sessions: int) -> None:
    from vbic_demo.run.factory import build_simulation
    from vbic_demo.scenario.preset import load

    cases = load("fig4").cases
    for sid in range(1, sessions + 1):
        state = {k: v for k, v in vars(build_simulation(cases[sid % len(cases)])).items() if k != "robot"}
        worker.dispatch(Open(sid, "planar4", state, 0, True, 1.0))


def test_frame_requests_wait_for_their_quantum_and_go_in_one_answer_but_a_fresh_one_at_once():
    """Three tabs' frame requests are answered together when their sessions' quanta come up (one
    message, not three pipe writes and three wake-ups); a fresh request (the frame showing an input)
    is answered at once and shows the command sent before it."""
    pipe = _Pipe()
    worker = Worker(pipe)
    _open(worker, 3)
    for sid in (1, 2, 3):
        worker.dispatch(FrameRequest(sid, 1, False))
    assert pipe.sent == []
    time.sleep(QUANTUM + SLACK)
    worker.advance_due()
    assert len(pipe.sent) == 1 and pipe.sent[0].answers
    assert sorted((sid, n) for sid, n, _ in pipe.sent[0].answers) == [(1, 1), (2, 1), (3, 1)]
    assert all(snap.t > 0.0 for _, _, snap in pipe.sent[0].answers)  # advanced to the moment it answered

    worker.dispatch(Do(2, Speed(0.5)))
    worker.dispatch(FrameRequest(2, 2, True))
    assert len(pipe.sent) == 2
    ((sid, n, snap),) = pipe.sent[1].answers
    assert (sid, n, snap.speed) == (2, 2, 0.5)
    time.sleep(QUANTUM + SLACK)
    worker.advance_due()
    assert len(pipe.sent) == 2, "a fresh answer leaves no request waiting"


def test_several_sessions_requests_in_one_message_are_answered_as_each_alone_would_be():
    """A FrameRequests message (the viser process's requests that are not fresh, one write for several
    sessions) files each request as a FrameRequest would: answered together at the quanta, with
    the numbers asked; a closed session's request is dropped."""
    pipe = _Pipe()
    worker = Worker(pipe)
    _open(worker, 3)
    worker.dispatch(Close(3))
    worker.dispatch(FrameRequests(((1, 4), (2, 7), (3, 1))))
    assert pipe.sent == []
    time.sleep(QUANTUM + SLACK)
    worker.advance_due()
    assert len(pipe.sent) == 1 and sorted((sid, n) for sid, n, _ in pipe.sent[0].answers) == [(1, 4), (2, 7)]


def test_an_input_arriving_during_a_long_wake_up_is_answered_before_the_wake_up_ends():
    """30 sessions owing 60 steps each take a wake-up well over 10 ms. A command and its fresh
    request that arrive as it begins are handled between two sessions (after POLL_EVERY), not after
    all 30: the answer goes out first, showing the command, and the batch of the other requests after
    it; every session is advanced by the time it owed."""
    pipe = _Pipe()
    worker = Worker(pipe)
    _open(worker, 30)
    for sid in (1, 2, 30):
        worker.dispatch(FrameRequest(sid, 1, False))
    time.sleep(0.06)
    began = time.perf_counter()
    pipe.arriving = [(began, Do(30, Speed(0.5))), (began, FrameRequest(30, 2, True))]
    worker.advance_due()
    took = time.perf_counter() - began
    assert took > 3 * POLL_EVERY, f"the wake-up took {1e3 * took:.1f} ms: too short to tell"
    assert not pipe.arriving and len(pipe.sent) == 2
    ((sid, n, early),) = pipe.sent[0].answers
    assert (sid, n, early.speed) == (30, 2, 0.5)
    batch = {sid: (n, snap) for sid, n, snap in pipe.sent[1].answers}
    assert sorted(batch) == [1, 2] and batch[1][0] == batch[2][0] == 1
    steps = {sid: live.sim.steps for sid, live in worker.physics.items()}
    assert all(steps[sid] >= 55 for sid in range(1, 30)) and steps[30] >= 27, steps  # (60 ms owed since
    # the sleep alone; session 30 at half speed from its command on)


def test_a_session_reopened_for_another_preset_keeps_one_place_in_the_schedule():
    """Each preset switch re-opens the session on its worker: it is still advanced once per quantum
    (an entry per opening had it advanced k + 1 times per quantum after k switches)."""
    from vbic_demo.run.factory import build_simulation
    from vbic_demo.scenario.preset import load

    worker = Worker(_Pipe())
    for case in load("fig4").cases * 3:
        state = {k: v for k, v in vars(build_simulation(case)).items() if k != "robot"}
        worker.dispatch(Open(7, "planar4", state, 0, True, 1.0))
    assert [entry[2] for entry in worker.heap] == [7]


def test_a_new_run_says_its_rtf_is_not_measured_yet_rather_than_zero():
    """RTF is simulated over wall time per RTF_WINDOW: a run younger than that has no reading (a
    teacher read "RTF 0.00" after each preset switch as a stall); a measured one shows its value."""
    from vbic_demo.web.live.pacing import RTF_WINDOW, Pacing
    from vbic_demo.web.panel.readout_text import status_markdown

    pacing = Pacing()
    pacing.measure(0.5 * RTF_WINDOW, 0.5 * RTF_WINDOW)
    fresh = status_markdown(1.0, True, 1.0, pacing.rtf, False, None)
    assert "RTF 0.00" not in fresh and "first reading" in fresh
    pacing.measure(0.5 * RTF_WINDOW, 0.4 * RTF_WINDOW)
    assert "RTF 0.90" in status_markdown(2.0, True, 1.0, pacing.rtf, False, None)


def test_a_session_that_fails_in_a_wake_up_is_dropped_and_the_others_are_answered(capsys):
    """An exception out of one session's advance or snapshot (a bug) ends that session only: the worker
    answers the others' requests in the same wake-up, says which one it dropped, and goes on."""
    pipe = _Pipe()
    worker = Worker(pipe)
    _open(worker, 3)

    def broken(lag=0.0):
        raise ValueError("operands could not be broadcast together")

    worker.physics[2].snapshot = broken
    worker.dispatch(FrameRequests(((1, 1), (2, 1), (3, 1))))
    time.sleep(QUANTUM + SLACK)
    worker.advance_due()
    assert sorted((sid, n) for sid, n, _ in pipe.sent[0].answers) == [(1, 1), (3, 1)]
    assert 2 not in worker.physics and "session 2 dropped: ValueError" in capsys.readouterr().err
    worker.dispatch(FrameRequests(((1, 2), (3, 2))))
    time.sleep(QUANTUM + SLACK)
    worker.advance_due()
    assert sorted((sid, n) for sid, n, _ in pipe.sent[1].answers) == [(1, 2), (3, 2)]


def test_a_drag_of_another_dimension_is_refused_and_leaves_the_object_alone():
    """A planar LED dragged to a 3-D point (a tab's drag from before a switch to the Panda) is refused
    at the physics' door; a planar point moves its target."""
    import pytest

    from vbic_demo.run.factory import build_simulation
    from vbic_demo.scenario.objects import DraggedObject
    from vbic_demo.scenario.preset import load
    from vbic_demo.web.live.live_physics import LivePhysics

    sim = build_simulation(load("fig4").cases[0])
    sim.motion = DraggedObject((0.3, 0.2))
    live = LivePhysics(sim)
    with pytest.raises(ValueError, match="3-D drag for a 2-D object"):
        live.apply(Drag((0.3, 0.1, 0.05)))
    with pytest.raises(ValueError, match="3-D place"):
        live.apply(Place((0.3, 0.1, 0.05)))
    assert tuple(sim.motion.target) == (0.3, 0.2)
    live.apply(Drag((0.4, 0.1)))
    assert tuple(sim.motion.target) == (0.4, 0.1)
