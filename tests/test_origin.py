"""Only the app's own pages (and origins the teacher lists) may open the websocket; against viser's real server."""

from __future__ import annotations

import asyncio
import os
import signal
import subprocess
import sys

import pytest
import websockets
from terminal import ctrl_c_reaches_it

from vbic_demo.bench.sessions import free_port
from vbic_demo.bench.ws_client import HeadlessClient
from vbic_demo.exceptions import UsageError
from vbic_demo.physics.compile_cache import COMPILING
from vbic_demo.web.server.origin import origin_refusal, parse_allowed

from tabs import read_until

PANEL = {"Preset", "Reset to preset", "Speed (x real time)", "K_n (N m/rad)"}


@pytest.fixture(scope="module")
def server(serve_module):
    return serve_module("fig4", allow_origin=("https://demo.example.org",))


async def panel_of(port: int, **kwargs) -> set[str]:
    """The control labels a tab receives (raises ConnectionClosed if the server closes it)."""
    async with HeadlessClient(port, **kwargs) as tab:
        await read_until(tab, lambda: PANEL <= set(tab.controls))  # (a refused tab is closed: ConnectionClosed)
        return set(tab.controls)


@pytest.mark.parametrize(
    "origin, host_name",
    [
        ("http://localhost:{port}", "localhost"),  # the teacher's own browser
        ("http://127.0.0.1:{port}", None),
        ("https://demo.example.org", None),  # listed with --allow-origin (a proxy in front)
        (None, None),  # no Origin: a script, not a page in a browser
    ],
)
def test_same_origin_and_listed_origins_get_the_panel(server, origin, host_name):
    """(A student by the machine's LAN name or address: tests/test_host_header.py, with --host 0.0.0.0.)"""
    origin = origin and origin.format(port=server.port)
    labels = asyncio.run(panel_of(server.port, origin=origin, host_name=host_name))
    assert PANEL <= labels


@pytest.mark.parametrize(
    "origin",
    ["http://evil.example", "http://localhost:{other}", "null", "file://", "https://demo.example.org:8443"],
)
def test_a_foreign_origin_is_closed_with_a_reason(server, origin):
    origin = origin.format(other=server.port + 1)
    with pytest.raises(websockets.ConnectionClosed) as info:
        asyncio.run(panel_of(server.port, origin=origin))
    assert info.value.rcvd.code == 1008
    assert "refused" in info.value.rcvd.reason and origin[:20] in info.value.rcvd.reason
    assert server.gate.closed_origins and not server.sessions  # no session was ever built for it


def test_origin_rule():
    assert origin_refusal("http://10.0.0.5:8080", "10.0.0.5:8080") is None
    assert origin_refusal("http://Teacher-PC:80", "teacher-pc") is None  # default port, case
    assert origin_refusal("https://host", "host:443") is None
    assert origin_refusal("http://[::1]:8080", "[::1]:8080") is None
    assert "refused" in origin_refusal("http://10.0.0.5:8081", "10.0.0.5:8080")
    assert "refused" in origin_refusal("http://evil.example", None)
    with pytest.raises(UsageError, match="--allow-origin 'demo.example.org'"):
        parse_allowed(["demo.example.org"])


def test_every_interface_prints_a_warning_and_real_urls():
    """``--host ''`` printed ``http://:PORT``; now a warning and URLs a student can type."""
    port = free_port()
    process = subprocess.Popen(
        [sys.executable, "-m", "vbic_demo", "--host", "", "--port", str(port)],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
        preexec_fn=ctrl_c_reaches_it,
    )
    try:
        lines: list[str] = []
        while len(lines) < 3:  # (the one line of a cold numba cache aside)
            line = process.stdout.readline()
            if line.strip() != COMPILING:
                lines.append(line)
    finally:
        process.send_signal(signal.SIGINT)
        try:
            process.wait(10)
        except subprocess.TimeoutExpired:  # never leave the server running (a loaded machine)
            process.kill()
            process.wait()
    text = "".join(lines)
    assert "http://:" not in text
    assert f"serving http://localhost:{port}" in lines[0]
    assert "warning: listening on every network interface" in lines[1]
    assert f":{port}" in lines[2] and "http://" in lines[2]


def test_allow_origin_flag_takes_origins_and_refuses_anything_else(capsys):
    from vbic_demo.cli import main

    assert main(["--allow-origin", "demo.example.org", "--port", str(free_port())]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--allow-origin 'demo.example.org'" in err[0]
