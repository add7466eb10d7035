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
buffers' wake-up, ``wake_on_loop_only``).
"""

from __future__ import annotations

import asyncio
import functools
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager

import numpy as np
from viser import _messages as vm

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
    impl = handle._impl
    getattr(impl, attribute)[:] = value
    impl.api._queue_scene_message(pose_message(attribute, impl.name, value))


def show_pose(handle, attribute: str, value: tuple[float, ...]) -> None:
    """Move the page's copy of a node the user drags (the LED's handle), leaving the handle's stored
    pose to viser's loop. viser stores a drag's position in the handle and then runs the handle's
    callbacks, which read it back; a frame from our thread that wrote the handle in between made the
    callback read the LED's old position, and the drag was lost (1 run of the suite in 6, under
    load). Running our writes on the loop instead cost a wake-up of it per tab and frame (a tenth of
    the publishing thread at 30 tabs); the caller keeps what it last showed (``scene.place_gizmo``)."""
    impl = handle._impl
    if not impl.removed:
        impl.api._queue_scene_message(pose_message(attribute, impl.name, value))


def send_prop(handle, attribute: str, value) -> None:
    """``handle.<attribute> = value`` for a scene node's prop, ``value`` already of the prop's type
    (an array of its dtype and shape, a tuple of floats). The stored copy is the node's own: the
    queued array may still be serializing when a later frame replaces it."""
    impl = handle._impl
    if impl.removed:
        return
    setattr(impl.props, attribute, value.copy() if isinstance(value, np.ndarray) else value)
    message = vm.SceneNodeUpdateMessage(impl.name, {attribute: value})
    message.as_serializable_dict = functools.partial(_prop_dict, message)
    impl.api._queue_scene_message(message)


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
    impl = handle._impl
    if impl.removed:
        return
    impl.props.data = data
    impl.gui_api._websock_interface.queue_message(vm.GuiUpdateMessage(impl.uuid, {"data": data}))


def send_markdown(handle, content: str) -> None:
    """``markdown_handle.content = content`` for a text with no images (the status line, the read-out,
    4 and 1 times a second per tab): viser's setter also rewrites image links (a regex) and casts
    the prop, 3x the message. Unchanged text is not sent again, as there."""
    impl = handle._impl
    if impl.removed:
        return
    object.__setattr__(handle, "_content", content)
    if impl.props._markdown != content:
        impl.props._markdown = content
        impl.gui_api._websock_interface.queue_message(vm.GuiUpdateMessage(impl.uuid, {"_markdown": content}))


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
    ends), so the other thread's set is redundant: here it does nothing, and only the loop wakes."""
    buffers = {id(b): b for b in map(_buffer, apis)}
    for buffer in buffers.values():
        event = buffer.message_event
        if type(event) is asyncio.Event:  # (not yet made loop-only)
            event._owner = buffer.event_loop
            event.__class__ = _LoopOnlyEvent


def event_loop(api) -> asyncio.AbstractEventLoop:
    """viser's event loop behind ``api`` (a scene or GUI API): where it reads inputs and sends frames."""
    return _buffer(api).event_loop


def _buffer(api):
    """The message buffer behind ``api`` (a scene or GUI API of a client, or of the server)."""
    return api._websock_interface.get_message_buffer()


class LoopWakeups:
    """One wake-up of viser's event loop for the frames of several tabs.

    viser 1.1 ends an atomic block by waking its loop (``call_soon_threadsafe``: a byte written to its
    self-pipe, and the loop thread woken), once per tab and frame. Here a block's end only notes its
    buffer; ``wake`` sets every noted buffer's event in one call on the loop, which then sends each
    tab's window as before. The caller decides when (``Scheduler.later``: LATER_S after the first
    frame that asked)."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._buffers: dict[int, object] = {}  # id → a message buffer whose block ended since the last wake

    @contextmanager
    def atomic(self, api, later: Callable[[Callable[[], None]], None]) -> Iterator[None]:
        """``api``'s atomic block (a client's or the server's scene API), its wake-up left to ``later(self.wake)``."""
        buffer = _buffer(api)
        buffer.atomic_start()
        try:
            yield
        finally:
            with buffer.buffer_lock:
                buffer.atomic_counter -= 1
                ended = buffer.atomic_counter == 0
            if ended:
                with self._lock:
                    self._buffers[id(buffer)] = buffer
                later(self.wake)

    def wake(self) -> None:
        """Wake viser's loop for every buffer noted since the last call (one call per event loop)."""
        with self._lock:
            buffers, self._buffers = list(self._buffers.values()), {}
        loops: dict[int, list] = {}
        for buffer in buffers:
            loops.setdefault(id(buffer.event_loop), []).append(buffer)
        for group in loops.values():
            _wake(group)

    def wake_now(self, api) -> None:
        """Wake viser's loop at once for ``api``'s buffer alone (an input's frame): it goes out before
        the frames noted for the next ``wake``, which would otherwise be sent first, one after the other
        (at 30 tabs up to ~30 windows serialized on the loop before it)."""
        buffer = _buffer(api)
        with self._lock:
            self._buffers.pop(id(buffer), None)
        _wake([buffer])


def _wake(buffers: list) -> None:
    """Set the events of ``buffers`` (all on one event loop) in one call on that loop."""
    try:
        buffers[0].event_loop.call_soon_threadsafe(_set_events, buffers)
    except RuntimeError:  # the loop is closed (shutdown): nothing to wake
        pass


def _set_events(buffers: list) -> None:
    for buffer in buffers:
        buffer.message_event.set()


WAKEUPS = LoopWakeups()  # the process's: every session's frames
