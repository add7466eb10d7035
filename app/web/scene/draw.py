"""A frame onto the scene's nodes: ``draw`` sets what changed since the last frame, nothing else.

The session calls ``draw`` inside its one atomic batch per frame (never per 1 ms step) with a
``SceneFrame``; each node's attribute is sent only when its value differs from the one it was last
given (``_put``), through ``pose_wire`` (viser's setter costs 5x the message). The LED's drag handle
is the exception: where the page shows it is ours (``place_gizmo``), what it stores is the user's.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from ..viser_ext.pose_wire import send_pose, send_prop, show_pose
from .arm_nodes import relative_pose
from .floor_labels import choose, obstacles
from .scene import FORCE_SCALE, GIZMO_SCALE, SceneFrame, SceneHandles, scene_point, segments

__all__ = ["draw", "gizmo_dragged", "place_gizmo", "spring_points"]


def _put(handles: SceneHandles, node, attribute: str, key, make=None) -> None:
    """``node.attribute = make() if make else key``, unless ``key`` equals what was last given: a frame
    sends only what changed (and does not build what did not: a trail's segments, the spring). Poses
    and props go through ``pose_wire`` (viser's setter costs 5x the message), so a value is of the
    prop's own type: float32 segments, a 3-tuple scale."""
    slot = (id(node), attribute)
    if handles.sent.get(slot) != key:
        handles.sent[slot] = key
        if attribute in ("position", "wxyz"):
            send_pose(node, attribute, key)
        else:
            send_prop(node, attribute, key if make is None else make())


def place_gizmo(handles: SceneHandles, point: tuple[float, float, float]) -> None:
    """Put the LED's drag handle at ``point`` on the page (the LED moved; the session placed it), unless
    it already shows there. Only the page's copy moves (``pose_wire.show_pose``): what the handle
    stores is the user's last drag, which viser's loop writes and the drag's callback reads."""
    if handles.sent.get(_GIZMO_SHOWN) != point:
        handles.sent[_GIZMO_SHOWN] = point
        show_pose(handles.gizmo, "position", point)


def gizmo_dragged(handles: SceneHandles) -> None:
    """The user moved the handle on the page: where it shows is no longer where we last put it."""
    handles.sent.pop(_GIZMO_SHOWN, None)


_GIZMO_SHOWN = ("gizmo", "shown")  # the ``sent`` slot of where the page shows the LED's handle


class _Same:
    """A ``_put`` key that equals another only if both hold the very same object: a trail window is a
    new array exactly when a sample arrived (``History.trails``), so it is sent again then only
    (comparing the arrays themselves, or their ends, cost more than the rest of a frame's trail)."""

    __slots__ = ("obj",)
    __hash__ = None

    def __init__(self, obj) -> None:
        self.obj = obj

    def __eq__(self, other) -> bool:
        return isinstance(other, _Same) and other.obj is self.obj


def spring_points(x_ee, x_obj, r: float, coils: int = 7, width: float = 0.012) -> np.ndarray:
    """A zigzag from the sphere's surface point X + r a to the LED (dX_o = X_r − r a, eq. 7), (N, dim);
    in 3-D it zigzags in the vertical plane through a (or the x-z plane when a is vertical)."""
    x_ee, x_obj = tuple(map(float, x_ee)), tuple(map(float, x_obj))
    x_r = tuple(o - e for o, e in zip(x_obj, x_ee))
    dist = math.sqrt(sum(c * c for c in x_r))
    a = tuple(c / dist for c in x_r) if dist > 0 else (1.0,) + (0.0,) * (len(x_ee) - 1)
    if len(a) == 2:
        side_dir = (-a[1], a[0])
    else:
        across = np.cross(a, (0.0, 0.0, 1.0))
        across = across if np.linalg.norm(across) > 1e-6 else np.cross(a, (1.0, 0.0, 0.0))
        side_dir = tuple(np.cross(across, a) / np.linalg.norm(across))
    start = np.array([e + r * c for e, c in zip(x_ee, a)])
    along, side = _zigzag(coils, width)
    return start + np.outer(along, np.subtract(x_obj, start)) + np.outer(side, side_dir)


@functools.cache
def _zigzag(coils: int, width: float) -> tuple[np.ndarray, np.ndarray]:
    """The spring's template: each vertex's fraction of the way (0 … 1) and its offset across, m (a
    straight lead at each end)."""
    along = np.linspace(0.0, 1.0, 2 * coils + 3)
    side = np.zeros_like(along)
    side[2:-2:2], side[3:-2:2] = width, -width
    along.flags.writeable = side.flags.writeable = False
    return along, side


def draw(handles: SceneHandles, frame: SceneFrame) -> None:
    """Move every node to the frame's state (call inside one ``atomic()`` block); what did not change
    since the last frame is not sent again (each link's pose relative to its parent: a joint's fixed
    offset once, its rotation per frame)."""
    world = {pose.name: pose for pose in frame.bodies}
    for pose in frame.bodies:
        body = handles.bodies.get(pose.name)
        if body is not None:
            position, wxyz = relative_pose(world.get(handles.body_parent.get(pose.name)), pose)
            _put(handles, body, "position", position)
            _put(handles, body, "wxyz", wxyz)
    _put(handles, handles.desired, "position", scene_point(frame.x_desired, 0.012))
    r = float(frame.r)
    for sphere, ring in ((handles.sphere, handles.ring), handles.inside):
        _put(handles, sphere, "scale", (r, r, r * float(handles.flatness)))
        _put(handles, ring, "scale", (r, r, r))
    if frame.acting != handles.last_inside[0]:
        _show_inside(handles, frame.acting)
        handles.last_inside[0] = frame.acting
    _put(handles, handles.led, "position", scene_point(frame.x_obj))
    if handles.ghost is not None:
        if frame.x_obj_seen is not None:
            _put(handles, handles.ghost, "position", scene_point(frame.x_obj_seen, 0.01))
        if handles.ghost.visible != (frame.x_obj_seen is not None):
            handles.ghost.visible = frame.x_obj_seen is not None
    if frame.gizmo_follows:
        place_gizmo(handles, scene_point(frame.x_obj))
    force = tuple(float(f) for f in frame.f_virtual)
    _show(handles.force, frame.inside and math.sqrt(sum(f * f for f in force)) > 1e-6)
    if handles.force.visible:
        start = scene_point(frame.x_ee, 0.06)
        end = tuple(c + FORCE_SCALE * f for c, f in zip(start, force)) + start[len(force) :]
        _put(handles, handles.force, "points", (start, end), lambda: np.array([[start, end]], np.float32))
    _put(handles, handles.trail_ee, "points", _Same(frame.trail_ee), lambda: segments(frame.trail_ee, 0.005))
    _put(handles, handles.trail_obj, "points", _Same(frame.trail_obj), lambda: segments(frame.trail_obj, 0.005))
    if handles.labels:
        _place_labels(handles, frame)
    _show(handles.spring, frame.acting)
    if frame.acting:
        spring = lambda: segments(spring_points(frame.x_ee, frame.x_obj, frame.r), 0.03)  # noqa: E731
        _put(handles, handles.spring, "points", (frame.x_ee, frame.x_obj, frame.r), spring)


def _place_labels(handles: SceneHandles, frame: SceneFrame) -> None:
    """Each floor label at its first place clear of the LED, its handle, the end-point and the paths
    (``floor_labels``), hidden if none is; only what changed is sent."""
    paths = (frame.trail_ee, frame.trail_obj) + (() if frame.keep_clear is None else (frame.keep_clear,))
    discs = obstacles(frame.x_obj, frame.x_ee, GIZMO_SCALE, paths)
    for label, handle, fixed in handles.labels:
        point = frame.x_desired if fixed is None else fixed
        place = choose(label, point, discs)
        _show(handle, place is not None)
        if place is not None:
            base = (0.0, 0.0) if fixed is None else fixed  # (X_d's label rides on X_d's marker)
            _put(handles, handle, "position", (base[0] + place.offset[0], base[1] + place.offset[1], 0.0))
            _put(handles, handle, "anchor", place.anchor)


def _show(node, visible: bool) -> None:
    """``node.visible = visible`` only if it changes (viser's setter casts and compares: 3 a frame)."""
    if node.visible != visible:
        node.visible = visible


def _show_inside(handles: SceneHandles, inside: bool) -> None:
    """The sphere orange with the object inside, blue without (its outline too, for a planar arm)."""
    outline = handles.flatness != 1.0  # (a planar arm's; a 3-D sphere shows its own)
    for (sphere, ring), shown in (((handles.sphere, handles.ring), not inside), (handles.inside, inside)):
        sphere.visible = shown
        ring.visible = shown and outline
