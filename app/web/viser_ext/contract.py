"""What the app assumes of viser's internals, checked against the installed viser: one clause per name.

The fast publishing path (``pose_wire``, ``frame_channel``) and the input gate (``gate``) use viser's
private names. Each name has a clause here: a check run at start-up against the live server
(``settle``) and by ``tests/test_viser_contract.py``, failing with ``ContractBroken`` naming the name.
If any clause fails, ``settle`` says so in one line on stderr and the app serves through viser's
public API only (``fast()`` is False): handle setters, ``atomic()``, ``flush()``; no frame channel,
no loop-only wake-up, no origin check or input gate in front of viser (they have no public hook).

Private viser names used here: every clause's name (this module only reads them).
"""

from __future__ import annotations

import asyncio
import dataclasses
import inspect
import sys
from collections.abc import Callable
from typing import NamedTuple

import numpy as np
import viser

__all__ = ["CLAUSES", "Clause", "ContractBroken", "Probe", "broken", "fast", "probe", "settle"]

TESTED = "1.1.1"  # the viser release the clauses were written against (also run on 1.1.0: docs/architecture.md)


class ContractBroken(AssertionError):
    """The installed viser does not have a private name the app uses (the message starts with it)."""


class Probe(NamedTuple):
    """A server and one handle of each kind the app writes past viser's setters."""

    server: viser.ViserServer
    node: viser.SceneNodeHandle  # a frame
    gizmo: viser.TransformControlsHandle
    markdown: viser.GuiMarkdownHandle
    slider: viser.GuiSliderHandle


PROBE = "/vbic-contract-probe"


def probe(server: viser.ViserServer) -> Probe:
    """Probe handles on ``server`` (remove them with ``remove_probe``)."""
    return Probe(
        server,
        server.scene.add_frame(PROBE + "/node", show_axes=False, visible=False),
        server.scene.add_transform_controls(PROBE + "/gizmo", visible=False),
        server.gui.add_markdown("", visible=False),
        server.gui.add_slider("probe", 0.0, 1.0, 0.1, 0.5, visible=False),
    )


def remove_probe(p: Probe) -> None:
    for handle in (p.node, p.gizmo, p.markdown, p.slider):
        handle.remove()


def _need(name: str, condition: bool, what: str) -> None:
    if not condition:
        raise ContractBroken(f"{name}: {what}")


def _attr(name: str, obj, attribute: str):
    _need(name, hasattr(obj, attribute), f"{type(obj).__name__} has no {attribute}")
    return getattr(obj, attribute)


def _messages(p: Probe) -> None:
    name = "viser._messages"
    try:
        from viser import _messages as vm
        from viser.infra._messages import Message
    except ImportError as err:
        raise ContractBroken(f"{name}: {err}") from None
    for cls in (
        "SetPositionMessage",
        "SetOrientationMessage",
        "SceneNodeUpdateMessage",
        "GuiUpdateMessage",
        "ViewerCameraMessage",
        "ScenePointerMessage",
        "TransformControlsUpdateMessage",
        "TransformControlsDragStartMessage",
        "TransformControlsDragEndMessage",
        "GuiButtonHoldMessage",
        "SceneNodeClickMessage",
        "GetRenderResponseMessage",
        "RunJavascriptMessage",
    ):
        _need(name, isinstance(getattr(vm, cls, None), type), f"no message class {cls}")
    message = vm.SetPositionMessage("/n", (1.0, 2.0, 3.0))
    message.owner = "7"
    wire = Message.as_serializable_dict(message, [])
    _need(name, wire == {"name": "/n", "position": (1.0, 2.0, 3.0), "owner": "7", "type": "SetPositionMessage"}, wire)
    update = vm.SceneNodeUpdateMessage("/n", {"points": np.zeros(3)})
    _need(name, update.name == "/n" and isinstance(update.updates, dict), "SceneNodeUpdateMessage(name, updates)")
    _need(name, vm.GuiUpdateMessage("u", {"value": 1}).uuid == "u", "GuiUpdateMessage(uuid, updates)")


def _aligned_buffers(p: Probe) -> None:
    name = "viser.infra._infra._append_aligned_buffers"
    try:
        from viser.infra._infra import _append_aligned_buffers
    except ImportError as err:
        raise ContractBroken(f"{name}: {err}") from None
    parts: list = [b"x" * 3]
    _append_aligned_buffers(parts, [memoryview(b"ab")], 3)
    _need(name, b"".join(parts) == b"xxx" + b"\0" * 5 + b"ab", "the buffers 8-byte aligned behind the header")


def _impl(p: Probe) -> None:
    name = "_impl"
    node = _attr(name, p.node, "_impl")
    for attribute in ("name", "api", "props", "removed", "position", "wxyz"):
        _attr(name, node, attribute)
    _need(name, isinstance(node.position, np.ndarray) and node.name == PROBE + "/node", "a node's state")
    gui = _attr(name, p.markdown, "_impl")
    for attribute in ("uuid", "gui_api", "props", "removed"):
        _attr(name, gui, attribute)


def _queue_scene_message(p: Probe) -> None:
    _need("_queue_scene_message", callable(getattr(p.node._impl.api, "_queue_scene_message", None)), "not callable")


def _owner(p: Probe) -> None:
    _need("_owner", getattr(p.server.scene, "_owner", None) is p.server, "the server's scene API names its owner")


def _owner_id(p: Probe) -> None:
    _need("_owner_id", isinstance(getattr(p.server.scene, "_owner_id", None), str), "a scene API's owner id")


def _websock_interface(p: Probe) -> None:
    name = "_websock_interface"
    for api in (p.server.scene, p.server.gui):
        interface = _attr(name, api, "_websock_interface")
        _need(name, callable(getattr(interface, "queue_message", None)), "no queue_message")
        buffer = _attr(name, interface, "get_message_buffer")()
        fields = {f.name for f in dataclasses.fields(buffer)} if dataclasses.is_dataclass(buffer) else set()
        for field in ("message_event", "message_counter", "buffer_lock", "atomic_counter", "generator_cursors"):
            _need(name, field in fields, f"its message buffer has no field {field}")
        for attribute in ("event_loop", "done", "atomic_start"):
            _attr(name, buffer, attribute)


def _record_handles(p: Probe) -> None:
    _attr("_record_handles", p.server.scene._websock_interface, "_record_handles")


def _event_swap(p: Probe) -> None:
    name = "message_event.__class__"
    event = p.server.scene._websock_interface.get_message_buffer().message_event
    _need(name, type(event) in (asyncio.Event,) or issubclass(type(event), asyncio.Event), "an asyncio.Event")
    _need(name, "__slots__" not in vars(asyncio.Event), "asyncio.Event's class can be swapped")


def _client_handle(name: str) -> Callable[[Probe], None]:
    def check(p: Probe) -> None:
        _need(name, name in viser.ClientHandle.__init__.__code__.co_names, "ClientHandle.__init__ does not set it")

    return check


def _websock_server(p: Probe) -> None:
    name = "_websock_server"
    server = _attr(name, p.server, "_websock_server")
    for method in ("on_client_connect", "flush_client"):
        _need(name, callable(getattr(server, method, None)), f"no {method}")


def _live_connections(p: Probe) -> None:
    _need("_live_connections", isinstance(getattr(p.server._websock_server, "_live_connections", None), dict), "dict")


def _websockets_serve(p: Probe) -> None:
    name = "websockets.asyncio.server.serve"
    try:
        source = inspect.getsource(viser.infra.WebsockServer._background_worker)
    except (AttributeError, OSError, TypeError) as err:
        raise ContractBroken(f"{name}: viser's server thread cannot be read ({err})") from None
    _need(name, "websockets.asyncio.server.serve(" in source, "viser no longer starts its server with it")
    _need(name, "process_request=" in source, "viser no longer passes it a process_request")


def _gui_input_handle_from_uuid(p: Probe) -> None:
    name = "_gui_input_handle_from_uuid"
    table = _attr(name, p.server.gui, name)
    _need(name, table.get(p.slider._impl.uuid) is p.slider, "a slider by its uuid")


def _handle_from_transform_controls_name(p: Probe) -> None:
    name = "_handle_from_transform_controls_name"
    table = _attr(name, p.server.scene, name)
    _need(name, table.get(PROBE + "/gizmo") is p.gizmo, "a gizmo by its name")


def _markdown(p: Probe) -> None:
    name = "_markdown"
    p.markdown.content = "probe"
    _need(name, getattr(p.markdown._impl.props, "_markdown", None) == "probe", "the markdown prop")


def _content(p: Probe) -> None:
    _need("_content", getattr(p.markdown, "_content", None) == p.markdown.content, "a markdown handle's text")


class Clause(NamedTuple):
    name: str  # the private name (or module) the app uses
    check: Callable[[Probe], None]  # raises ContractBroken naming it


CLAUSES = (
    Clause("viser._messages", _messages),
    Clause("viser.infra._infra._append_aligned_buffers", _aligned_buffers),
    Clause("_impl", _impl),
    Clause("_queue_scene_message", _queue_scene_message),
    Clause("_owner", _owner),
    Clause("_owner_id", _owner_id),
    Clause("_websock_interface", _websock_interface),
    Clause("_record_handles", _record_handles),
    Clause("message_event.__class__", _event_swap),
    Clause("_viser_server", _client_handle("_viser_server")),
    Clause("_websock_connection", _client_handle("_websock_connection")),
    Clause("_websock_server", _websock_server),
    Clause("_live_connections", _live_connections),
    Clause("websockets.asyncio.server.serve", _websockets_serve),
    Clause("_gui_input_handle_from_uuid", _gui_input_handle_from_uuid),
    Clause("_handle_from_transform_controls_name", _handle_from_transform_controls_name),
    Clause("_markdown", _markdown),
    Clause("_content", _content),
)


def broken(p: Probe, clauses=None) -> list[str]:
    """Every clause that does not hold, as its message (empty: the contract holds)."""
    problems = []
    for clause in CLAUSES if clauses is None else clauses:
        try:
            clause.check(p)
        except ContractBroken as err:
            problems.append(str(err))
        except Exception as err:  # a changed internal may fail in any way: the clause's name says where
            problems.append(f"{clause.name}: {type(err).__name__}: {err}")
    return problems


FAST = True  # what ``settle`` found (tests may set it: the public path on a good viser)


def fast() -> bool:
    """True while the installed viser keeps the contract (the private fast path is safe to use)."""
    return FAST


def settle(server: viser.ViserServer) -> list[str]:
    """Check the contract on ``server`` (before any tab connects) and choose the path; one line if broken."""
    global FAST
    p = probe(server)
    try:
        problems = broken(p)
    finally:
        remove_probe(p)
    FAST = not problems
    if problems:
        print(
            f"vbic-demo: viser {viser.__version__} differs from the tested {TESTED} ({problems[0]}): serving through "
            "viser's public API only (slower; no origin check or input gate: this machine only, a --host "
            "other than the loopback is refused)",
            file=sys.stderr,
        )
    return problems
