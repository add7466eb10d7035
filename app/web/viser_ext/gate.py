"""The input gate's hold on viser's websocket layer: its raw connections and its control registries.

viser (1.1) has no public hook before its handlers read a tab's messages, nor a public table of a
scope's controls and gizmos by id; ``server/wire.py`` builds the origin check and the message boundary
on these few functions.

Private viser names used here: ``_websock_server`` (``on_client_connect``, ``_live_connections``),
``_gui_input_handle_from_uuid``, ``_handle_from_transform_controls_name``, ``_impl`` (``uuid``,
``removed``), ``_websock_connection``; and that viser starts its server with
``websockets.asyncio.server.serve(..., process_request=...)``.
"""

from __future__ import annotations

import contextlib
import http
from collections.abc import Awaitable, Callable
from typing import Any

import viser
import websockets.asyncio.server as ws_server

from .messages import vm

__all__ = ["connection", "control", "gizmo", "on_raw_connect", "requests_checked", "show_value"]

PRIVATE = (
    "_websock_server",
    "_live_connections",
    "_gui_input_handle_from_uuid",
    "_handle_from_transform_controls_name",
    "_impl",
    "_websock_connection",
    "websockets.asyncio.server.serve",
)


def on_raw_connect(server: viser.ViserServer, callback: Callable[[Any], Awaitable[None]]) -> None:
    """``callback(conn)`` on viser's loop after a websocket's handshake, before viser reads from it."""
    server._websock_server.on_client_connect(callback)


@contextlib.contextmanager
def requests_checked(refusal: Callable[[Any], str | None]):
    """While a viser server starts in this block, make every HTTP request it will answer (a file, or
    the websocket upgrade) go to ``refusal(headers)`` first: a reason refuses it with 403 and that
    reason as the body, before viser's own answer. Yields a list that holds True once installed.

    viser passes its file server to ``websockets.asyncio.server.serve(process_request=...)`` on its
    server thread, and its constructor waits until that server listens: for that call (and only
    while this block runs, in this process) ``serve`` gets the check in front of viser's answer.
    Installed before the server listens, so no request is ever answered unchecked.
    """
    installed: list[bool] = []
    original = ws_server.serve

    def serve(*args: Any, **kwargs: Any) -> Any:
        viser_answer = kwargs.get("process_request")

        def process_request(conn: ws_server.ServerConnection, request) -> Any:
            reason = refusal(request.headers)
            if reason is not None:
                return conn.respond(http.HTTPStatus.FORBIDDEN, reason + "\n")
            return viser_answer(conn, request) if viser_answer is not None else None

        kwargs["process_request"] = process_request
        installed.append(True)
        return original(*args, **kwargs)

    ws_server.serve = serve
    try:
        yield installed
    finally:
        ws_server.serve = original


def connection(server: viser.ViserServer, client_id: int):
    """The websockets connection of tab ``client_id`` (None once it left)."""
    return server._websock_server._live_connections.get(client_id)


def control(scope, uuid: str) -> Any | None:
    """The live GUI input of ``scope`` (a client or the server) with id ``uuid``, or None."""
    handle = scope.gui._gui_input_handle_from_uuid.get(uuid)
    return handle if handle is not None and not handle._impl.removed else None


def gizmo(scope, name: str) -> Any | None:
    """The transform controls of ``scope`` named ``name``, or None."""
    return scope.scene._handle_from_transform_controls_name.get(name)


def show_value(client: viser.ClientHandle, handle) -> None:
    """Send tab ``client`` the control's current value (its page may show the value it sent)."""
    client._websock_connection.queue_message(vm.GuiUpdateMessage(handle._impl.uuid, {"value": handle.value}))
