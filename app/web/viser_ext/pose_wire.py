"""Scene-node poses and props, and chart data, queued without viser's per-assignment checks: the
30-tab publishing cost.

In viser 1.1 ``handle.position = p`` casts p through the handle's type hints, compares it with
the stored pose by ``np.allclose`` and queues a ``SetPositionMessage``: ~40 µs, of which the
message is ~8. A prop (a polyline's ``points``, a chart's ``data``) goes through the same cast,
recursively over a tuple of arrays: with the GIL held, a quarter of the publishing thread's time
at 30 tabs (py-spy --gil: 49 of its 207 samples in viser's setter, 13 of them in the recursive
cast, for the force arrow, the spring, the trails and the charts). ``scene.draw`` and the live
plots have already skipped what did not change and build their values in the wire's own types
(float32 segments, float64 columns, 3-tuples), so this module sends the message itself,
updating the stored value as viser's setter would (what ``handle.<attribute>`` reads back
stays true). Only this module touches viser's private scene and GUI API (and its message
buffers' wake-up, ``wake_on_loop_only``), and ``frame_channel`` its wire: a frame drawn in a
``LoopWakeups`` block is collected there and written to its tab in one websocket message.

Without viser's contract (``contract.fast()`` False) every function here takes viser's public
setter instead (``handle.position = …``, ``handle.content = …``), and nothing is deferred.

Private viser names used here: ``viser._messages``, ``_impl`` (``name``, ``api``, ``props``,
``removed``, ``position``, ``wxyz``, ``uuid``, ``gui_api``), ``_queue_scene_message``, ``_owner_id``,
``_websock_interface`` (its message buffer: ``message_event``, ``event_loop``, ``atomic_start``,
``buffer_lock``, ``atomic_counter``), ``_markdown``, ``_content``, the ``message_event.__class__`` swap.
"""

from __future__ import annotations

import asyncio
import functools
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager, nullcontext

import numpy as np

from . import contract, frame_channel
from .messages import vm

__all__ = [
    "LoopWakeups",
    "PRIVATE",
    "WAKEUPS",
    "event_loop",
    "markdown_shown",
    "message_buffer",
    "pose_message",
    "queue_scene",
    "send_chart_data",
    "send_markdown",
    "send_pose",
    "send_prop",
    "show_pose",
    "wake_on_loop_only",
]

PRIVATE = (
    "viser._messages",
    "_impl",
    "_queue_scene_message",
    "_owner_id",
    "_websock_interface",
    "_markdown",
    "_content",
    "message_event.__class__",
)

_MESSAGES = {"position": vm.SetPositionMessage, "wxyz": vm.SetOrientationMessage}


def pose_message(attribute: str, name: str, value: tuple[float, ...]):
    """viser's message setting node ``name``'s "position" or "wxyz" to ``value`` (plain floats), with its
    wire form built directly: viser's generic ``as_serializable_dict`` walks the message's type hints
    field by field, ~8 µs a message on its event loop at 30 tabs (6 % of a core), for a dict of a name,
    a tuple of floats and the owner (``tests/test_pose_wire.py`` checks both give the same dict)."""
    message = _MESSAGES[attribute](name, value)
    message.as_serializable_dict = functools.partial(_pose_dict, message, attribute)
    return message


def _pose_dict(message, attribute: str, binary_buffers=None) -> dict:
    return {
        "name": message.name,
        attribute: getattr(message, attribute),
        "owner": message.owner,
        "type": _TYPES[attribute],
    }


_TYPES = {attribute: cls.__name__ for attribute, cls in _MESSAGES.items()}


def send_pose(handle, attribute: str, value: tuple[float, ...]) -> None:
    """``handle.<attribute> = value`` for "position" (x, y, z) or "wxyz" (a unit quaternion)."""
    if not contract.fast():
        setattr(handle, attribute, value)
        return
    impl = handle._impl
    getattr(impl, attribute)[:] = value
    queue_scene(impl, pose_message(attribute, impl.name, value))


def show_pose(handle, attribute: str, value: tuple[float, ...]) -> None:
    """Move the page's copy of a node the user drags (the LED's handle), leaving the handle's stored
    pose to viser's loop. viser stores a drag's position in the handle and then runs the handle's
    callbacks, which read it back; a frame from our thread that wrote the handle in between made the
    callback read the LED's old position, and the drag was lost (1 run of the suite in 6, under
    load). Running our writes on the loop instead cost a wake-up of it per tab and frame (a tenth of
    the publishing thread at 30 tabs); the caller keeps what it last showed (``scene.place_gizmo``).
    Without the contract it is viser's setter (the drag may then be lost, as it was)."""
    if not contract.fast():
        setattr(handle, attribute, value)
        return
    impl = handle._impl
    if not impl.removed:
        queue_scene(impl, pose_message(attribute, impl.name, value))


def send_prop(handle, attribute: str, value) -> None:
    """``handle.<attribute> = value`` for a scene node's prop, ``value`` already of the prop's type
    (an array of its dtype and shape, a tuple of floats). The stored copy is the node's own: the
    queued array may still be serializing when a later frame replaces it."""
    if not contract.fast():
        setattr(handle, attribute, value)
        return
    impl = handle._impl
    if impl.removed:
        return
    setattr(impl.props, attribute, value.copy() if isinstance(value, np.ndarray) else value)
    message = vm.SceneNodeUpdateMessage(impl.name, {attribute: value})
    message.as_serializable_dict = functools.partial(_prop_dict, message)
    queue_scene(impl, message)


def queue_scene(impl, message) -> None:
    """``impl.api._queue_scene_message(message)`` (stamped with the scene's owner, as there), into the
    frame being drawn if there is one (``frame_channel``)."""
    api = impl.api
    frame = frame_channel.collected_for(api)
    if frame is None:
        api._queue_scene_message(message)
    else:
        message.owner = api._owner_id
        frame.append((impl, message))


def markdown_shown(handle) -> str:
    """The text a markdown handle's page shows (its prop), whichever way it was set."""
    return handle._impl.props._markdown


def _queue_gui(impl, message) -> None:
    """``impl``'s GUI API queues ``message``, into the frame being drawn if there is one."""
    frame = frame_channel.collected_for(impl.gui_api)
    if frame is None:
        impl.gui_api._websock_interface.queue_message(message)
    else:
        frame.append((impl, message))


def _prop_dict(message, binary_buffers=None) -> dict:
    """A prop update's wire form, as viser's serializer writes it: an array's bytes go to
    ``binary_buffers`` (a placeholder naming their index and dtype in the dict), a tuple as it is."""
    updates = {}
    for key, value in message.updates.items():
        if isinstance(value, np.ndarray):
            data = value.data if value.flags.c_contiguous else value.copy().data
            if binary_buffers is not None:
                binary_buffers.append(data)
                data = {"__binary_index": len(binary_buffers) - 1, "dtype": value.dtype.str}
            value = data
        updates[key] = value
    return {"name": message.name, "updates": updates, "owner": message.owner, "type": "SceneNodeUpdateMessage"}


def send_chart_data(handle, data: tuple[np.ndarray, ...]) -> None:
    """``uplot_handle.data = data``, ``data`` a tuple of contiguous float64 arrays (x, then each series)."""
    if not contract.fast():
        handle.data = data
        return
    impl = handle._impl
    if impl.removed:
        return
    impl.props.data = data
    _queue_gui(impl, vm.GuiUpdateMessage(impl.uuid, {"data": data}))


def send_markdown(handle, content: str) -> None:
    """``markdown_handle.content = content`` for a text with no images (the status line, the read-out,
    4 and 1 times a second per tab): viser's setter also rewrites image links (a regex) and casts
    the prop, 3x the message. Unchanged text is not sent again, as there."""
    if not contract.fast():
        handle.content = content
        return
    impl = handle._impl
    if impl.removed:
        return
    object.__setattr__(handle, "_content", content)
    if impl.props._markdown != content:
        impl.props._markdown = content
        _queue_gui(impl, vm.GuiUpdateMessage(impl.uuid, {"_markdown": content}))


class _LoopOnlyEvent(asyncio.Event):
    """A message buffer's wake-up event that only viser's event loop sets (see ``wake_on_loop_only``)."""

    _owner: asyncio.AbstractEventLoop

    def set(self) -> None:
        if asyncio._get_running_loop() is self._owner:
            super().set()


def wake_on_loop_only(*apis) -> None:
    """Make the buffers behind ``apis`` (scene or GUI APIs of a client or of the server) safe to push
    to from any thread. viser 1.1's push sets its buffer's ``asyncio.Event`` from the pushing thread
    (ours: the scheduler, a connect callback), iterating the event's waiters while viser's loop may
    be adding one: ``RuntimeError: deque mutated during iteration`` (3 of 15 thirty-tab benches; at 60
    a tab got no session at all), leaving the event set and its sender asleep for good. Every push
    also sets the event on viser's loop (``call_soon_threadsafe``, at once or when its atomic block
    ends), so the other thread's set is redundant: here it does nothing, and only the loop wakes.
    Without the contract: nothing (viser's own event, its race included)."""
    if not contract.fast():
        return
    buffers = {id(b): b for b in map(message_buffer, apis)}
    for buffer in buffers.values():
        event = buffer.message_event
        if type(event) is asyncio.Event:  # (not yet made loop-only)
            event._owner = buffer.event_loop
            event.__class__ = _LoopOnlyEvent


def event_loop(api) -> asyncio.AbstractEventLoop:
    """viser's event loop behind ``api`` (a scene or GUI API): where it reads inputs and sends frames."""
    return message_buffer(api).event_loop


def message_buffer(api):
    """The message buffer behind ``api`` (a scene or GUI API of a client, or of the server)."""
    return api._websock_interface.get_message_buffer()


class LoopWakeups:
    """One wake-up of viser's event loop for the frames of several tabs, each frame sent in one piece.

    viser 1.1 ends an atomic block by waking its loop (``call_soon_threadsafe``: a byte written to its
    self-pipe, and the loop thread woken), once per tab and frame. Here a block's end only notes its
    buffer and the frame collected in it (``frame_channel``: a tab's own, not a ``--shared`` view's);
    ``wake`` asks the loop once to deliver every noted frame (one websocket message each, or behind
    what viser holds for that tab) and to set every noted buffer's event. The caller decides when
    (``Scheduler.later``: LATER_S after the first frame that asked)."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._buffers: dict[int, object] = {}  # id → a message buffer whose block ended since the last wake
        self._frames: dict[int, tuple] = {}  # id of a buffer → (its route, [frame, …]) not yet delivered

    @contextmanager
    def atomic(self, api, later: Callable[[Callable[[], None]], None]) -> Iterator[None]:
        """``api``'s atomic block (a client's or the server's scene API), its wake-up left to ``later(self.wake)``."""
        to = frame_channel.route(api)
        buffer = message_buffer(api) if to is None else to.buffer
        own = to is not None and frame_channel.collected_for(api) is None  # (nested: the outer block's frame)
        frame: list = []
        buffer.atomic_start()
        try:
            with frame_channel.collecting(to, frame) if own else nullcontext():
                yield
        finally:
            with buffer.buffer_lock:
                buffer.atomic_counter -= 1
                ended = buffer.atomic_counter == 0
            with self._lock:
                if frame:  # (delivered even if another thread's block is open: then behind it, in viser's order)
                    self._frames.setdefault(id(buffer), (to, []))[1].append(frame)
                if ended:
                    self._buffers[id(buffer)] = buffer
            if ended or frame:
                later(self.wake)

    def wake(self) -> None:
        """Deliver every frame and wake every buffer noted since the last call (one call per event loop)."""
        with self._lock:
            buffers, self._buffers = list(self._buffers.values()), {}
            frames, self._frames = list(self._frames.values()), {}
        loops: dict[int, tuple[list, list]] = {}
        for buffer in buffers:
            loops.setdefault(id(buffer.event_loop), ([], []))[0].append(buffer)
        for to, pending in frames:
            loops.setdefault(id(to.buffer.event_loop), ([], []))[1].append((to, pending))
        for group, routed in loops.values():
            _wake(group, routed)

    def wake_now(self, api) -> None:
        """Deliver ``api``'s frames and wake its buffer at once, alone (an input's frame): it goes out
        before the frames noted for the next ``wake``, which would otherwise go first, one after the
        other (at 30 tabs up to ~30 windows on the loop before it)."""
        buffer = message_buffer(api)
        with self._lock:
            self._buffers.pop(id(buffer), None)
            routed = self._frames.pop(id(buffer), None)
        _wake([buffer], [routed] if routed else [])


def _wake(buffers: list, routed: list) -> None:
    """On viser's loop (that of ``buffers`` and of the routes), in one call: deliver the routed frames,
    then set the buffers' events."""
    loop = buffers[0].event_loop if buffers else routed[0][0].buffer.event_loop
    try:
        loop.call_soon_threadsafe(_deliver_and_set, buffers, routed)
    except RuntimeError:  # the loop is closed (shutdown): nothing to wake
        pass


def _deliver_and_set(buffers: list, routed: list) -> None:
    for to, frames in routed:
        frame_channel.deliver(to, frames)
    for buffer in buffers:
        buffer.message_event.set()


WAKEUPS = LoopWakeups()  # the process's: every session's frames
