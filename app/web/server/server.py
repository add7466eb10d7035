"""``vbic-demo``: the viser server, one Session per browser tab (or one for all with ``--shared``)."""

from __future__ import annotations

import contextlib
import gc
import io
import socket
import sys
import threading
import time
import warnings

import viser

from ...exceptions import UsageError, VbicError
from ...physics import planar_kernel
from ...run import compiled_window
from ...scenario import preset as preset_io
from ...scenario import resources
from ...scenario.resources import preset_names
from ..live import physics_link
from ..live.figure_pool import POOL
from ..scene import meshes
from ..scene.view import View
from ..session.session import Session
from ..viser_ext import contract, gate
from ..viser_ext.pose_wire import wake_on_loop_only
from .hosts import ServerNames, is_loopback
from .origin import parse_allowed
from .wire import ClientGate, quiet_handshake_failures

__all__ = [
    "DemoServer",
    "EVERY_INTERFACE",
    "GC_AFTER_CLOSED",
    "GC_DELAY_S",
    "GC_FULL_EVERY",
    "GIL_SWITCH_S",
    "check_port",
    "lan_urls",
    "preset_catalogue",
    "serve",
]


def check_port(host: str, port: int) -> None:
    """UsageError if nothing can listen on host:port (viser itself would silently take port+1)."""
    probe = socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET, socket.SOCK_STREAM)
    try:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        probe.bind((host, port))
    except OSError as err:
        if err.errno in (98, 48):  # EADDRINUSE (Linux, macOS)
            raise UsageError(f"port {port} on {host} is busy: pass --port N, or stop the other server") from None
        raise UsageError(f"cannot listen on {host}:{port}: {err.strerror}") from None
    finally:
        probe.close()


def preset_catalogue() -> tuple[list[str], list[str], list[str]]:
    """Names, titles and robots of every preset that loads (a broken user preset is left out, with a warning)."""
    names, titles, robots = [], [], []
    for name in preset_names():
        try:
            base = preset_io.load(name).base
        except VbicError as err:
            print(f"warning: preset {name} left out: {err}")
            continue
        names.append(name)
        titles.append(base.title)
        robots.append(base.robot)
    return names, titles, robots


def _robot_files(robots: list[str]) -> list[tuple]:
    """The URDFs and package folders of the catalogue's robots (one that does not load: its tab says why)."""
    files = []
    for name in dict.fromkeys(robots):
        try:
            robot = resources.robot(name)
        except (VbicError, OSError):
            continue
        files.append((robot.urdf, robot.package_dirs))
    return files


# Tuning constants (what chose each value: docs/performance.md, "The tuning constants").
GIL_SWITCH_S = 0.0005  # s: the interpreter's switch interval: the serving threads hand the GIL on often
GC_FULL_EVERY = 1000  # gen-1 collections between two full ones (CPython: 10): a full one stops every thread
GC_AFTER_CLOSED = 30  # closed tabs between two full collections run for them: their handles sit in cycles
GC_DELAY_S = 1.0  # s from the closing that asks for one to the collection: the tabs closing with it are gone by then


class DemoServer:
    """The web app: a viser server and the live sessions it serves."""

    def __init__(
        self,
        host: str = "127.0.0.1",
        port: int = 8080,
        preset: str = "fig4",
        shared: bool = False,
        allow_origin: tuple[str, ...] = (),
    ) -> None:
        # The viser process's threads (the scheduler, viser's event loop that serializes and sends,
        # the snapshot receivers) pass the GIL to one another all the time: a thread waiting for it
        # gets it within 0.5 ms rather than CPython's 5 ms (more frames at the same CPU).
        sys.setswitchinterval(min(sys.getswitchinterval(), GIL_SWITCH_S))
        # A full garbage collection stops every thread of the process while it scans all its objects, and
        # frees nothing here (frames are freed by reference counting): one every GC_FULL_EVERY gen-1 passes.
        young, middle, full = gc.get_threshold()
        gc.set_threshold(young, middle, max(full, GC_FULL_EVERY))
        allowed = parse_allowed(allow_origin)
        self.names, self.titles, robots = preset_catalogue()
        if preset not in self.names:
            preset_io.load(preset)  # raises the precise PresetError
        self.preset, self.shared = preset, shared
        check_port(host, port)
        planar_kernel.prepare()  # compiled once, here, on the first launch ("compiling the physics (once)")
        physics_link.pool()  # the physics worker processes: forked now, before the server's threads exist
        if not compiled_window.compiled():  # the live steps' loop: compiled by the niced figure pool, not here
            POOL.call(compiled_window.compile_loop)  # (the workers step one at a time until it is there)
        # A tab that closes mid-frame gets that frame's last updates queued after it left: expected.
        warnings.filterwarnings("ignore", message="Queued a .* on a closed connection")
        quiet_handshake_failures()  # a bare connect and close: one line, not websockets' traceback
        self.host_names = ServerNames(host, allowed)  # a request naming another Host: 403 (DNS rebinding)
        with gate.requests_checked(self.host_names.request_refusal), contextlib.redirect_stdout(io.StringIO()):
            self.server = viser.ViserServer(host=host, port=port, verbose=False)
        self.sessions: dict[int, Session] = {}
        self._closed = 0  # tabs closed since the last full collection run for them (``_disconnect``)
        self.host, self.port = host, port
        self._lock = threading.Lock()
        self.gate: ClientGate | None = None  # (set up in _set_up)
        try:
            self._set_up(host, port, preset, shared, allowed, robots)
        except BaseException:  # a busy port, or a stop signal (KeyboardInterrupt) during start-up
            self.close()
            raise

    def _set_up(self, host: str, port: int, preset: str, shared: bool, allowed, robots: list[str]) -> None:
        """Everything after the viser server is up (which ``__init__`` closes if this raises)."""
        contract.settle(self.server)  # viser's internals as tested, or its public API only (one line says so)
        if not contract.fast() and not is_loopback(host):
            # without the gate no Origin check runs and any page a student has open could drive the app
            raise UsageError(
                f"--host {host}: with this viser (see the line above) the app has no origin check or input "
                "gate, so it serves this machine only: leave --host out (127.0.0.1)"
            )
        # foreign Hosts refused, foreign origins closed, every client message checked
        self.gate = ClientGate(self.server, allowed, self.host_names)
        if self.server.get_port() != port:
            raise UsageError(f"port {port} on {host} is busy: pass --port N, or stop the other server")
        self.server.gui.configure_theme(
            control_width="large", dark_mode=False, show_logo=False, show_share_button=False
        )
        self.server.gui.main_panel.dock_right()
        # No shadow maps: the arm casts none (its meshes are drawn without), and the LED's and the spheres'
        # faint ones on the floor cost every page cascaded shadow renders each frame (software WebGL, Fig. 4
        # at 1280x720: 190-320 ms of the GPU process per frame with them, 75-145 without)
        self.server.scene.configure_default_lights(enabled=True, cast_shadow=False)
        wake_on_loop_only(self.server.scene, self.server.gui)  # we push from our threads (see pose_wire)
        if shared:
            self.sessions[-1] = Session(View.of_server(self.server), preset, self.names, self.titles)
            self.sessions[-1].start()
        self.server.on_client_connect(self._connect)
        self.server.on_client_disconnect(self._disconnect)
        opening = preset_io.load(preset).base.robot
        meshes.preload(_robot_files([opening, *robots]))  # (the opening robot's first; the Panda's: ~1 s)

    @property
    def url(self) -> str:
        host = "localhost" if self.host in EVERY_INTERFACE + ("127.0.0.1",) else self.host
        return f"http://{host}:{self.port}"

    def _connect(self, client: viser.ClientHandle) -> None:
        """Build and start the tab's session; safe whatever the order of connect and disconnect.

        viser runs connect and disconnect callbacks on its thread pool, so the disconnect may run
        before, during or after this. It removes the client from ``get_clients()`` before its
        callbacks run; so after storing the session we check the client is still there. Either the
        disconnect callback finds the stored session, or this check sees the client gone: never neither.
        """
        wake_on_loop_only(client.scene, client.gui)  # before we push to it from this thread (see pose_wire)
        if self.shared:
            self.sessions[-1].aim(client)
            return
        if not self._connected(client):
            return  # closed before we got here: nothing to build
        try:
            session = Session(View.of_client(client), self.preset, self.names, self.titles)
            session.aim(client)
        except Exception as err:  # a tab that vanished mid-build, or a bug: nothing may be left running
            if self._connected(client):
                print(f"vbic-demo: could not open a session for a tab: {type(err).__name__}: {err}")
            return
        with self._lock:
            self.sessions[client.client_id] = session
        if not self._connected(client):
            self._drop(client.client_id)  # the tab closed while its session was being built
            return
        session.start()

    def _connected(self, client: viser.ClientHandle) -> bool:
        return client.client_id in self.server.get_clients()

    def _disconnect(self, client: viser.ClientHandle) -> None:
        self._drop(client.client_id)
        with self._lock:
            self._closed += 1
            collect = self._closed >= GC_AFTER_CLOSED
            if collect:
                self._closed = 0
        if collect:
            # A closed tab's ClientHandle sits in reference cycles with its scene and GUI APIs (viser's
            # structure), and the session that drew it (if it had one) with them: only a full collection
            # frees them, and in a serving process those are rare (GC_FULL_EVERY): one per GC_AFTER_CLOSED
            # tabs keeps the memory and the pause small; GC_DELAY_S later, as the tabs closing with this
            # one are still being torn down now.
            timer = threading.Timer(GC_DELAY_S, gc.collect)
            timer.daemon = True
            timer.start()

    def _drop(self, client_id: int) -> None:
        with self._lock:
            session = self.sessions.pop(client_id, None)
        if session is not None:
            session.stop()

    def close(self) -> None:
        for session in list(self.sessions.values()):
            session.stop()
        self.sessions.clear()
        with contextlib.redirect_stdout(io.StringIO()):
            self.server.stop()


EVERY_INTERFACE = ("", "0.0.0.0", "::")


def lan_urls(port: int) -> list[str]:
    """The URLs other machines can use: this machine's name and its non-loopback addresses."""
    name = socket.gethostname()
    addresses = set()
    with contextlib.suppress(OSError):
        addresses.update(info[4][0] for info in socket.getaddrinfo(name, None, socket.AF_INET))
    with contextlib.suppress(OSError), socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.connect(("192.0.2.1", 9))  # no packet is sent: this only asks for the outgoing interface
        addresses.add(probe.getsockname()[0])
    hosts = [name] + sorted(a for a in addresses if not a.startswith("127."))
    return [f"http://{h}:{port}" for h in hosts]


def serve(
    host: str,
    port: int,
    preset: str,
    shared: bool,
    allow_origin: tuple[str, ...] = (),
    stop: threading.Event | None = None,
) -> int:
    """Serve until a stop signal (SIGINT, or SIGTERM as ``cli`` turns it into one), or until ``stop`` is
    set (``cli``'s signal handler sets it too: a server whose interrupt was caught somewhere during
    start-up served on, a SIGTERM later). Exit status 0 even when the signal comes during start-up,
    once the page can already be loaded (``vbic-demo bench`` stops the server it launched right then;
    it had gone out as "interrupted", with the server left to exit by itself)."""
    t0 = time.perf_counter()
    app = None
    try:
        app = DemoServer(host, port, preset, shared, allow_origin)  # (closes itself if stopped while starting)
        mode = "one simulation shared by every tab" if shared else "one simulation per browser tab"
        print(f"vbic-demo: serving {app.url}  ({mode}; ready in {time.perf_counter() - t0:.2f} s; Ctrl-C stops)")
        if host in EVERY_INTERFACE:
            print("vbic-demo: warning: listening on every network interface: anyone on this network can open the app")
            print(f"vbic-demo: students open {'  or  '.join(lan_urls(port))}")
        while stop is None or not stop.is_set():  # in short sleeps: a Ctrl-C the kernel hands to another
            time.sleep(0.2)  # thread reaches Python's handler only when this (the main) thread runs again
    except KeyboardInterrupt:
        pass
    finally:
        if app is not None:
            app.close()
    return 0
