"""``serve()``: the web app from a notebook or a script, without blocking it.

The app runs as ``vbic-demo serve`` in a process of its own (its physics workers, viser's threads
and its interpreter settings stay out of the notebook's kernel); ``Server.stop()`` ends it and
every process it started. A server still running when Python exits is stopped then.
"""

from __future__ import annotations

import atexit
import contextlib
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request

from ..exceptions import UsageError, VbicError
from .arguments import flag, shown
from .arguments import host as checked_host
from .presets import Preset

__all__ = ["Server", "serve"]

START_TIMEOUT_S = 120.0  # the app's start-up (viser, Pinocchio, the physics workers) on a busy machine
STOP_TIMEOUT_S = 20.0
_DIRECT = urllib.request.build_opener(urllib.request.ProxyHandler({}))  # never through an http_proxy
_RUNNING: set[Server] = set()  # strong: a Server dropped unstopped is still stopped at exit


class Server:
    """A running app: ``url`` to open, ``stop()`` to end it (also ``with vb.serve() as srv: ...``)."""

    def __init__(self, process: subprocess.Popen, url: str, port: int, preset: str, log) -> None:
        self.process, self.url, self.port, self.preset = process, url, port, preset
        self._log = log
        _RUNNING.add(self)

    @property
    def running(self) -> bool:
        """Whether the app's process is still up."""
        return self.process.poll() is None

    def stop(self) -> None:
        """End the app and every process it started (its physics workers); safe to call twice."""
        process = self.process
        if process.poll() is None:
            process.terminate()  # SIGTERM: the app closes its sessions and workers, as on Ctrl-C
            try:
                process.wait(STOP_TIMEOUT_S)
            except subprocess.TimeoutExpired:
                pass
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(process.pid, signal.SIGKILL)  # whatever of its group is left
        process.wait()
        self._log.close()
        _RUNNING.discard(self)

    def output(self) -> str:
        """What the app printed so far (its start line, warnings)."""
        self._log.flush()
        self._log.seek(0)
        return self._log.read().decode(errors="replace")

    def __enter__(self) -> Server:
        return self

    def __exit__(self, *exc) -> None:
        self.stop()

    def __repr__(self) -> str:
        return f"Server({self.url}, preset {self.preset!r}, {'running' if self.running else 'stopped'})"

    def _repr_html_(self) -> str:
        state = "running" if self.running else "stopped"
        return f'<a href="{self.url}" target="_blank">vbic-demo at {self.url}</a> ({self.preset}, {state})'


def serve(preset: str | Preset = "fig4", port: int = 8080, *, host: str = "127.0.0.1", shared: bool = False) -> Server:
    """Start the app (``vbic-demo serve``) in the background and return once its page loads.

    preset: the preset shown first (a name from ``presets()``); port: the TCP port (0: any free one);
    host: the address to listen on; shared: one simulation for every tab. ``UsageError`` for a busy
    port or a bad argument, ``PresetError`` for an unknown preset. ``srv.url`` is the page,
    ``srv.stop()`` ends the app and its processes.
    """
    from ..scenario import preset as preset_io
    from ..scenario.resources import preset_names

    name = preset.source if isinstance(preset, Preset) else preset
    if not isinstance(name, str):
        raise UsageError(f"preset: expected a preset name, got a {type(name).__name__}")
    if isinstance(preset, Preset) and preset.set:
        raise UsageError("serve: the app opens a preset as its file holds it (set= is not served)")
    if name not in preset_names():
        preset_io.load(name)  # the precise PresetError (no such preset, or a path: the app serves presets/)
        raise UsageError(f"serve: preset '{name[:60]}' is not in presets/ (the app serves those)")
    if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
        raise UsageError(f"port: expected a TCP port 1-65535 (0: any free one), got {shown(port)}")
    shared = flag(shared, "shared")
    host = checked_host(host)
    free = _free_port(host)  # (also: can this machine listen there at all)
    if port == 0:
        port = free
    log = tempfile.TemporaryFile()
    command = [sys.executable, "-m", "vbic_demo", "serve", "--host", host, "--port", str(port), "--preset", name]
    if shared:
        command.append("--shared")
    process = subprocess.Popen(
        command, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT, start_new_session=True
    )
    display_host = "localhost" if host in ("", "0.0.0.0", "::", "127.0.0.1") else host
    server = Server(process, f"http://{display_host}:{port}", port, name, log)
    try:
        _wait_until_up(server)
    except BaseException:
        server.stop()
        raise
    return server


def _wait_until_up(server: Server) -> None:
    deadline = time.monotonic() + START_TIMEOUT_S
    while time.monotonic() < deadline:
        if not server.running:
            lines = [line for line in server.output().splitlines() if line.strip()]
            said = lines[-1].removeprefix("vbic-demo: ").removeprefix("error: ") if lines else "no output"
            raise UsageError(f"serve: the app stopped at start-up: {said}")
        with contextlib.suppress(OSError), _DIRECT.open(server.url, timeout=2) as answer:
            if answer.status == 200:
                return
        time.sleep(0.2)
    raise VbicError(f"serve: the app did not answer at {server.url} within {START_TIMEOUT_S:g} s")


def _free_port(host: str) -> int:
    """A port free on ``host`` now; ``UsageError`` naming the host if nothing can listen there."""
    try:
        with socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET, socket.SOCK_STREAM) as probe:
            probe.bind((host, 0))
            return probe.getsockname()[1]
    except OSError as err:  # (socket.gaierror too: a name that does not resolve)
        raise UsageError(f"host: cannot listen on {host!r} ({err.strerror or err})") from None


@atexit.register
def _stop_all() -> None:
    for server in list(_RUNNING):
        with contextlib.suppress(Exception):
            server.stop()
