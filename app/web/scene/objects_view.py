"""Objects 1 … n and the camera's line of sight in the scene, beside ``scene.py``'s LED (object 0).

Each extra object (``[[objects]]``) is a ball of its own colour (``colours.OBJECT_1`` …) and of its
radius, with its name; each object's own virtual force F_o,k is an arrow of its colour from the
end-point (``FORCE_SCALE`` m per N, as F_o's; the LED's is F_o − Σ_k≥1 F_o,k). With a
``[sensor] camera`` the camera is a dark ball labelled *camera*, and a line of sight runs from it to
every object: green to an object it sees, grey to one it does not; an object the camera does not
see is veiled pale (drawn faded) and labelled *hidden*. Each extra object has its own drag handle
(``/object_gizmo/k``, as the LED's: thin see-through arrows, the floor's box as its range), which
follows the object unless the object is dragged. Nodes are made once per preset and again when the
Objects folder adds or removes one (``build_objects``); ``draw_objects`` sends only what changed
(inside the frame's ``atomic()``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
import viser

from ... import colours
from ..viser_ext.pose_wire import send_pose, send_prop, show_pose
from .scene import FLOOR_REACHES, FORCE_SCALE, Grabs, drag_gizmo, scene_point

__all__ = ["COLOURS", "MAX_SHOWN", "ObjectShape", "ObjectsFrame", "ObjectsLayout", "ObjectsView", "build_objects",
           "draw_objects", "handle_dragged", "place_handle"]  # fmt: skip

COLOURS = (colours.OBJECT_1, colours.OBJECT_2, colours.OBJECT_3)  # objects 1, 2, 3
MAX_SHOWN = len(COLOURS)  # extra objects drawn (four objects in all)
_Z = 0.0  # a planar scene's objects lie on the floor, as the LED


@dataclass(frozen=True)
class ObjectShape:
    """What an extra object looks like: its radius, m, and its name."""

    radius: float
    name: str


@dataclass(frozen=True)
class CameraAt:
    """Where the camera is (world, m): all a replay draws of a ``line_of_sight.Sight``."""

    camera: tuple[float, ...]


@dataclass(frozen=True)
class ObjectsLayout:
    """The objects 1 … n and the camera a scene draws, without their motions (a replay's ``build_objects``
    takes it in place of a simulation: small and picklable)."""

    objects: tuple[ObjectShape, ...]
    sight: CameraAt | None

    @classmethod
    def of(cls, sim) -> ObjectsLayout:
        """``sim``'s (a ``Simulation`` or ``LinkedSimulation``) objects and camera as they are now."""
        shapes = tuple(ObjectShape(float(o.radius), o.name) for o in sim.objects)
        return cls(shapes, None if sim.sight is None else CameraAt(tuple(float(c) for c in sim.sight.camera)))


class ObjectsFrame(NamedTuple):
    """What ``draw_objects`` reads of a step sample: objects 1 … n (``ObjectSample``), object 0 seen, the
    total F_o (a replay keeps only this of a tab's sample)."""

    objects: tuple
    seen: bool
    f_virtual: tuple[float, ...]

    @classmethod
    def of(cls, sample) -> ObjectsFrame | None:
        return None if sample is None else cls(tuple(sample.objects), bool(sample.seen), tuple(sample.f_virtual))


@dataclass
class ObjectsView:
    """The nodes of one preset's extra objects, the veils and *hidden* labels (object 0 first), the
    per-object force arrows, and the camera with its lines of sight (None without a camera)."""

    balls: list = field(default_factory=list)
    veils: list = field(default_factory=list)
    hidden: list = field(default_factory=list)
    arrows: list = field(default_factory=list)
    camera: object = None
    sight: object = None
    camera_point: tuple | None = None
    gizmos: list = field(default_factory=list)  # objects 1 … n's drag handles
    nodes: list = field(default_factory=list)  # every node made here (removed on the next preset)
    sent: dict = field(default_factory=dict)


def build_objects(
    scene: viser.SceneApi, old: ObjectsView | None, sim, fresh: bool, on_drag=None, grabs: Grabs | None = None
) -> ObjectsView:
    """The nodes for ``sim``'s objects (``ObjectTrack``s, at most MAX_SHOWN drawn) and its camera
    (``sim.sight``, or None); ``old``'s nodes are removed unless the scene is ``fresh`` (reset).
    ``on_drag(k, point, grab)``: object k's handle dragged to ``point`` (world, the task's d floats);
    without it (a replay) no handles, and ``sim`` may be an ``ObjectsLayout``."""
    objects, sight = sim.objects, sim.sight
    gone: list[str] = []  # (removing a node removes its children: those are not removed again)
    for node in old.nodes if old is not None and not fresh else ():
        if not any(node.name.startswith(f"{parent}/") for parent in gone):
            node.remove()
        gone.append(node.name)
    view = ObjectsView()
    add = view.nodes.append
    led_veil = scene.add_icosphere("/led/veil", radius=0.05, color=colours.HIDDEN_VEIL, opacity=0.75, visible=False)
    led_hidden = scene.add_label("/led/hidden", "hidden", font_screen_scale=1.2, position=(0.05, -0.06, 0.0))
    led_hidden.visible = False
    for node in (led_veil, led_hidden):
        add(node)
    view.veils.append(led_veil)
    view.hidden.append(led_hidden)
    view.arrows.append(_arrow(scene, "/object_force/0", colours.LED, add))
    for k, track in enumerate(objects[:MAX_SHOWN], start=1):
        rgb = COLOURS[k - 1]
        ball = scene.add_frame(f"/objects/{k}", show_axes=False)
        radius = max(float(track.radius), 0.01)
        add(ball)
        add(scene.add_icosphere(f"/objects/{k}/core", radius=radius, color=rgb))
        add(scene.add_label(f"/objects/{k}/name", track.name or f"object {k}", font_screen_scale=1.0,
                            position=(radius + 0.02, radius + 0.02, 0.0)))  # fmt: skip
        veil = scene.add_icosphere(
            f"/objects/{k}/veil", radius=radius + 0.01, color=colours.HIDDEN_VEIL, opacity=0.75, visible=False
        )
        label = scene.add_label(f"/objects/{k}/hidden", "hidden", font_screen_scale=1.2,
                                position=(radius + 0.02, -radius - 0.02, 0.0))  # fmt: skip
        label.visible = False
        add(veil)
        add(label)
        view.balls.append(ball)
        view.veils.append(veil)
        view.hidden.append(label)
        view.arrows.append(_arrow(scene, f"/object_force/{k}", rgb, add))
        if on_drag is not None:
            start = track.motion.state(sim.t).position
            view.gizmos.append(_handle(scene, k, sim, start, on_drag, grabs or Grabs()))
            add(view.gizmos[-1])
    if sight is not None:
        view.camera_point = tuple(float(c) for c in sight.camera)
        view.camera = scene.add_icosphere(
            "/camera", radius=0.03, color=colours.CAMERA, position=scene_point(view.camera_point, 0.03)
        )
        add(view.camera)
        add(scene.add_label("/camera/label", "camera", font_screen_scale=1.2, position=(0.04, 0.04, 0.0)))
        view.sight = scene.add_line_segments(
            "/sight",
            np.zeros((1, 2, 3), np.float32),
            colors=np.array(colours.SIGHT_SEEN, np.uint8),
            thickness=2.0,
            thickness_units="screen",
        )
        add(view.sight)
    return view


def _handle(scene: viser.SceneApi, k: int, sim, start, on_drag, grabs: Grabs) -> viser.TransformControlsHandle:
    """Object k's drag handle at ``start``: the LED's kind (``scene._led_handle``), the same box."""
    three_d = len(start) == 3
    floor = FLOOR_REACHES * sim.robot.reach
    gizmo = drag_gizmo(scene, f"/object_gizmo/{k}", start, floor, three_d)
    dim = len(start)

    @gizmo.on_update
    async def _(event) -> None:
        """On viser's loop, in message order (as the LED's handle): counts the gesture, posts the drag."""
        if event.phase == "start":
            grabs.count += 1
            grabs.held = True
        elif event.phase == "end":
            grabs.held = False
        else:
            on_drag(k, tuple(float(v) for v in event.target.position[:dim]), grabs.count)

    return gizmo


def _arrow(scene: viser.SceneApi, name: str, rgb, add) -> viser.ArrowsHandle:
    arrow = scene.add_arrows(
        name,
        np.zeros((1, 2, 3), np.float32),
        colors=rgb,
        shaft_radius=0.004,
        head_radius=0.011,
        head_length=0.025,
        visible=False,
    )
    add(arrow)
    return arrow


def place_handle(view: ObjectsView, gizmo, position) -> None:
    """Show ``gizmo`` at ``position`` (world, m) on the page, unless it already shows there; only the
    page's copy moves (``pose_wire.show_pose``, as the LED's handle: what it stores is the user's)."""
    point = scene_point(position)
    if view.sent.get((id(gizmo), "shown")) != point:
        view.sent[(id(gizmo), "shown")] = point
        show_pose(gizmo, "position", point)


def handle_dragged(view: ObjectsView, k: int) -> None:
    """Object k's handle moved on the page: where it shows is no longer where it was last put."""
    if 1 <= k <= len(view.gizmos):
        view.sent.pop((id(view.gizmos[k - 1]), "shown"), None)


def _show(node, visible: bool) -> None:
    if node.visible != visible:
        node.visible = visible


def _put(view: ObjectsView, node, attribute: str, value, make=None) -> None:
    slot = (id(node), attribute)
    if view.sent.get(slot) != value:
        view.sent[slot] = value
        if attribute == "position":
            send_pose(node, attribute, value)
        else:
            send_prop(node, attribute, value if make is None else make())


def draw_objects(view: ObjectsView, sample, x_ee, x_obj, follows=()) -> None:
    """The extra objects where ``sample`` (a ``StepSample`` or ``ObjectsFrame``; None: nothing yet) has
    them, each object's force arrow, veils and *hidden* labels, and the lines of sight from the camera;
    object k's handle moves onto it where ``follows[k - 1]`` (its motion is not a drag: else it stays
    where the user left it)."""
    if sample is None:
        return
    extra = sample.objects[: len(view.balls)]
    seen = (sample.seen, *(o.seen for o in extra))
    points = (x_obj, *(o.position for o in extra))
    for ball, obj in zip(view.balls, extra):
        _put(view, ball, "position", scene_point(obj.position, _Z))
    for gizmo, obj, follow in zip(view.gizmos, extra, follows):
        if follow:
            place_handle(view, gizmo, obj.position)
    for veil, label, flag in zip(view.veils, view.hidden, seen):
        _show(veil, not flag)
        _show(label, not flag)
    if sample.objects:  # one arrow per object: the LED's is what the total leaves
        own = [f for f in sample.f_virtual]
        for obj in sample.objects:
            own = [a - b for a, b in zip(own, obj.force)]
        start = scene_point(x_ee, 0.06)
        for arrow, force in zip(view.arrows, (own, *(o.force for o in extra))):
            force = tuple(float(f) for f in force)
            _show(arrow, math.sqrt(sum(f * f for f in force)) > 1e-6)
            if arrow.visible:
                end = tuple(c + FORCE_SCALE * f for c, f in zip(start, force)) + start[len(force) :]
                _put(view, arrow, "points", (start, end), lambda s=start, e=end: np.array([[s, e]], np.float32))
    if view.sight is not None:
        camera = scene_point(view.camera_point, 0.03)
        lines = tuple((camera, scene_point(p, 0.03)) for p in points)
        colour = tuple(colours.SIGHT_SEEN if flag else colours.SIGHT_HIDDEN for flag in seen)

        def make():
            return np.array(lines, np.float32)

        key = (lines, colour)
        if view.sent.get((id(view.sight), "lines")) != key:
            view.sent[(id(view.sight), "lines")] = key
            send_prop(view.sight, "points", make())
            send_prop(view.sight, "colors", np.repeat(np.array(colour, np.uint8)[:, None, :], 2, axis=1))
