"""Scene-node poses queued without viser's per-assignment checks: the 30-tab publishing cost.

In viser 1.1 ``handle.position = p`` casts p through the handle's type hints, compares it with
the stored pose by ``np.allclose`` and queues a ``SetPositionMessage``: ~40 µs, of which the
message is ~8. A frame moves ~15 nodes per tab, 30 tabs 30 times a second, and ``scene.draw``
has already skipped what did not change; so it sends the pose message itself, updating the
node's stored pose as viser's setter would (what ``handle.position`` reads back stays true).
Only this module touches viser's private scene API.
"""

from __future__ import annotations

from viser import _messages as vm

_MESSAGES = {"position": vm.SetPositionMessage, "wxyz": vm.SetOrientationMessage}


def send_pose(handle, attribute: str, value: tuple[float, ...]) -> None:
    """``handle.<attribute> = value`` for "position" (x, y, z) or "wxyz" (a unit quaternion)."""
    impl = handle._impl
    getattr(impl, attribute)[:] = value
    impl.api._queue_scene_message(_MESSAGES[attribute](impl.name, value))


def send_pose_if_moved(handle, attribute: str, value: tuple[float, ...]) -> bool:
    """``send_pose`` unless the handle already stands there (for a node that others move too, as the
    user's drag moves the LED's handle, compared with its own stored pose rather than a cache)."""
    if tuple(float(c) for c in getattr(handle._impl, attribute)) == tuple(value):
        return False
    send_pose(handle, attribute, value)
    return True
