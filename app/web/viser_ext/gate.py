"""The input gate's hold on viser's websocket layer: its raw connections and its control registries.

viser (1.1) has no public hook before its handlers read a tab's messages, nor a public table of a
scope's controls and gizmos by id; ``server/wire.py`` builds the origin check and the message boundary
on these few functions.

Private viser names used here: ``_websock_server`` (``on_client_connect``, ``_live_connections``),
``_gui_input_handle_from_uuid``, ``_handle_from_transform_controls_name``, ``_impl`` (``uuid``,
``removed``), ``_websock_connection``.
"""

from __future__ import annotations

from collections.abc import Awaitable, Callable
from typing import Any

import viser

from .messages import vm

__all__ = ["connection", "control", "gizmo", "on_raw_connect", "show_value"]

PRIVATE = (
    "_websock_server",
    "_live_connections",
    "_gui_input_handle_from_uuid",
    "_handle_from_transform_controls_name",
    "_impl",
    "_websock_connection",
)


def on_raw_connect(server: viser.ViserServer, callback: Callable[[Any], Awaitable[None]]) -> None:
    """``callback(conn)`` on viser's loop after a websocket's handshake, before viser reads from it."""
    server._websock_server.on_client_connect(callback)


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
