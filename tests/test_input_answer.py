"""A session's frame requests to its worker. The frame after an input shows it: the snapshot answering
the input's fresh request is the one drawn when the session says "answered" (and flushes that frame at
once), even when the answer arrives while the session is taking the snapshot before it. The other
requests of several sessions go in one message."""

from types import SimpleNamespace

from vbic_demo.web.live.commands import FrameRequest, FrameRequests
from vbic_demo.web.live.physics_link import Link, Requests
from vbic_demo.web.session.session import Session


class _Pool:
    def __init__(self) -> None:
        self.sent: list = []
        self.requests = Requests(1, self.send)

    def send(self, worker, message) -> None:
        self.sent.append(message)

    def forget(self, link) -> None:
        pass


class _AnswerJustAfterTaking(Link):
    """A link whose receiver thread delivers the answer to request 2 right after a snapshot is taken."""

    delivered = False

    def _deliver_answer(self) -> None:
        if not self.delivered:
            self.delivered = True
            self.deliver(2, "showing the input")

    def take(self, *args, **kwargs):
        snapshot = super().take(*args, **kwargs)
        self._deliver_answer()
        return snapshot

    def take_showing(self, n):
        taken = super().take_showing(n)
        self._deliver_answer()
        return taken


def _session(link) -> SimpleNamespace:
    hurried, applied = [], []
    scheduler = SimpleNamespace(hurry=lambda session, answer=False: hurried.append(answer), later=lambda job: job())
    return SimpleNamespace(
        link=link, fresh=0, scheduler=scheduler, apply_snapshot=applied.append, hurried=hurried, drawn=applied
    )


def test_an_answer_arriving_while_the_snapshot_before_it_is_taken_is_drawn_by_the_next_tick_not_skipped():
    link = _AnswerJustAfterTaking(_Pool(), 0, 1)
    assert link.request() == 1  # a regular frame request in flight
    link.deliver(1, "before the input")
    session = _session(link)
    session.fresh = link.request(fresh=True)  # the input's request: 2
    assert session.fresh == 2

    answered = Session.receive(session)
    assert session.drawn == ["before the input"]
    assert not answered  # that frame does not show the input: it is not the one flushed as its answer
    assert session.hurried == [True]  # the answer has come meanwhile: tick again at once
    assert session.fresh == 2

    answered = Session.receive(session)  # the hurried tick
    assert answered and session.drawn[-1] == "showing the input"
    assert session.fresh == 0


def test_the_answer_taken_in_the_tick_is_reported_answered_at_once():
    link = Link(_Pool(), 0, 1)
    session = _session(link)
    session.fresh = link.request(fresh=True)
    assert not Session.receive(session)  # not arrived: wait for it
    assert session.hurried == []
    link.deliver(session.fresh, "showing the input")  # the receiver thread: it hurries the session
    assert session.hurried == [True]
    assert Session.receive(session) and session.drawn == [None, "showing the input"]


def test_requests_that_are_notfresh_go_to_each_worker_in_one_message_and_afresh_one_at_once():
    """Three sessions on two workers ask for their next frames: nothing is written until the deferred
    job runs (once, however many asked), then one message per worker with each session's number; an
    input's fresh request is written at once, alone."""
    sent, deferred = [], []
    pool = SimpleNamespace(send=lambda worker, message: sent.append((worker, message)))
    pool.requests = Requests(2, pool.send)
    links = [Link(pool, worker, sid) for worker, sid in ((0, 1), (1, 2), (0, 3))]
    numbers = [link.request(later=deferred.append) for link in links]
    assert numbers == [1, 1, 1] and sent == []
    assert links[0].request(later=deferred.append) == 1  # (one in flight: not asked again)
    assert set(deferred) == {pool.requests.send_all}
    deferred[0]()
    assert sorted(sent) == [(0, FrameRequests(((1, 1), (3, 1)))), (1, FrameRequests(((2, 1),)))]
    deferred[-1]()
    assert len(sent) == 2  # nothing filed since: nothing written
    sent.clear()
    assert links[1].request(fresh=True, later=deferred.append) == 2
    assert sent == [(1, FrameRequest(2, 2, True))]
