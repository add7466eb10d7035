"""The worker link is typed: a session changes its worker's simulation only by the commands of
``live/commands.py``, and anything else (an unknown attribute, a command or message of another type) is
an error where it is made, not a silent write nor a line on the worker's stderr."""

from __future__ import annotations

import dataclasses
import pickle

import pytest

from vbic_demo.run.factory import build_simulation
from vbic_demo.scenario.objects import DraggedObject
from vbic_demo.scenario.preset import load
from vbic_demo.web.live.commands import (
    Do,
    FrameRequest,
    Open,
    Place,
    Play,
    Reset,
    SetParams,
    Speed,
    Step,
)
from vbic_demo.web.live.linked_simulation import LinkedSimulation
from vbic_demo.web.live.live_physics import LivePhysics
from vbic_demo.web.live.physics_link import Link, Requests
from vbic_demo.web.live.worker import Worker


class _Pool:
    """A WorkerPool's side that a Link uses, recording what it would write to the worker."""

    def __init__(self) -> None:
        self.sent: list = []
        self.requests = Requests(1, self.send)

    def send(self, *message) -> None:  # (a Link's: worker, message; a Worker's pipe: message)
        self.sent.append(message[-1])

    def forget(self, link) -> None:
        pass


def _linked() -> tuple[LinkedSimulation, _Pool]:
    pool = _Pool()
    return LinkedSimulation(build_simulation(load("fig4").cases[0]), Link(pool, 0, 5), 1, True, 1.0), pool


def test_a_linked_simulation_has_only_the_names_it_declares():
    sim, pool = _linked()
    assert isinstance(pool.sent[0], Open) and pool.sent[0].sid == 5 and pool.sent[0].robot == "planar4"
    with pytest.raises(AttributeError):
        sim.sensr = None  # (a typo: it was once written to the session's copy and sent to the worker)
    with pytest.raises(AttributeError):
        _ = sim.ideal  # the worker's, not mirrored: read it from a snapshot
    with pytest.raises(AttributeError):
        sim.t = 3.0  # time is the worker's (mirrored from its snapshots)
    assert len(pool.sent) == 1, "nothing went to the worker"


def test_what_the_session_sets_goes_to_the_worker_as_a_typed_command_in_order():
    sim, pool = _linked()
    params = dataclasses.replace(sim.params)
    sim.params = params
    sim.pace(Speed(0.5))
    sim.reset()
    assert pool.sent[1:] == [Do(5, SetParams(params)), Do(5, Speed(0.5)), Do(5, Reset(2))]
    assert sim.params is params and sim.epoch == 2
    with pytest.raises(TypeError, match="not a pacing command"):
        sim.pace(Reset(3))  # (a reset is ``reset()``: it renumbers the snapshots here too)


def test_the_physics_applies_the_commands_and_refuses_anything_else():
    """Step(n) pauses and runs n control periods: t = n·dt; Reset(e) is t = 0 in epoch e; a command of any
    other type, or a drag of an object that is not dragged, is an error naming it."""
    sim = build_simulation(load("fig4").cases[0])
    live = LivePhysics(sim)
    live.apply(Step(40))
    assert (sim.steps, live.pacing.playing) == (40, False)
    assert sim.t == pytest.approx(40 * sim.dt, rel=1e-12)
    live.apply(Reset(4))
    assert (sim.steps, sim.t, live.epoch) == (0, 0.0, 4)
    live.apply(Play(True))
    assert live.pacing.playing
    with pytest.raises(TypeError, match=r"not a physics command: \('speed', 0.5\)"):
        live.apply(("speed", 0.5))
    with pytest.raises(ValueError, match="place of an object that is not dragged"):
        live.apply(Place((0.3, 0.2)))
    sim.motion = DraggedObject((0.3, 0.2))
    live.apply(Place((0.35, 0.1)))
    assert tuple(sim.motion.state(sim.t).position) == (0.35, 0.1)


def test_a_worker_refuses_a_message_that_is_not_one_of_its_own():
    pool = _Pool()  # (its ``send`` records what the worker would answer)
    worker = Worker(pool)
    with pytest.raises(TypeError, match="not a message to a physics worker"):
        worker.dispatch(("frame", 1, 1, True))  # the old tuple protocol
    worker.dispatch(FrameRequest(1, 1, True))  # a session it does not have: nothing to answer
    assert pool.sent == []


def test_the_messages_are_frozen_and_cross_a_pipe_unchanged():
    message = Do(3, Place((0.3, 0.2)))
    with pytest.raises(dataclasses.FrozenInstanceError):
        message.sid = 4
    assert pickle.loads(pickle.dumps(message, pickle.HIGHEST_PROTOCOL)) == message
