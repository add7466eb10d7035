"""Nothing non-finite is ever published: a step that blows up pauses before its frame is drawn, with a
structured cause; Reset to preset recovers. Watched over viser's websocket protocol (every number received)."""

from __future__ import annotations

import asyncio
import math
import time

import numpy as np
import pytest

from vbic_demo.exceptions import DivergenceError
from vbic_demo.run import runner, simulation
from vbic_demo.run.analysis import Cause
from vbic_demo.run.factory import build_simulation
from vbic_demo.scenario import preset
from vbic_demo.web.bench_sessions import free_port
from vbic_demo.web.server import DemoServer
from vbic_demo.web.ws_client import HeadlessClient


def non_finite_in(value, path: str = "") -> list[str]:
    """Paths of every non-finite number in a decoded message (binary arrays included)."""
    if isinstance(value, float):
        return [] if math.isfinite(value) else [path]
    if isinstance(value, np.ndarray):
        return [] if value.dtype.kind not in "fc" or np.isfinite(value).all() else [path]
    if isinstance(value, dict):
        return [p for k, v in value.items() for p in non_finite_in(v, f"{path}.{k}")]
    if isinstance(value, list | tuple):
        return [p for i, v in enumerate(value) for p in non_finite_in(v, f"{path}[{i}]")]
    return []


class Watch:
    """Counts the messages a tab receives and records any non-finite number in them."""

    def __init__(self) -> None:
        self.messages, self.bad = 0, []

    def __call__(self, message: dict) -> None:
        self.messages += 1
        self.bad += [f"{message['type']} {message.get('name', '')}{p}" for p in non_finite_in(message)]


def wait_for(predicate, timeout: float = 5.0) -> bool:
    end = time.perf_counter() + timeout
    while time.perf_counter() < end:
        if predicate():
            return True
        time.sleep(0.02)
    return predicate()


@pytest.fixture
def server():
    srv = DemoServer(port=free_port(), preset="fig4")
    yield srv
    srv.close()


def test_a_step_that_turns_the_state_nan_is_never_drawn(server, monkeypatch):
    """The plant integration returns NaN (as B_o = 1e308 once did): the paused session's single step
    must not publish the links, /end_point or /virtual at NaN; it pauses naming a non-finite state."""
    real_plant_step = simulation.plant_step

    async def scenario():
        watch = Watch()
        async with HeadlessClient(server.port) as tab:
            tab.on_message.append(watch)
            await tab.read_for(0.5)
            await asyncio.to_thread(wait_for, lambda: len(server.sessions) == 1)
            session = next(iter(server.sessions.values()))
            await tab.read_for(0.5)
            await tab.set_control("Pause", True)
            await tab.read_for(0.3)
            monkeypatch.setattr(
                simulation, "plant_step", lambda robot, joints, *a, **k: type(joints)(joints.q * np.nan, joints.v)
            )
            for _ in range(3):
                await tab.set_control("Single step (1 control period)", True)
                await tab.read_for(0.2)
            paused = (session.pacing.playing, session.error)
            monkeypatch.setattr(simulation, "plant_step", real_plant_step)
            await tab.set_control("Reset to preset", True)
            await tab.read_for(0.8)
            after = (session.pacing.playing, session.error, np.isfinite(session.sim.joints.q).all())
            return watch, paused, after, list(tab.notifications)

    watch, (playing, error), after, notes = asyncio.run(scenario())
    assert watch.messages > 100 and watch.bad == []
    assert not playing and "non-finite" in error
    assert len([n for n in notes if "non-finite" in n]) == 3  # one per step that blew up, no more
    assert after == (True, None, True)


def test_a_frame_with_a_non_finite_object_is_withheld(server):
    """Whatever else turns non-finite (here the object's motion), the frame is checked before drawing."""

    class NanMotion:
        def state(self, t):
            from vbic_demo.scenario.objects import ObjectState

            return ObjectState((math.nan, 0.0), (0.0, 0.0), (0.0, 0.0))

    async def scenario():
        watch = Watch()
        async with HeadlessClient(server.port) as tab:
            tab.on_message.append(watch)
            await tab.read_for(0.5)
            await asyncio.to_thread(wait_for, lambda: len(server.sessions) == 1)
            session = next(iter(server.sessions.values()))
            await tab.read_for(0.3)
            session.sim.motion = NanMotion()
            await tab.read_for(0.8)
            return watch, session.pacing.playing, session.error, list(tab.notifications)

    watch, playing, error, notes = asyncio.run(scenario())
    assert watch.bad == []
    assert error is not None and "object is not finite" in error and not playing
    assert len([n for n in notes if "object is not finite" in n]) == 1  # said once, not every frame
    assert len(notes) == len(set(notes)) <= 2  # (the physics, fed the NaN object, pauses too: "non-finite")
    assert all("non-finite" in n for n in notes if "object is not finite" not in n)


def test_divergence_cause_is_structured_from_eq_14():
    """B_o = −200 N s/m with B_e = 20 N s/m: the total B_e + B_o = −180 N s/m on both axes (eq. 14)."""
    with pytest.raises(DivergenceError) as info:
        runner.run_case(preset.load("fig4", {"virtual.B": [-200.0, -200.0], "virtual.K": [50.0, 50.0]}).cases[0])
    cause = info.value.cause
    assert cause.cause is Cause.UNSTABLE and cause.axis == "x"
    assert cause.value == pytest.approx(20.0 - 200.0)
    assert "B_e + B_o" in str(info.value)


def test_a_run_that_turns_non_finite_says_so_not_a_stale_eq_14_reason(monkeypatch):
    sim = build_simulation(preset.load("fig4").cases[0])
    sample = sim.step()
    sim.joints = type(sim.joints)(sim.joints.q, sim.joints.v * np.inf)
    with pytest.raises(DivergenceError) as info:
        sim.check_finite(sample)
    assert info.value.cause.cause is Cause.NON_FINITE
    assert np.isfinite(sim.joints.v).all()  # reset to rest
