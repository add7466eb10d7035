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
import threading

import numpy as np
from viser import _messages as vm

_MESSAGES = {"position": vm.SetPositionMessage, "wxyz": vm.SetOrientationMessage}


def send_pose(handle, attribute: str, value: tuple[float, ...]) -> None:
    """``handle.<attribute> = value`` for "position" (x, y, z) or "wxyz" (a unit quaternion)."""
    impl = handle._impl
    getattr(impl, attribute)[:] = value
    impl.api._queue_scene_message(_MESSAGES[attribute](impl.name, value))


def _stands_at(handle, attribute: str, value: tuple[float, ...]) -> bool:
    """The handle's own stored pose is ``value`` (not a cache: others move it too)."""
    return tuple(float(c) for c in getattr(handle._impl, attribute)) == tuple(value)


def send_pose_if_moved(handle, attribute: str, value: tuple[float, ...]) -> bool:
    """``send_pose`` unless the handle already stands there (for a node that others move too, as the
    user's drag moves the LED's handle, compared with its own stored pose rather than a cache)."""
    if _stands_at(handle, attribute, value):
        return False
    send_pose(handle, attribute, value)
    return True


_PENDING: dict[int, dict] = {}  # id(viser's loop) → {(id(handle), attribute): (handle, attribute, value)}
_PENDING_LOCK = threading.Lock()


def send_pose_on_loop(handle, attribute: str, value: tuple[float, ...]) -> bool:
    """``send_pose_if_moved``, run on viser's event loop: for a handle the user drags. viser stores a
    drag's position in the handle and then, on its loop, runs the handle's callbacks, which read it
    back; a write from our thread in between (the GIL can pass at any bytecode) made the callback
    read the LED's old position, and the drag was lost (1 run of the suite in 6, under load). On
    the loop, our write comes before that store or after those callbacks. Writes wait in a table
    per loop that one callback empties (one wake-up of the loop for many tabs' writes, the newest
    value of each handle)."""
    if _stands_at(handle, attribute, value):
        return False
    loop = handle._impl.api._websock_interface.get_message_buffer().event_loop
    with _PENDING_LOCK:
        pending = _PENDING.setdefault(id(loop), {})
        wake = not pending
        pending[id(handle), attribute] = (handle, attribute, value)
    if wake:
        try:
            loop.call_soon_threadsafe(_write_pending, id(loop))
        except RuntimeError:  # the loop is closed: the server stopped
            with _PENDING_LOCK:
                _PENDING.pop(id(loop), None)
            return False
    return True


def _write_pending(loop_id: int) -> None:
    with _PENDING_LOCK:
        writes = list(_PENDING.pop(loop_id, {}).values())
    for handle, attribute, value in writes:
        if not handle._impl.removed:
            send_pose_if_moved(handle, attribute, value)


def send_prop(handle, attribute: str, value) -> None:
    """``handle.<attribute> = value`` for a scene node's prop, ``value`` already of the prop's type
    (an array of its dtype and shape, a tuple of floats). The stored copy is the node's own: the
    queued array may still be serializing when a later frame replaces it."""
    impl = handle._impl
    if impl.removed:
        return
    setattr(impl.props, attribute, value.copy() if isinstance(value, np.ndarray) else value)
    impl.api._queue_scene_message(vm.SceneNodeUpdateMessage(impl.name, {attribute: value}))


def send_chart_data(handle, data: tuple[np.ndarray, ...]) -> None:
    """``uplot_handle.data = data``, ``data`` a tuple of contiguous float64 arrays (x, then each series)."""
    impl = handle._impl
    if impl.removed:
        return
    impl.props.data = data
    impl.gui_api._websock_interface.queue_message(vm.GuiUpdateMessage(impl.uuid, {"data": data}))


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
    buffers = {id(b): b for b in (api._websock_interface.get_message_buffer() for api in apis)}
    for buffer in buffers.values():
        event = buffer.message_event
        if type(event) is asyncio.Event:  # (not yet made loop-only)
            event._owner = buffer.event_loop
            event.__class__ = _LoopOnlyEvent
