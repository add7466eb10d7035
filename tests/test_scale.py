"""The class-sized server: one scheduler for every tab, Reproduce figure in a process pool."""

from __future__ import annotations

import asyncio
import os
import time

import numpy as np
import pytest
from polling import wait_for

from vbic_demo.web.bench_sessions import free_port
from vbic_demo.web.figure_pool import POOL
from vbic_demo.web.server import DemoServer
from vbic_demo.web.ws_client import HeadlessClient


@pytest.fixture
def server():
    srv = DemoServer(port=free_port(), preset="fig9")
    yield srv
    srv.close()


def test_reproduce_runs_in_the_pool_process_and_gives_eq_14s_static_displacement(server):
    """Fig. 9 (DESIGN §3): object 0.2 m along y, r = 0.3 m, K_e = K_o = 400 N/m; every B_o case settles at
    dX = K_o (d − r) / (K_e + K_o) = −0.05 m (eq. 14). The run happens in another process."""

    async def scenario():
        async with HeadlessClient(server.port) as tab:
            end = time.perf_counter() + 20.0
            while not server.sessions and time.perf_counter() < end:  # the tab's session is being built
                await tab.read_for(0.1)
            session = next(iter(server.sessions.values()))
            await tab.set_control("Reproduce figure", True)
            end = time.perf_counter() + 240.0  # the pool runs at a lower priority: slow on a loaded machine
            while session.figure is None and time.perf_counter() < end:
                await tab.read_for(0.2)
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
    """A closed tab cancels its Reproduce (issue 6): a running figure stops at its next progress report,
    so the pool process is free for the next tab's figure; it never returns a result."""
    from vbic_demo.scenario import preset
    from vbic_demo.web.figure_pool import FigureCancelled

    long_run = preset.load("fig4", {"duration": 600.0})  # 3 cases x 600 s: minutes of CPU if not stopped
    token, future = POOL.submit(long_run)
    assert wait_for(lambda: POOL.progress(token) > 0.0 or future.done(), 120.0), "the figure never started"
    POOL.cancel(token, future)
    assert isinstance(future.exception(timeout=120.0), FigureCancelled)
    token, short = POOL.submit(preset.load("fig9", {"duration": 0.2}))  # the pool serves the next one
    assert short.result(timeout=120.0).panels
