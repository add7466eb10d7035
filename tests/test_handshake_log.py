"""A connection that closes before its HTTP request (a port scan, a health check) costs the server's log at
most one quiet line, not websockets' traceback per connection; the server serves on. The server runs as the
teacher starts it (a process of its own), so its stderr is what a terminal would show."""

from __future__ import annotations

import asyncio
import os
import signal
import socket
import subprocess
import sys

from terminal import ctrl_c_reaches_it

from vbic_demo.bench.sessions import free_port
from vbic_demo.bench.ws_client import HeadlessClient
from vbic_demo.physics.compile_cache import COMPILING

from tabs import read_until

CONNECTIONS = 20


async def _a_tab_gets_frames(port: int) -> bool:
    async with HeadlessClient(port) as tab:
        return await read_until(tab, lambda: tab.positions, timeout=30.0)


def test_bare_connects_print_at_most_one_quiet_line_and_the_server_serves_on():
    port = free_port()
    process = subprocess.Popen(
        [sys.executable, "-m", "vbic_demo", "--port", str(port)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
        preexec_fn=ctrl_c_reaches_it,
    )
    try:
        assert "serving" in process.stdout.readline()
        for _ in range(CONNECTIONS):  # before any HTTP request: connect, close without a byte
            socket.create_connection(("127.0.0.1", port), timeout=5).close()
        with socket.create_connection(("127.0.0.1", port), timeout=5) as sock:
            sock.sendall(b"NOT HTTP\r\n\r\n")  # and one that sends a line that is no request
            sock.recv(1024)
        assert asyncio.run(_a_tab_gets_frames(port)), "the server stopped serving after the bare connections"
    finally:
        process.send_signal(signal.SIGINT)
        try:
            _, err = process.communicate(timeout=20)
        except subprocess.TimeoutExpired:  # never leave the server running (a loaded machine)
            process.kill()
            _, err = process.communicate()
    # (the one line of a cold numba cache aside: the first launch after a kernel change compiles)
    lines = [line for line in err.splitlines() if line.strip() and line.strip() != COMPILING]
    assert "Traceback" not in err, err[:3000]
    assert len(lines) <= 1, lines
    assert all(line.startswith("vbic-demo: ") and len(line) < 160 for line in lines), lines
