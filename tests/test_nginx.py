"""The deployment beyond one process (docs/serving.md): two ``vbic-demo`` servers behind Debian's nginx.

Runs ``deploy/nginx-vbic-demo.conf`` as shipped (only its ports changed) on loopback, with a
temporary prefix (pid, logs, temp files under tmp_path; nothing root-owned written), and checks
through nginx that a client's tabs stick to one server across reconnects and that both servers
serve. Which server a tab reached shows in its panel: each process opens on another preset.
Client addresses are distinct loopback addresses (127.0.0.x), as distinct students' machines.
"""

from __future__ import annotations

import asyncio
import os
import re
import shutil
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

from vbic_demo.bench.sessions import free_port
from vbic_demo.bench.ws_client import HeadlessClient
from vbic_demo.scenario import preset

from polling import HANG_S, deadline

NGINX = shutil.which("nginx") or "/usr/sbin/nginx"
if not os.environ.get("CI") and not os.path.exists(NGINX):
    pytest.skip("nginx is not installed (the nginx test runs in CI)", allow_module_level=True)

RECIPE = Path(__file__).resolve().parents[1] / "deploy" / "nginx-vbic-demo.conf"
PRESETS = ("fig4", "fig9")  # server i opens on PRESETS[i]
SERVER_TITLES = {preset.load(name).base.title for name in PRESETS}


def recipe_for(backends: list[int], listen: int) -> str:
    """The shipped recipe with its upstream servers and listen port replaced (nothing else)."""
    text = RECIPE.read_text()
    lines = "".join(f"    server 127.0.0.1:{port};\n" for port in backends)
    text, n_servers = re.subn(r"(    server 127\.0\.0\.1:\d+;\n)+", lines, text)
    text, n_listen = re.subn(r"listen \d+;", f"listen 127.0.0.1:{listen};", text)
    assert n_servers == 1 and n_listen == 1, "the recipe's upstream block or listen line moved"
    return text


def main_config(prefix: Path, site: Path) -> str:
    """A minimal nginx.conf around the recipe: everything under ``prefix``, in the foreground."""
    user = "user root;\n" if os.geteuid() == 0 else ""  # as root, workers would drop to nobody
    temp = "".join(
        f"    {kind}_temp_path {prefix / kind};\n" for kind in ("client_body", "proxy", "fastcgi", "uwsgi", "scgi")
    )
    return (
        f"{user}daemon off;\nworker_processes 1;\npid {prefix / 'nginx.pid'};\n"
        f"error_log {prefix / 'error.log'} warn;\nevents {{ worker_connections 256; }}\n"
        f"http {{\n    access_log {prefix / 'access.log'};\n{temp}    include {site};\n}}\n"
    )


def wait_page(port: int, timeout: float = 90.0) -> None:
    """Until ``port`` serves the page (for at least ``polling.HANG_S``: a loaded machine starts slowly)."""
    end = deadline(timeout)
    while time.perf_counter() < end:
        try:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=1) as response:
                if response.status == 200 and b"<html" in response.read().lower():
                    return
        except OSError:
            time.sleep(0.05)
    raise AssertionError(f"nothing served on port {port} after {max(timeout, HANG_S):.0f} s")


@pytest.fixture
def behind_nginx(tmp_path):
    """Two vbic-demo processes and nginx in front; yields (nginx port, {title: preset})."""
    backends = [free_port(), free_port()]
    logs = [tmp_path / f"server-{port}.log" for port in backends]  # (shown when the test fails)
    servers = [
        subprocess.Popen(
            [sys.executable, "-m", "vbic_demo", "--port", str(port), "--preset", preset],
            stdout=log.open("w"),
            stderr=subprocess.STDOUT,
        )
        for port, preset, log in zip(backends, PRESETS, logs)
    ]
    listen = free_port()
    site, conf = tmp_path / "vbic-demo.conf", tmp_path / "nginx.conf"
    site.write_text(recipe_for(backends, listen))
    conf.write_text(main_config(tmp_path, site))
    nginx = None
    try:
        for port in backends:
            wait_page(port)
        nginx = subprocess.Popen(
            [NGINX, "-p", str(tmp_path), "-c", str(conf), "-e", str(tmp_path / "error.log")],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
        )
        wait_page(listen, timeout=30.0)
        yield listen
    finally:
        for process in ([nginx] if nginx else []) + servers:
            process.terminate()
        for process in ([nginx] if nginx else []) + servers:
            try:
                process.wait(HANG_S)  # (a loaded machine stops a server slowly)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
        for log in logs:
            print(f"--- {log.name}\n{log.read_text()[-4000:]}")


async def landed_on(port: int, client_address: str) -> str:
    """Open a tab through nginx from ``client_address``; the preset title its server shows."""
    async with HeadlessClient(port, local_host=client_address) as tab:
        end = deadline(30.0)  # a loaded machine builds a panel slowly
        while time.perf_counter() < end:
            await tab.read_for(0.2)
            # The panel is built; the preset's own title follows it (the dropdown first shows its
            # first option, the alphabetically first preset: wait for one of the servers' own).
            if "Sweep case" in tab.controls and tab.value("Preset") in SERVER_TITLES:
                return tab.value("Preset")
    raise AssertionError(f"no panel for a tab from {client_address}")


def test_two_servers_behind_nginx_sticky_per_client_and_both_serve(behind_nginx):
    port = behind_nginx

    async def scenario() -> dict[str, list[str]]:
        seen: dict[str, list[str]] = {}
        for k in range(2, 40):  # client addresses until both servers have been reached
            address = f"127.0.0.{k}"
            # Two tabs of this client at once, then a reconnect.
            seen[address] = list(await asyncio.gather(landed_on(port, address), landed_on(port, address)))
            seen[address].append(await landed_on(port, address))
            if len({titles[0] for titles in seen.values()}) == 2 and len(seen) >= 2:
                return seen
        return seen

    seen = asyncio.run(scenario())
    for address, titles in seen.items():
        assert len(set(titles)) == 1, f"tabs from {address} reached different servers: {titles}"
    servers = {titles[0] for titles in seen.values()}
    assert len(servers) == 2, f"every client reached the same server: {seen}"
