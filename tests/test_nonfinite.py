"""Nothing non-finite is ever published: a step that blows up pauses before its frame is drawn, with a
structured cause; Reset to preset recovers. Watched over viser's websocket protocol (every number received)."""

from __future__ import annotations

import asyncio
import dataclasses
import math

import numpy as np
import pytest

from vbic_demo.bench.ws_client import HeadlessClient
from vbic_demo.exceptions import DivergenceError
from vbic_demo.run import runner
from vbic_demo.run.analysis import Cause
from vbic_demo.run.factory import build_simulation
from vbic_demo.scenario import preset

from polling import wait_for
from tabs import read_until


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


@pytest.fixture
def server(serve):
    return serve("fig4")


def test_a_nan_past_the_boundary_is_never_published_and_reset_recovers(server):
    """A NaN object position injected behind the boundary (as a bug would), then Pause and single steps
    (B_o = 1e308 so once sent NaN links, /end_point, /virtual): the worker stops the run before its state
    leaves it, the session's frame check withholds the NaN LED, the tab is told once; Reset recovers."""

    async def scenario():
        watch = Watch()
        async with HeadlessClient(server.port) as tab:
            tab.on_message.append(watch)
            while not {"Reset to preset", "Single step (1 control period)", "Motion"} <= set(tab.controls):
                await tab.read_for(0.1)
            await asyncio.to_thread(wait_for, lambda: len(server.sessions) == 1)
            session = next(iter(server.sessions.values()))
            await tab.set_control("Motion", "drag")  # (fig4 opens oscillating: the LED must be the dragged one)
            await asyncio.to_thread(wait_for, lambda: session.motion_mode == "drag")
            await tab.set_control("Pause", True)
            await tab.read_for(0.3)
            session.sim.drag((math.nan, 0.0))
            for _ in range(3):
                await tab.set_control("Single step (1 control period)", True)
                await tab.read_for(0.3)
            await read_until(tab, lambda: session.error is not None, 10.0)  # the stop, however loaded the machine
            await tab.read_for(0.5)
            paused = (session.pacing.playing, session.error)
            await tab.set_control("Reset to preset", True)
            await asyncio.to_thread(wait_for, lambda: session.error is None and session.pacing.playing)
            await tab.read_for(0.5)
            after = (session.pacing.playing, session.error, np.isfinite(session.sim.joints.q).all())
            return watch, paused, after, list(tab.notifications)

    watch, (playing, error), after, notes = asyncio.run(scenario())
    assert watch.messages > 100 and watch.bad == [], watch.bad[:5]
    assert not playing and error is not None and "finite" in error
    assert 1 <= len([n for n in notes if "finite" in n]) <= 4, notes  # once per stopped step at most, not per frame
    assert after == (True, None, True)


def test_the_frame_check_names_what_is_not_finite():
    from vbic_demo.physics.robot import LinkPose
    from vbic_demo.web.scene.scene import SceneFrame
    from vbic_demo.web.session.guard import frame_problem

    link = LinkPose("link1", np.zeros(3), 0.0)
    good = SceneFrame(
        [link], (0.5, 0.0), (0.6, 0.0), (0.5, 0.0), (0.0, 0.0), False, 0.3, np.zeros((2, 2)), np.zeros((2, 2)), True
    )
    assert frame_problem(good) is None
    assert "object is not finite" in frame_problem(dataclasses.replace(good, x_obj=(math.nan, 0.0)))
    assert "measured object" in frame_problem(dataclasses.replace(good, x_obj_seen=(0.0, math.inf)))
    bad_link = LinkPose("link1", np.array([0.0, math.inf, 0.0]), 0.0)
    assert "link link1" in frame_problem(dataclasses.replace(good, bodies=[bad_link]))
    assert "trail" in frame_problem(dataclasses.replace(good, trail_ee=np.full((2, 2), math.nan)))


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
