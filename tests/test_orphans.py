"""A server killed with SIGKILL (no clean-up of its own) leaves no process behind: the physics
workers, the figure pool's fork server, its pool process and multiprocessing's resource tracker
all exit when it dies.

The processes are read from ``/proc/*/stat`` (a pid, its parent, its start time): every process
whose ancestor is the server, collected while the server lives (once dead, its children are
re-parented), and each known by (pid, start time) so a reused pid is not mistaken for it.
"""

from __future__ import annotations

import asyncio
import os
import signal
import socket
import subprocess
import sys
from pathlib import Path

from vbic_demo.bench.sessions import free_port
from vbic_demo.bench.ws_client import HeadlessClient

from polling import wait_for
from tabs import read_until


def _stat(pid: int) -> tuple[int, int, str] | None:
    """(parent pid, start time in clock ticks, state) of ``pid``, None if gone."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = text[text.rindex(")") + 2 :].split()  # after "pid (comm) ": state, ppid, ..., starttime (22nd)
    return int(fields[1]), int(fields[19]), fields[0]


def _cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
    except OSError:
        return ""


def descendants(root: int) -> dict[tuple[int, int], tuple[int, str]]:
    """{(pid, start time): (parent pid, command line)} of every living process below ``root``."""
    parent, started = {}, {}
    for entry in os.listdir("/proc"):
        if entry.isdigit() and (stat := _stat(int(entry))) is not None and stat[2] != "Z":
            parent[int(entry)], started[int(entry)] = stat[0], stat[1]
    found = {}
    for pid in parent:
        up, seen = parent.get(pid), 0
        while up and up != root and seen < 64:
            up, seen = parent.get(up), seen + 1
        if up == root:
            found[(pid, started[pid])] = parent[pid], _cmdline(pid)
    return found


def alive(key: tuple[int, int]) -> bool:
    stat = _stat(key[0])
    return stat is not None and stat[1] == key[1] and stat[2] != "Z"


async def _reproduce(port: int, server: int) -> None:
    """A tab presses *Reproduce figure* as soon as it has it, and stays open until the server's figure
    pool runs (a tab closed before its session's next tick takes its press with it)."""
    async with HeadlessClient(port) as tab:
        await read_until(tab, lambda: "Reproduce figure" in tab.controls, 60.0)
        await tab.set_control("Reproduce figure", True)
        await read_until(tab, lambda: _pool_started(server), 60.0)


def _listening(port: int) -> bool:
    """The server takes connections (before that, a connection is refused)."""
    try:
        socket.create_connection(("127.0.0.1", port), timeout=5.0).close()
    except ConnectionRefusedError:
        return False
    return True


def _pool_started(server: int) -> bool:
    """The fork server, a pool process forked by it, and the resource tracker all run."""
    below = descendants(server)
    forkservers = {pid for (pid, _), (_, command) in below.items() if "forkserver" in command}
    return any(parent in forkservers for parent, _ in below.values()) and any(
        "resource_tracker" in command for _, command in below.values()
    )


def test_sigkill_of_the_server_leaves_no_child_behind():
    port = free_port()
    server = subprocess.Popen(
        [sys.executable, "-m", "vbic_demo", "--port", str(port), "--preset", "fig4"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env={**os.environ, "VBIC_DEMO_WORKERS": "1"},
        start_new_session=True,
    )
    try:
        assert wait_for(lambda: _listening(port), 60.0, 0.1), "the server never listened"
        asyncio.run(_reproduce(port, server.pid))
        children = descendants(server.pid)
        assert _pool_started(server.pid), f"no figure pool: {sorted(children.values())}"
    finally:
        server.send_signal(signal.SIGKILL)
        server.wait(30)
    left = lambda: sorted(command for key, (_, command) in children.items() if alive(key))  # noqa: E731
    assert wait_for(lambda: not left(), timeout=60.0, period=0.2), f"outlived the server: {left()}"
