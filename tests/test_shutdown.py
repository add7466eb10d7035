"""Ctrl-C in the teacher's terminal, or a SIGTERM, stops the server quietly and leaves no process behind.

A terminal's Ctrl-C sends SIGINT to the whole foreground process group: the viser process
*and* its physics workers. The workers used to print a KeyboardInterrupt traceback each.
"""

from __future__ import annotations

import asyncio
import os
import signal
import subprocess
import sys
import time

import pytest
from terminal import ctrl_c_reaches_it

from vbic_demo.bench.sessions import free_port
from vbic_demo.bench.ws_client import HeadlessClient
from vbic_demo.physics.compile_cache import COMPILING

from polling import HANG_S, deadline, wait_for
from tabs import read_until


async def _open_a_tab(port: int) -> None:
    async with HeadlessClient(port) as tab:
        # (a loaded machine can take seconds to build the session: wait for its first frame, not a fixed 1.5 s)
        assert await read_until(tab, lambda: tab.positions, timeout=30.0), "the tab received no frame"


def _group_alive(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    return True


def _launch(port: int, stderr) -> subprocess.Popen:
    """The teacher's command as shipped: its own worker count (one per core, not the suite's
    VBIC_DEMO_WORKERS), in a process group of its own, as a shell gives a foreground job."""
    return subprocess.Popen(
        [sys.executable, "-m", "vbic_demo", "--port", str(port)],
        stdout=subprocess.PIPE,
        stderr=stderr,
        text=True,
        env={**{k: v for k, v in os.environ.items() if k != "VBIC_DEMO_WORKERS"}, "PYTHONUNBUFFERED": "1"},
        start_new_session=True,
        preexec_fn=ctrl_c_reaches_it,
    )


def _until_served(port: int, timeout: float = 30.0) -> None:
    """Poll until the server on ``port`` serves its page (as the bench's launch measurement does)."""
    import urllib.request

    end = deadline(timeout)  # (at least HANG_S: a loaded machine starts a server slowly)
    while time.perf_counter() < end:
        try:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=1) as response:
                if response.status == 200:
                    return
        except OSError:
            time.sleep(0.01)
    raise AssertionError(f"nothing served on port {port} after {max(timeout, HANG_S):.0f} s")


@pytest.mark.parametrize(
    ("signum", "to_group"),
    [(signal.SIGINT, True), (signal.SIGTERM, False), (signal.SIGTERM, True)],
    ids=["ctrl-c to the terminal's group", "kill to the server", "systemctl stop to its group"],
)
def test_a_stop_signal_stops_server_and_workers_without_a_traceback(signum, to_group):
    port = free_port()
    process = _launch(port, stderr=subprocess.STDOUT)
    try:
        first = process.stdout.readline()
        if first.strip() == COMPILING:  # (a cold numba cache: the first launch after a kernel change)
            first = process.stdout.readline()
        assert "serving" in first, first
        asyncio.run(_open_a_tab(port))  # a tab open, so a worker steps a session
        if to_group:  # a terminal's Ctrl-C, or systemd's default KillMode=control-group
            os.killpg(process.pid, signum)
        else:  # `kill PID`: only the server is told, its workers and pools must be closed by it
            os.kill(process.pid, signum)
        output, _ = process.communicate(timeout=HANG_S)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
    assert process.returncode == 0, output
    assert "Traceback" not in output and "KeyboardInterrupt" not in output, output
    # (its workers exit as the server closes them: however long a loaded machine takes)
    assert wait_for(lambda: not _group_alive(process.pid), HANG_S, 0.05), "a worker outlived the server"


def test_a_stop_signal_as_soon_as_the_page_is_served_still_stops_it_cleanly():
    """`vbic-demo bench` stops the server it launched the moment its page is served, which can be
    before the server has said "serving": still exit status 0, nothing said, no process left (it had
    exited 130, "interrupted (nothing written)", its server never closed; once not within 10 s)."""
    port = free_port()
    process = _launch(port, stderr=subprocess.PIPE)
    try:
        _until_served(port)
        os.kill(process.pid, signal.SIGTERM)
        _, errors = process.communicate(timeout=HANG_S)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
    assert process.returncode == 0, errors
    assert errors.replace(COMPILING, "").strip() == "", errors
    # (its workers exit as the server closes them: however long a loaded machine takes)
    assert wait_for(lambda: not _group_alive(process.pid), HANG_S, 0.05), "a worker outlived the server"


def test_the_server_stops_when_its_stop_event_is_set_though_no_interrupt_reaches_it():
    """A stop signal's handler also sets ``serve``'s ``stop`` event: the serving loop ends on it and the
    server closes (its port free again), even if the KeyboardInterrupt is lost on the way (a server
    SIGTERMed by the bench as its page was first served had gone on serving, for 40 minutes)."""
    import socket
    import threading

    from vbic_demo.web.server.server import serve

    port, stop, result = free_port(), threading.Event(), []
    thread = threading.Thread(target=lambda: result.append(serve("127.0.0.1", port, "fig4", False, (), stop)))
    thread.start()
    _until_served(port)
    stop.set()
    thread.join(HANG_S)
    assert not thread.is_alive() and result == [0]
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", port))  # the server's port is free: it closed
