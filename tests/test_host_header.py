"""Only the server's own names may be in a request's Host header (DNS rebinding): a page at evil.example whose
name resolves to 127.0.0.1 is refused with 403 before the upgrade, even though its Origin equals its Host.
Against viser's real server, over raw HTTP and viser's websocket protocol (headless tabs)."""

from __future__ import annotations

import asyncio
import contextlib
import http.client
import socket

import pytest
import websockets

from vbic_demo.bench.sessions import free_port
from vbic_demo.bench.ws_client import HeadlessClient
from vbic_demo.web.server.hosts import ServerNames
from vbic_demo.web.server.origin import parse_allowed
from vbic_demo.web.server.server import DemoServer

from tabs import read_until

PANEL = {"Preset", "Reset to preset", "K_n (N m/rad)"}
ALLOWED = ("https://demo.example.org",)


def own_address() -> str | None:
    """A non-loopback address of this machine (the one it reaches the network by), if it has one."""
    with contextlib.suppress(OSError), socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.connect(("192.0.2.1", 9))  # (no packet is sent)
        address = probe.getsockname()[0]
        return None if address.startswith("127.") else address
    return None


def test_the_names_a_loopback_server_answers_to():
    names = ServerNames("127.0.0.1", parse_allowed(ALLOWED))
    for host in ("localhost:8080", "LOCALHOST.:8080", "127.0.0.1:1", "[::1]:8080", "demo.example.org", "localhost"):
        assert names.refusal(host) is None, host
    for host in ("evil.example:8080", "2130706433:8080", "127.1:8080", "0x7f000001", "localhost.evil.example"):
        assert "refused" in names.refusal(host), host
    assert "refused" in names.refusal(None) and "refused" in names.refusal("")
    assert "refused" in names.refusal(f"{socket.gethostname()}:8080")  # (a LAN name reaches no loopback server)


def test_every_interface_adds_the_machine_s_name_and_its_addresses():
    names = ServerNames("0.0.0.0")
    assert names.refusal(f"{socket.gethostname()}:8080") is None
    if (address := own_address()) is not None:
        assert names.refusal(f"{address}:8080") is None
    for host in ("evil.example", "192.0.2.1:8080", "2130706433", "0.0.0.0:8080", "[2001:db8::1]:8080"):
        assert "refused" in names.refusal(host), host  # (192.0.2.1, 2001:db8::1: documentation addresses)


def _get(port: int, host: str) -> tuple[int, str]:
    """GET / from the server with this Host header: (status, body)."""
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=20)
    try:
        conn.request("GET", "/", headers={"Host": host})
        response = conn.getresponse()
        return response.status, response.read().decode(errors="replace")
    finally:
        conn.close()


async def _panel(port: int, host_name: str, origin: str | None) -> set[str]:
    async with HeadlessClient(port, host_name=host_name, origin=origin) as tab:
        await read_until(tab, lambda: PANEL <= set(tab.controls), 10.0)  # (at least polling.HANG_S)
        return set(tab.controls)


def _upgrade_status(port: int, host_name: str, origin: str | None) -> int:
    """The HTTP status that refused the websocket upgrade (fails the test if the upgrade went through)."""
    with pytest.raises(websockets.InvalidStatus) as info:
        asyncio.run(_panel(port, host_name, origin))
    return info.value.response.status_code


@pytest.fixture(scope="module")
def loopback(serve_module):
    return serve_module("fig4", allow_origin=ALLOWED)


@pytest.mark.parametrize(
    "host, origin",
    [
        ("evil.example", "http://evil.example:{port}"),  # rebinding: Origin == Host, both foreign
        ("evil.example", None),
        ("2130706433", "http://2130706433:{port}"),  # 127.0.0.1 as one decimal number
    ],
)
def test_a_foreign_host_is_refused_with_403_before_the_upgrade(loopback, host, origin):
    port = loopback.port
    origin = origin and origin.format(port=port)
    sessions = set(loopback.sessions)
    assert _upgrade_status(port, host, origin) == 403
    status, body = _get(port, f"{host}:{port}")  # nor is the page served under that name
    assert status == 403 and f"Host '{host}' refused" in body
    assert set(loopback.sessions) == sessions  # no session was built for it
    assert loopback.gate.refused_hosts and host in loopback.gate.refused_hosts[-1]


def test_the_server_s_own_names_get_the_page_and_the_panel(loopback):
    port = loopback.port
    for host in ("localhost", "127.0.0.1"):
        status, body = _get(port, f"{host}:{port}")
        assert status == 200 and "<html" in body.lower(), host
        assert PANEL <= asyncio.run(_panel(port, host, f"http://{host}:{port}")), host
    assert PANEL <= asyncio.run(_panel(port, "demo.example.org", "https://demo.example.org"))  # --allow-origin


@pytest.fixture(scope="module")
def every_interface():
    srv = DemoServer(host="0.0.0.0", port=free_port(), preset="fig4")
    yield srv
    srv.close()


def test_on_every_interface_students_reach_it_by_the_machine_s_name_and_address(every_interface):
    port = every_interface.port
    hosts = [socket.gethostname()] + [a for a in [own_address()] if a]
    for host in hosts:  # the names `vbic-demo --host 0.0.0.0` prints for students
        assert PANEL <= asyncio.run(_panel(port, host, f"http://{host}:{port}")), host
    assert _upgrade_status(port, "evil.example", f"http://evil.example:{port}") == 403
