"""The input gate's hold on viser's websocket layer: its raw connections and its control registries.

viser (1.1) has no public hook before its handlers read a tab's messages, nor a public table of a
scope's controls and gizmos by id; ``server/wire.py`` builds the origin check and the message boundary
on these few functions.

Private viser names used here: ``_websock_server`` (``on_client_connect``, ``_live_connections``),
``_gui_input_handle_from_uuid``, ``_handle_from_transform_controls_name``, ``_impl`` (``uuid``,
``removed``), ``_websock_connection``; and viser's use of ``websockets.asyncio.server`` (its ``Server``,
whose connection handler closes over the ``_websock_server``, and that server's ``process_request``).
"""

from __future__ import annotations

import gc
import http
from collections.abc import Awaitable, Callable
from typing import Any

import viser
import websockets.asyncio.server as ws_server

from .messages import vm

__all__ = ["connection", "control", "gizmo", "http_server", "on_http_request", "on_raw_connect", "show_value"]

PRIVATE = (
    "_websock_server",
    "_live_connections",
    "_gui_input_handle_from_uuid",
    "_handle_from_transform_controls_name",
    "_impl",
    "_websock_connection",
    "websockets.asyncio.server.Server",
)


def on_raw_connect(server: viser.ViserServer, callback: Callable[[Any], Awaitable[None]]) -> None:
    """``callback(conn)`` on viser's loop after a websocket's handshake, before viser reads from it."""
    server._websock_server.on_client_connect(callback)


def http_server(server: viser.ViserServer) -> ws_server.Server | None:
    """The websockets server that answers ``server``'s HTTP requests and upgrades (None: not found).

    viser keeps it in a local of its server thread; it is the one ``websockets`` ``Server`` whose
    connection handler closes over this viser server's ``_websock_server`` (found once, at start-up).
    """
    own = server._websock_server
    for obj in gc.get_objects():
        if isinstance(obj, ws_server.Server):
            for cell in getattr(obj.handler, "__closure__", None) or ():
                try:
                    if cell.cell_contents is own:
                        return obj
                except ValueError:  # (an empty cell)
                    continue
    return None


def on_http_request(server: viser.ViserServer, refusal: Callable[[Any], str | None]) -> bool:
    """Before viser answers any HTTP request (a file or the websocket upgrade), ``refusal(headers)``:
    a reason refuses it with 403 and that reason as the body. False if viser's server was not found."""
    found = http_server(server)
    if found is None:
        return False
    viser_answer = found.process_request

    def process_request(conn: ws_server.ServerConnection, request) -> Any:
        reason = refusal(request.headers)
        if reason is not None:
            return conn.respond(http.HTTPStatus.FORBIDDEN, reason + "\n")
        return viser_answer(conn, request) if viser_answer is not None else None

    found.process_request = process_request
    return True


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
