"""The class-sized server: one scheduler for every tab, Reproduce figure in a process pool."""

from __future__ import annotations

import asyncio
import math
import os

import numpy as np
import pytest

from vbic_demo.bench.sessions import free_port
from vbic_demo.bench.ws_client import HeadlessClient
from vbic_demo.web.live.figure_pool import POOL

from machines import unknown_machine
from polling import wait_for
from tabs import read_until


@pytest.fixture
def server(serve):
    return serve("fig9")


def test_reproduce_runs_in_the_pool_process_and_gives_eq_14s_static_displacement(server):
    """Fig. 9 (docs/design.md §3): object 0.2 m along y, r = 0.3 m, K_e = K_o = 400 N/m; every B_o case settles at
    dX = K_o (d − r) / (K_e + K_o) = −0.05 m (eq. 14). The run happens in another process."""

    async def scenario():
        async with HeadlessClient(server.port) as tab:
            assert await read_until(tab, lambda: server.sessions), "no session for the tab"
            session = next(iter(server.sessions.values()))
            await tab.set_control("Reproduce figure", True)
            # (the pool runs at a lower priority: slow on a loaded machine; the bound only ends a hang)
            await read_until(tab, lambda: session.figure is not None, 240.0)
            return session.figure, session.alive

    figure, alive = asyncio.run(scenario())
    assert figure is not None and alive
    assert POOL.pids() and os.getpid() not in POOL.pids()
    panel = figure.panels[0]  # (a) dy(t), mm
    cases = [line for line in panel.lines if line.role == "case"]
    assert panel.kind == "time" and panel.y_label.startswith("dy") and len(cases) == 3
    for line in cases:
        assert line.y[-1] == pytest.approx(1e3 * 400.0 * (0.2 - 0.3) / (400.0 + 400.0), abs=1.0)
        assert np.all(np.isfinite(line.y))


def test_the_physics_workers_end_with_their_server():
    """A server killed (SIGTERM, no clean-up of its own) leaves none of its worker processes behind."""
    import subprocess
    import sys
    import urllib.request

    port = free_port()
    server = subprocess.Popen(
        [sys.executable, "-m", "vbic_demo", "--port", str(port)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    try:
        assert wait_for(lambda: _serves(urllib.request, port), timeout=90.0), "the server did not start"
        workers = subprocess.run(["pgrep", "-P", str(server.pid)], capture_output=True, text=True).stdout.split()
        assert workers, "no physics worker process"
    finally:
        server.terminate()
        server.wait(10)
    assert wait_for(lambda: not [w for w in workers if _running(int(w))], timeout=5.0), f"workers {workers} outlived it"


def _serves(request, port: int) -> bool:
    try:
        with request.urlopen(f"http://127.0.0.1:{port}/", timeout=1) as response:
            return response.status == 200
    except OSError:
        return False


def _running(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as stat:
            return stat.read().split()[2] != "Z"
    except FileNotFoundError:
        return False


def test_a_cancelled_figure_stops_in_the_pool_instead_of_running_to_the_end():
    """A closed tab cancels its Reproduce: a running figure stops at its next progress report,
    so the pool process is free for the next tab's figure; it never returns a result."""
    from vbic_demo.scenario import preset
    from vbic_demo.web.live.figure_pool import FigureCancelled

    long_run = preset.load("fig4", {"duration": 600.0})  # 3 cases x 600 s: minutes of CPU if not stopped
    token, future = POOL.submit(long_run)
    assert wait_for(lambda: POOL.progress(token) > 0.0 or future.done(), 120.0), "the figure never started"
    POOL.cancel(token, future)
    assert isinstance(future.exception(timeout=120.0), FigureCancelled)
    token, short = POOL.submit(preset.load("fig9", {"duration": 0.2}))  # the pool serves the next one
    assert short.result(timeout=120.0).panels


def test_an_overloaded_scheduler_thins_the_frames_first_then_says_so():
    """Busy past HIGH_LOAD: the frame period stretches window by window down to MIN_FRAME_HZ (the panel
    says "busy", the simulations keep real time in their workers); still busy there: "overloaded";
    idle again: back to FRAME_HZ and no notice."""
    from vbic_demo.web.live.scheduler import FRAME_HZ, LOAD_WINDOW, MIN_FRAME_HZ, Load

    load = Load(machine=unknown_machine)
    now = load.window_start
    rates = []
    for _ in range(12):
        now += LOAD_WINDOW
        load.add(0.95 * LOAD_WINDOW, now)
        rates.append(load.frame_hz)
    assert rates[0] < FRAME_HZ and all(a >= b for a, b in zip(rates, rates[1:]))
    assert rates[-1] == pytest.approx(MIN_FRAME_HZ) and load.overloaded
    assert load.notice().startswith("server overloaded")
    load = Load(machine=unknown_machine)
    load.add(0.95 * LOAD_WINDOW, load.window_start + LOAD_WINDOW)
    assert not load.overloaded and load.notice().startswith("server busy") and "keep real time" in load.notice()
    now = load.window_start
    for _ in range(20):
        now += LOAD_WINDOW
        load.add(0.1 * LOAD_WINDOW, now)
    assert load.frame_hz == pytest.approx(FRAME_HZ) and load.notice() is None


def test_a_frame_sends_only_what_changed_since_the_last(monkeypatch):
    """The same frame drawn twice: the second sets no pose, scale or points again (only the cheap
    visibility flags); a dragged LED sets the LED alone; a moving one the LED and its handle, once;
    the handle again, to the same place, once the user has dragged it away on the page."""
    from vbic_demo.physics.robot import Robot
    from vbic_demo.web.scene.draw import draw, gizmo_dragged
    from vbic_demo.web.scene.scene import SceneFrame, SceneHandles
    from vbic_demo.web.viser_ext import contract

    monkeypatch.setattr(contract, "FAST", False)  # viser's public setters: each a logged assignment here

    class Node:
        """A scene handle that logs what is set on it."""

        def __init__(self, log, name):
            object.__setattr__(self, "log", log)
            object.__setattr__(self, "name", name)
            object.__setattr__(self, "visible", False)

        def __setattr__(self, attribute, value):
            self.log.append((self.name, attribute))
            object.__setattr__(self, attribute, value)

    robot = Robot("planar4")
    log: list = []
    bodies = {pose.name: Node(log, pose.name) for pose in robot.body_poses(robot.q0)}
    names = ("end_point", "desired", "virtual", "sphere", "ring", "led", "gizmo", "force", "trail_ee", "trail_obj")
    handles = SceneHandles(bodies, *(Node(log, n) for n in names), [False], Node(log, "ghost"), Node(log, "spring"))
    handles.inside = (Node(log, "sphere_in"), Node(log, "ring_in"))
    trail = np.array([[0.1, 0.2], [0.2, 0.3], [0.3, 0.3]])
    frame = SceneFrame(
        robot.body_poses(robot.q0), (0.5, 0.5), (0.6, 0.5), (0.5, 0.5), (-1.0, 0.0), True, 0.3, trail, trail, True
    )
    draw(handles, frame)
    first = set(log)
    assert {("led", "position"), ("trail_ee", "points"), ("spring", "points"), ("force", "points")} <= first
    log.clear()
    draw(handles, frame)
    assert {attribute for _, attribute in log} <= {"visible", "position"}
    assert {name for name, attribute in log if attribute == "position"} == set()
    log.clear()
    moved = SceneFrame(**{**frame.__dict__, "x_obj": (0.61, 0.5), "gizmo_follows": False})
    draw(handles, moved)
    changed = {(n, a) for n, a in log if a != "visible"}
    assert changed == {("led", "position"), ("spring", "points")}
    assert tuple(handles.led.position) == (0.61, 0.5, 0.0)  # what the handle reads back
    log.clear()
    following = SceneFrame(**{**frame.__dict__, "x_obj": (0.62, 0.5)})
    draw(handles, following)
    assert {(n, a) for n, a in log if a == "position"} == {("led", "position"), ("gizmo", "position")}
    log.clear()
    draw(handles, following)
    assert not [a for _, a in log if a == "position"], "the handle already stands on the LED"
    gizmo_dragged(handles)
    draw(handles, following)
    assert {(n, a) for n, a in log if a == "position"} == {("gizmo", "position")}


def test_the_publishing_thread_runs_below_the_physics_priority():
    """The scheduler's thread is niced FRAMES_NICE above the process (Linux: per thread), so the OS gives
    the physics workers the CPU first."""
    import threading

    from vbic_demo.web.live.scheduler import FRAMES_NICE, Scheduler

    seen = {}

    class Probe:
        def tick(self, now):
            seen["nice"] = os.getpriority(os.PRIO_PROCESS, threading.get_native_id())

    scheduler, probe = Scheduler("nice-probe"), Probe()
    scheduler.add(probe)
    assert wait_for(lambda: "nice" in seen, 5.0)
    scheduler.remove(probe)
    assert seen["nice"] == min(19, os.getpriority(os.PRIO_PROCESS, 0) + FRAMES_NICE)


@pytest.mark.parametrize("ms_per_second_of_frames", [20.0, 33.0, 45.0, 60.0])
def test_a_load_proportional_to_the_frame_rate_settles_at_the_target(ms_per_second_of_frames):
    """A process whose CPU is c x frame rate (c = 30 tabs x ~1 ms per tab-frame: 0.020-0.060 s of CPU per
    frame/s), after a burst that took the whole core (30 tabs connecting), settles back within 10 % of the
    rate f* = TARGET_LOAD / c that makes it TARGET_LOAD busy (clamped to [MIN_FRAME_HZ, FRAME_HZ]), never
    resting above HIGH_LOAD: where the burst left it is not where it stays."""
    from vbic_demo.web.live.scheduler import FRAME_HZ, HIGH_LOAD, LOAD_WINDOW, MIN_FRAME_HZ, TARGET_LOAD, Load

    c = ms_per_second_of_frames / 1000.0
    load = Load(machine=unknown_machine)
    now = load.window_start
    for window in range(60):
        now += LOAD_WINDOW
        load.add((1.0 if window < 6 else min(1.0, c * load.frame_hz)) * LOAD_WINDOW, now)
    best = min(max(TARGET_LOAD / c, MIN_FRAME_HZ), FRAME_HZ)
    assert load.frame_hz == pytest.approx(best, rel=0.1)
    assert c * load.frame_hz <= HIGH_LOAD or load.frame_hz == pytest.approx(MIN_FRAME_HZ)


def test_the_bench_measures_latency_from_probes_of_their_own_at_normal_priority(serve):
    """``vbic-demo bench``: the probe tabs that time a drag have a client process at the server's priority
    (a browser has a CPU of its own), the others one at nice TABS_NICE; every tab is counted once, the
    probes' first (they opened the first sessions), and each of a probe's drags, to and fro, moves the LED.
    (Two probes, not the bench's LATENCY_PROBES: each probe's drags take DRAGS x SETTLE_S, one after another.)"""
    from vbic_demo.bench.sessions import DRAGS, PROBES_NICE, TABS_NICE, Tabs

    server = serve("fig4")
    n_probes = 2
    n = n_probes + 2
    tabs = Tabs(server.port, n, n_probes)
    try:
        assert wait_for(lambda: len(server.sessions) == n, 60), "a tab got no session"
        probes, bulk = tabs.pids
        ours = os.getpriority(os.PRIO_PROCESS, 0)
        nices = tuple(os.getpriority(os.PRIO_PROCESS, pid) - ours for pid in (probes, bulk))
        assert nices == (PROBES_NICE, TABS_NICE)
        first, second = tabs.counts(), tabs.counts()
        assert len(first) == len(second) == n
        latencies = tabs.ask("latency")
        # each drag's move was seen (NaN: the bench gave up on it); how long it took is the bench's to report
        assert len(latencies) == n_probes * DRAGS and all(0.0 < s < math.inf for s in latencies), latencies
    finally:
        tabs.close()
    assert not any(os.path.exists(f"/proc/{pid}") for pid in (probes, bulk))
