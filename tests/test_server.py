"""The web app at server level: headless tabs over viser's websocket protocol, no browser."""

from __future__ import annotations

import asyncio
import math
import time

import numpy as np
import pytest

from vbic_demo.bench.ws_client import HeadlessClient
from vbic_demo.exceptions import UsageError
from vbic_demo.web.panel.events import PlayPressed
from vbic_demo.web.server.server import check_port

from polling import until
from tabs import close, only_session, open_tab, read_until


@pytest.fixture
def server(serve):
    return serve("fig4")


def test_tab_gets_its_own_session_and_closing_frees_it(server):
    async def scenario():
        first, second = await open_tab(server), await open_tab(server)
        assert await until(lambda: len(server.sessions) == 2)
        sessions = list(server.sessions.values())
        assert sessions[0] is not sessions[1] and sessions[0].sim is not sessions[1].sim
        assert all(s.alive for s in sessions)
        await close(first)
        assert await until(lambda: len(server.sessions) == 1)
        (kept,) = server.sessions.values()
        (closed,) = [s for s in sessions if s is not kept]
        assert await until(lambda: not closed.alive) and kept.alive
        await close(second)
        assert await until(lambda: len(server.sessions) == 0)

    asyncio.run(scenario())


def test_shared_mode_serves_one_simulation_to_every_tab(serve):
    srv = serve("fig4", shared=True)

    async def scenario():
        tabs = [await open_tab(srv), await open_tab(srv)]
        assert all("K_n (N m/rad)" in tab.controls for tab in tabs)  # each tab is shown the one panel
        assert len(srv.sessions) == 1
        begun = time.perf_counter()
        # Fig. 4's LED moves: each tab keeps getting frames that move it (however slowly a loaded machine
        # sends them; the bound only ends a hang)
        moved = lambda tab: lambda: tab.positions.get("/led", (None, 0.0))[1] > begun  # noqa: E731
        assert all(await asyncio.gather(*(read_until(tab, moved(tab), 120.0) for tab in tabs))), [
            tab.positions.get("/led") for tab in tabs
        ]
        for tab in tabs:
            await close(tab)
        assert len(srv.sessions) == 1  # the lecture's simulation outlives any one tab

    asyncio.run(scenario())


def test_busy_port_is_a_one_line_error(server):
    with pytest.raises(UsageError, match=f"port {server.port} on 127.0.0.1 is busy"):
        check_port("127.0.0.1", server.port)


def test_slider_changes_the_controller_and_the_led_pushes_the_end_point_by_eq_14(server):
    """K_o = 100 N/m, K_e = 100 N/m, object held d = 0.15 m from X_d along x, r = 0.3 m:
    static balance K_e dX = K_o (d − dX − r)  →  dX = K_o (d − r) / (K_e + K_o) = −0.075 m."""

    async def scenario():
        tab = await open_tab(server)
        session = await only_session(server)
        await tab.set_control("K_o (N/m)", 100.0)
        assert await until(
            lambda: session.sim.params.virtual.K[0, 0] == 100.0 and session.sim.params.ko_rot[0] == 100.0
        )
        x_d = np.array(session.sim.x_desired_world)
        await tab.set_control("Speed (x real time)", 2.0)  # the balance is reached in simulated time
        await tab.drag("/led_gizmo", x_d[0] + 0.15, x_d[1])

        def held():  # the newest sample, once it has the LED where it was dragged
            s = session.last_sample
            return s if s is not None and np.allclose(s.x_obj_world, (x_d[0] + 0.15, x_d[1]), atol=1e-4) else None

        if not await read_until(tab, held, 20.0):
            s, dragged = session.last_sample, getattr(session, "dragged", None)
            pytest.fail(
                f"the LED never reached the dragged position: playing {session.pacing.playing}, mode "
                f"{session.motion_mode}, target {getattr(dragged, 'target', None)}, LED "
                f"{None if s is None else s.x_obj_world}, error {session.error}, notes {tab.notifications}"
            )
        t_held = held().t
        assert await read_until(tab, lambda: (s := held()) is not None and s.t >= t_held + 2.5, 30.0)  # 2.5 s of it
        sample = session.last_sample  # read what the loop published (its Pinocchio data is its own)
        x, led = np.array(sample.x_ee_world), np.array(sample.x_obj_world)
        await close(tab)
        return x - x_d, led - x_d

    dx, led = asyncio.run(scenario())
    np.testing.assert_allclose(led, [0.15, 0.0], atol=1e-4)
    expected = 100.0 * (0.15 - 0.3) / (100.0 + 100.0)
    assert dx[0] == pytest.approx(expected, abs=2e-3)
    assert abs(dx[1]) < 2e-3


def test_unusable_slider_combination_is_refused_and_the_loop_lives(server):
    """M_o = −1 kg with M_e = 1 kg makes M_e + M_o singular: refused, previous M_o kept."""

    async def scenario():
        tab = await open_tab(server)
        session = await only_session(server)
        before = session.sim.params.virtual.M[0, 0]
        await tab.set_control("M_o (kg)", -1.0)
        # the refusal is shown (once the loop has the value: however long a loaded machine takes)
        assert await read_until(tab, lambda: any("not applied" in str(n) for n in tab.notifications)), tab.notifications
        assert session.sim.params.virtual.M[0, 0] == before
        assert session.alive
        await close(tab)

    asyncio.run(scenario())


def test_diverging_parameters_pause_the_session_and_name_the_cause(server):
    """B_o = −200 N s/m with B_e = 20: B_e + B_o = −180 < 0 inside the sphere → unstable (eq. 14)."""

    async def scenario():
        tab = await open_tab(server)
        session = await only_session(server)
        await tab.set_control("B_o (N s/m)", -200.0)
        x_d = session.sim.x_desired_world
        await tab.drag("/led_gizmo", x_d[0] + 0.15, x_d[1])
        assert await until(lambda: session.error is not None, timeout=10.0)
        assert not session.pacing.playing
        q = np.array(session.sim.joints.q)
        await close(tab)
        return session.error, q

    error, q = asyncio.run(scenario())
    assert "B_e + B_o" in error
    assert np.all(np.isfinite(q))


def test_random_slider_combinations_never_publish_nan_nor_stop_the_loop(server):
    """Any slider combination (within the sliders' ranges) is either applied, refused, or pauses
    a diverging run; the loop keeps serving and every published sample is finite."""
    from vbic_demo.web.panel.controls import PAIRED

    rng = np.random.default_rng(7)

    async def scenario():
        tab = await open_tab(server)
        session = await only_session(server)
        g = session.gui
        seen, unanswered = [], 0
        x_d = session.sim.x_desired_world
        await tab.drag("/led_gizmo", x_d[0] + 0.1, x_d[1] + 0.05)
        for _ in range(30):
            for s in PAIRED:
                g.pairs[s.key][0].value = float(rng.uniform(s.lo, s.hi))
            g.r.value = float(rng.uniform(0.02, 0.8))
            g.phi_deg.value = float(rng.uniform(-180, 180))
            g.adaptive.value = bool(rng.integers(2))
            if not session.pacing.playing:
                session.post(PlayPressed())
            # the loop publishes a sample for these values, or pauses a diverging run (however long a
            # loaded machine takes: the bound only ends a hang)
            last = session.last_sample
            answered = lambda last=last: session.last_sample is not last or not session.pacing.playing  # noqa: E731
            unanswered += not await read_until(tab, answered)
            if session.last_sample is not None and session.last_sample is not last:
                seen.append(session.last_sample)
        alive = session.alive
        await close(tab)
        return seen, alive, unanswered

    seen, alive, unanswered = asyncio.run(scenario())
    assert alive and not unanswered, f"{unanswered} of 30 combinations got neither a sample nor a pause"
    # (a combination that diverges pauses before its next sample: 21 of 30 did so in a run at load 12)
    assert len(seen) >= 5, f"only {len(seen)} of 30 combinations ran"
    for s in seen:
        values = [*s.x_ee_world, *s.x_obj_world, *s.x_ideal_world, *s.f_virtual, *s.mo_diag, *s.bo_diag, *s.ko_diag]
        assert all(math.isfinite(v) for v in values) and np.all(np.isfinite(s.q))


FIG9_SLIDERS = {"me": 25.0, "be": 200.0, "ke": 400.0, "mo": 4.0, "bo": 20.0, "ko": 400.0}


def test_choosing_a_preset_loads_its_robot_and_writes_the_sliders(server):
    """Fig. 9 (docs/design.md §3): kobelco3 at 2.6 ms, M_e 25 kg, B_e 200 N s/m, K_e 400 N/m, M_o 4, K_o 400, r 0.3."""

    async def scenario():
        tab = await open_tab(server)
        session = await only_session(server)
        title = next(t for n, t in zip(server.names, server.titles) if n == "fig9")
        await tab.set_control("Preset", title)
        assert await until(lambda: session.robot.name == "kobelco3", timeout=5.0)
        g = session.gui
        sliders = lambda: {key: g.pairs[key][0].value for key in ("me", "be", "ke", "mo", "bo", "ko")}  # noqa: E731
        await read_until(tab, lambda: sliders() == FIG9_SLIDERS, 10.0)  # the loop writes them after the load
        shown = sliders()
        state = (session.sim.dt, g.r.value, shown, session.alive)
        await close(tab)
        return state

    dt, r, shown, alive = asyncio.run(scenario())
    assert alive and dt == pytest.approx(0.0026) and r == pytest.approx(0.3)
    assert shown == FIG9_SLIDERS


def test_the_frame_answering_an_input_is_flushed_and_no_other(server):
    """viser sends a tab's queued messages in windows, waiting up to 1/60 s after its last send: the frame that
    shows an input's effect is sent at once (the session flushes its view), the frames in between wait."""
    import dataclasses

    async def scenario():
        tab = await open_tab(server)
        session = await only_session(server)
        flushes = []
        session.view = dataclasses.replace(session.view, flush=lambda: flushes.append(session.sim.t))
        frames = tab.frames
        await read_until(tab, lambda: tab.frames >= frames + 30)  # 30 frames, no input
        idle = len(flushes)
        await tab.set_control("K_o (N/m)", 60.0)
        assert await until(lambda: session.sim.params.virtual.K[0, 0] == 60.0)
        await until(lambda: len(flushes) > idle)  # the answer's flush (however late a loaded machine sends it)
        frames = tab.frames
        await read_until(tab, lambda: tab.frames >= frames + 30)  # and 30 frames after it, none flushed
        await close(tab)
        return idle, len(flushes) - idle

    idle, after_input = asyncio.run(scenario())
    assert idle == 0
    assert after_input == 1


def test_an_exception_in_a_tick_pauses_the_session_and_says_so(server):
    """A bug in a tick must not take the scheduler down: the tab's session pauses, naming the error."""

    async def scenario():
        tab = await open_tab(server)
        session = await only_session(server)

        def broken(*_):
            raise RuntimeError("something else")

        session.publish = broken
        assert await until(lambda: not session.pacing.playing)
        await close(tab)
        return session.error

    assert asyncio.run(scenario()) == "internal error: RuntimeError: something else"


def test_a_stalled_physics_worker_says_so_and_catches_up_with_the_wall_clock(server):
    """A worker that does not get the CPU (here: stopped for 0.4 s, as a full machine can) runs its
    quanta late, and its snapshots carry that lag (worker.Lateness) past the scheduler's PHYSICS_LAG_S,
    the signal that thins every tab's frames; running again, the lag decays back under it, and the
    simulation has caught up: wall time − simulated time is what it was before (a stall shorter than
    pacing.MAX_CATCH_UP drops no time)."""
    import os
    import signal
    import time

    from vbic_demo.web.live.physics_link import pool
    from vbic_demo.web.live.scheduler import PHYSICS_LAG_S

    STALL_S = 0.4  # noqa: N806

    async def offset(session) -> float:
        """wall − t of the freshest snapshots over 1.5 s (the least delayed one's: a loaded machine
        delays some snapshots by tens of ms, rarely all of them)."""
        seen = []
        end = time.perf_counter() + 1.5
        while time.perf_counter() < end:
            seen.append(time.perf_counter() - session.snapshot.t)
            await asyncio.sleep(0.005)
        return min(seen)

    async def scenario():
        tab = await open_tab(server)
        session = await only_session(server)
        settled = lambda: session.snapshot is not None and session.snapshot.lag < PHYSICS_LAG_S  # noqa: E731
        assert await until(settled, 15.0), "the worker never ran on time"
        before = await offset(session)
        pid = pool().pids()[session.link.worker]
        os.kill(pid, signal.SIGSTOP)
        try:
            time.sleep(STALL_S)
        finally:
            os.kill(pid, signal.SIGCONT)
        seen = []
        assert await until(lambda: seen.append(session.snapshot.lag) or max(seen) > PHYSICS_LAG_S, 5.0), seen[-5:]
        assert await until(settled, 10.0), "the worker's lag did not decay"
        after = await offset(session)
        await close(tab)
        return max(seen), after - before

    lag, dropped = asyncio.run(scenario())
    assert lag > 0.1  # a 0.4 s stall, averaged over LAG_TAU = 0.1 s
    # (time dropped would be the whole stall, 0.4 s. The offsets' own noise: on a quiet machine a few ms; on a
    # loaded one, whose frames the load thins, the second offset came out 0.11-0.12 s larger, after a 0.2 s
    # stall as after a 0.4 s one: not the stall's time.)
    assert abs(dropped) < 0.5 * STALL_S, f"{dropped:.3f} s of simulated time lost over a {STALL_S} s stall"


def test_the_page_renders_no_shadow_maps(server):
    """The default lights cast no shadow: the arm casts none, and the faint ones of the LED and the spheres
    cost every page's frame its cascaded shadow renders (in software WebGL, more than the frame itself)."""

    async def scenario():
        tab = HeadlessClient(server.port)
        lights: list[dict] = []
        tab.on_message.append(lambda m: lights.append(m) if m["type"] == "EnableLightsMessage" else None)
        async with tab:
            await read_until(tab, lambda: lights)
        return lights

    lights = asyncio.run(scenario())
    assert lights, "the page was never told how to light the scene"
    assert lights[-1]["enabled"] and not lights[-1]["cast_shadow"]
