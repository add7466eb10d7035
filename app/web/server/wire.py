"""The adapter that puts hosts.py, origin.py and boundary.py in front of viser's websocket server.

viser (1.1) has no hook for them, so this is the smallest contained one: an async connect callback
on viser's websocket layer, which runs on viser's event loop after the handshake and before viser
reads the connection's first message. (The 403 for a foreign ``Host``, before the upgrade, is put in
front of viser's answer as its server starts: ``DemoServer``, ``gate.requests_checked``.) It

1. closes a connection from a foreign Origin, or Host if that 403 was not installed (code 1008, the
   reason says which and why);
2. wraps that connection's ``recv`` so each incoming frame is checked by ``boundary.check_frame``
   first: a refused frame never reaches viser's handlers, viser's handle state or a session;
   the sending tab gets one notification naming the control (at most one per control per
   ``NOTIFY_EVERY`` s, and a bounded number per tab: ``notices``), and its control is set back to
   the server's value;
3. paces that connection's reading and passes viser at most the newest message of each control
   once a client sends faster than a browser does (``input_pace``): a tab's inputs take a bounded
   share of viser's loop, which sends every tab's frames.

A connection that fails its opening handshake (a port scanner's bare connect and close, a health
check, a stray HTTP client) is the client's business: ``quiet_handshake_failures`` makes websockets
print one line for it (at most one per ``QUIET_EVERY`` s, with the count of the others) instead of
its 30-line traceback.

viser's private connection table and control registries are reached through ``viser_ext/gate.py``;
tests run this against viser's real server. Without viser's contract (``viser_ext/contract.py``) the
gate installs nothing: viser has no public hook for it.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import socket
import sys
import threading
import time
from typing import Any

import msgspec
import viser

from ...colours import NOTICE_WARNING
from ..viser_ext import contract, gate
from .boundary import MAX_FRAME_BYTES, Refusal, check_frame
from .hosts import ServerNames
from .input_pace import INPUTS_PER_S, READS_PER_S, Pace, Stash
from .notices import Notices
from .origin import origin_refusal

__all__ = ["ClientGate", "POLICY_VIOLATION", "QUIET_EVERY", "RECEIVE_BUFFER", "quiet_handshake_failures"]

POLICY_VIOLATION = 1008  # websocket close code
RECEIVE_BUFFER = 64 * 1024  # bytes of a connection's socket receive buffer (the kernel allows twice that)
QUIET_EVERY = 60.0  # s between two lines about connections that failed their opening handshake


class _QuietHandshakes(logging.Filter):
    """websockets' "opening handshake failed" (with a traceback) as one line on stderr, at most one per
    ``QUIET_EVERY`` s; every other record passes unchanged."""

    def __init__(self) -> None:
        super().__init__()
        self._lock = threading.Lock()
        self._last = -QUIET_EVERY
        self._unsaid = 0

    def filter(self, record: logging.LogRecord) -> bool:
        if record.getMessage() != "opening handshake failed":
            return True
        error = record.exc_info[1] if record.exc_info else None
        with self._lock:
            now = time.monotonic()
            if now - self._last < QUIET_EVERY:
                self._unsaid += 1
                return False
            self._last, others, self._unsaid = now, self._unsaid, 0
        why = f": {error}" if error is not None and str(error) else ""
        more = f" ({others} more since the last line)" if others else ""
        print(f"vbic-demo: a connection closed without a valid request{why}{more}", file=sys.stderr)
        return False


_QUIET = _QuietHandshakes()


def quiet_handshake_failures() -> None:
    """Install the one-line report of failed handshakes on websockets' server logger (idempotent)."""
    logger = logging.getLogger("websockets.server")
    if _QUIET not in logger.filters:
        logger.addFilter(_QUIET)


class _Targets:
    """The controls and gizmos a tab can reach: its own (per-tab sessions) and the server's (--shared)."""

    def __init__(self, server: viser.ViserServer, client_id: int) -> None:
        self.server, self.client_id = server, client_id

    def _scopes(self) -> list[Any]:
        client = self.server.get_clients().get(self.client_id)
        return [client, self.server] if client is not None else [self.server]

    def control(self, uuid: str) -> Any | None:
        for scope in self._scopes():
            if (handle := gate.control(scope, uuid)) is not None:
                return handle
        return None

    def gizmo(self, name: str) -> Any | None:
        for scope in self._scopes():
            if (handle := gate.gizmo(scope, name)) is not None:
                return handle
        return None


class ClientGate:
    """Origin check and message boundary for every connection of one viser server."""

    def __init__(
        self, server: viser.ViserServer, allowed_origins: frozenset = frozenset(), names: ServerNames | None = None
    ) -> None:
        self.server, self.allowed = server, allowed_origins
        self.names = names or ServerNames("127.0.0.1", allowed_origins)  # (its 403: ``DemoServer``)
        self.refused: list[Refusal] = []  # every refusal, for tests and the log of a session
        self.closed_origins: list[str] = []
        self.notices = Notices()  # which refusals a tab is told of (per tab, bounded)
        if contract.fast():
            gate.on_raw_connect(server, self._admit)
            server.on_client_disconnect(self._forget)

    @property
    def refused_hosts(self) -> list[str]:
        """The last requests refused for their Host (with 403 before the upgrade, or closed after it)."""
        return self.names.refused

    async def _admit(self, conn) -> None:
        ws = gate.connection(self.server, conn.client_id)
        if ws is None:
            return
        headers = ws.request.headers if ws.request is not None else {}
        reason = self.names.request_refusal(headers) or origin_refusal(
            headers.get("Origin"), headers.get("Host"), self.allowed
        )
        if reason is not None:
            self.closed_origins.append(reason)
            await ws.close(POLICY_VIOLATION, reason.encode()[:123].decode(errors="ignore"))
            return
        # viser lets a frame be 50 MiB (its get_render); a tab's messages are under MAX_FRAME_BYTES, so the
        # parser refuses a larger one from its length header (close 1009) instead of reading it whole.
        if getattr(ws, "protocol", None) is not None and hasattr(ws.protocol, "max_message_size"):
            ws.protocol.max_message_size = MAX_FRAME_BYTES
        # What a client sent ahead of its turn waits in the kernel (see input_pace): a small receive buffer
        # keeps that backlog to what is read in a fraction of a second (a browser's messages are < 1 KiB).
        sock = ws.transport.get_extra_info("socket") if ws.transport is not None else None
        if sock is not None:
            with contextlib.suppress(OSError):
                sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, RECEIVE_BUFFER)
        ws.recv = self._checked_recv(ws.recv, conn.client_id)

    def _checked_recv(self, recv, client_id: int):
        targets = _Targets(self.server, client_id)
        reads, inputs, stash = Pace(READS_PER_S), Pace(INPUTS_PER_S), Stash()

        async def checked(*args, **kwargs):
            while True:
                if stash and inputs.wait() == 0.0:  # a message that waited: its turn (oldest first)
                    inputs.take()
                    return stash.pop()
                try:  # (with messages waiting, only until the next one's turn; recv may be cancelled)
                    raw = await asyncio.wait_for(recv(*args, **kwargs), inputs.wait() if stash else None)
                except TimeoutError:
                    continue
                reads.take()
                if (wait := reads.wait()) > 0.0:
                    await asyncio.sleep(wait)  # (this connection's reading only: the others go on)
                try:
                    refusal = check_frame(raw, targets)
                except Exception as err:  # a bug in a check must not close the tab: refuse, say which
                    refusal = Refusal("message", f"could not be checked ({type(err).__name__}: {err})")
                if refusal is not None:
                    self._refuse(client_id, refusal, raw, targets)
                elif stash or inputs.wait() > 0.0:  # (behind those waiting: the order of the newest)
                    stash.put(raw)
                else:
                    inputs.take()
                    return raw

        return checked

    def _refuse(self, client_id: int, refusal: Refusal, raw: object, targets: _Targets) -> None:
        self.refused.append(refusal)
        del self.refused[:-1000]
        if not refusal.tell:
            return
        client = self.server.get_clients().get(client_id)
        if client is None:
            return
        self._restore(client, raw, targets)
        if self.notices.tell(client_id, refusal.control):
            client.add_notification(
                "Input refused", f"{refusal}. Nothing was changed.", auto_close_seconds=6.0, color=NOTICE_WARNING
            )

    @staticmethod
    def _restore(client: viser.ClientHandle, raw: object, targets: _Targets) -> None:
        """Show the tab the control's value again (its page may display the value it sent)."""
        try:
            mapping = msgspec.msgpack.decode(raw)
            handle = targets.control(mapping["uuid"]) if mapping.get("type") == "GuiUpdateMessage" else None
        except Exception:
            return
        if handle is not None:
            gate.show_value(client, handle)

    async def _forget(self, client: viser.ClientHandle) -> None:  # on viser's event loop, as _refuse
        self.notices.forget(client.client_id)
