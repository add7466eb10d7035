"""The 3-D scene of one view: arm (from its URDF), X_d, virtual sphere, LED, F_o, trails.

``build_scene`` creates the nodes once and returns their handles; ``draw`` sets
their poses from a ``SceneFrame`` (the loop calls it inside one atomic batch
per rendered frame, never per 1 ms step). Callbacks here only forward the
user's drag or click to the session through the callables it passes in.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import viser

from ..physics.robot import LinkPose, Robot
from ..run.figure_data import PALETTE
from .pose_wire import send_pose
from .urdf_visuals import link_visuals

SPHERE_OUT_RGB = (70, 130, 230)
SPHERE_IN_RGB = (245, 140, 40)
LED_RGB = (255, 40, 30)
FORCE_SCALE = 0.01  # m of arrow per N of F_o
SPHERE_FLATNESS = 0.05  # the sphere is drawn squashed into the plane, below the LED, so that
# transparency sorting (far first) never hides the LED or X_d behind it
RING_POINTS = 96
GIZMO_SCALE = 0.15  # m: the drag handle's arrows
SPRING_RGB = (30, 140, 60)
FLOOR_REACHES = 2.0  # the floor (grid, drag and click range) spans ± this many arm reaches


@dataclass(frozen=True)
class SceneFrame:
    """What one rendered frame shows (world frame, m; the plane of the arm is z = 0)."""

    bodies: list[LinkPose]
    x_ee: tuple[float, float]
    x_obj: tuple[float, float]
    x_desired: tuple[float, float]
    f_virtual: tuple[float, float]
    inside: bool
    r: float
    trail_ee: np.ndarray  # (N, 2)
    trail_obj: np.ndarray  # (N, 2)
    gizmo_follows: bool  # move the drag gizmo onto the object (not while the user drags it)
    x_obj_seen: tuple[float, float] | None = None  # the vision sensor's measurement (None: the true LED)


@dataclass
class SceneHandles:
    bodies: dict[str, viser.FrameHandle]
    end_point: viser.IcosphereHandle
    desired: viser.CylinderHandle
    virtual: viser.FrameHandle
    sphere: viser.IcosphereHandle
    ring: viser.LineSegmentsHandle
    led: viser.FrameHandle
    gizmo: viser.TransformControlsHandle
    force: viser.ArrowsHandle
    trail_ee: viser.LineSegmentsHandle
    trail_obj: viser.LineSegmentsHandle
    last_inside: list[bool]
    ghost: viser.IcosphereHandle | None = None  # the measured LED (issue 9)
    spring: viser.LineSegmentsHandle | None = None  # the virtual spring-damper dX_o, r·a to the LED (inside)
    sent: dict = field(default_factory=dict)  # (node, attribute) → what ``draw`` last gave it (``_put``)


def _put(handles: SceneHandles, node, attribute: str, key, make=None) -> None:
    """``node.attribute = make() if make else key``, unless ``key`` equals what was last given: a frame
    sends only what changed (and does not build what did not: a trail's segments, the spring). Poses
    go through ``pose_wire`` (viser's setter costs 5x the message)."""
    slot = (id(node), attribute)
    if handles.sent.get(slot) != key:
        handles.sent[slot] = key
        if attribute in ("position", "wxyz"):
            send_pose(node, attribute, key)
        else:
            setattr(node, attribute, key if make is None else make())


def _trail_key(points: np.ndarray) -> tuple:
    """Identifies a trail window: its length and end points (a new sample changes the last one)."""
    return (len(points), *points[0], *points[-1]) if len(points) else (0,)


def _yaw_wxyz(yaw: float) -> tuple[float, float, float, float]:
    return (math.cos(yaw / 2.0), 0.0, 0.0, math.sin(yaw / 2.0))


def _xyz(p, z: float = 0.0) -> tuple[float, float, float]:
    return (float(p[0]), float(p[1]), z)


def _segments(points_xy: np.ndarray, z: float) -> np.ndarray:
    """(N, 2) polyline → (N−1, 2, 3) segments for add_line_segments (at least one)."""
    if len(points_xy) < 2:
        points_xy = np.zeros((2, 2)) if len(points_xy) == 0 else np.vstack([points_xy, points_xy])
    pts = np.column_stack([points_xy, np.full(len(points_xy), z)]).astype(np.float32)
    return np.stack([pts[:-1], pts[1:]], axis=1)


def _polyline(scene, name: str, rgb, z: float, width: float, points=None, **options):
    """Line segments along ``points`` (N, 2; None: none yet) at height ``z``, ``width`` screen pixels wide."""
    segments = _segments(np.zeros((0, 2)) if points is None else points, z)
    colors = np.array(rgb, np.uint8)
    return scene.add_line_segments(name, segments, colors=colors, thickness=width, thickness_units="screen", **options)


def build_scene(
    scene: viser.SceneApi,
    robot: Robot,
    q: np.ndarray,
    on_drag: Callable[[tuple[float, float]], None],
    on_click: Callable[[tuple[float, float]], None],
) -> SceneHandles:
    """Create every node of the view; ``on_drag``/``on_click`` receive plane points (x, y)."""
    span = robot.reach
    floor = FLOOR_REACHES * span  # half width of the floor: the LED is dragged and clicked within it
    scene.add_grid(
        "/grid",
        width=2.0 * floor,
        height=2.0 * floor,
        plane="xy",
        cell_size=0.1,
        section_size=0.5,
        position=(0.0, 0.0, -0.031),
    )
    bodies = {}
    for link, visuals in link_visuals(robot.urdf_path).items():
        bodies[link] = scene.add_frame(f"/arm/{link}", show_axes=False)
        for k, vis in enumerate(visuals):
            name = f"/arm/{link}/visual{k}"
            if vis.shape == "box":
                scene.add_box(name, color=vis.rgb, dimensions=vis.size, position=vis.origin_xyz)
            else:
                scene.add_cylinder(name, radius=vis.size[0], height=vis.size[1], color=vis.rgb, position=vis.origin_xyz)
    x_ee = robot.tip_position(q)
    end_point = scene.add_icosphere("/end_point", radius=0.018, color=(30, 30, 30), position=_xyz(x_ee, 0.02))
    desired = scene.add_cylinder(
        "/desired", radius=0.025, height=0.004, color=(40, 170, 80), position=_xyz(x_ee, 0.012)
    )
    scene.add_label("/desired/label", "X_d", font_screen_scale=1.8, position=(0.03, -0.05, 0.0))
    _scale_bar(scene, robot.reach)
    virtual = scene.add_frame("/virtual", show_axes=False, position=_xyz(x_ee))
    sphere = scene.add_icosphere(
        "/virtual/sphere",
        radius=1.0,
        color=SPHERE_OUT_RGB,
        opacity=0.15,
        scale=(0.3, 0.3, 0.3 * SPHERE_FLATNESS),
        position=(0.0, 0.0, -0.025),
    )
    angle = np.linspace(0.0, 2.0 * np.pi, RING_POINTS)
    ring = scene.add_line_segments(
        "/virtual/ring",
        _segments(np.column_stack([np.cos(angle), np.sin(angle)]), 0.0),
        colors=np.array(SPHERE_OUT_RGB, np.uint8),
        thickness=3.0,
        thickness_units="screen",
        scale=0.3,
    )
    led = scene.add_frame("/led", show_axes=False, position=_xyz(x_ee, 0.0))
    scene.add_icosphere("/led/core", radius=0.02, color=LED_RGB)
    scene.add_icosphere("/led/glow", radius=0.045, color=(255, 120, 80), opacity=0.35)
    gizmo = scene.add_transform_controls(  # small, thin, see-through: a handle on the LED, not world axes
        "/led_gizmo",
        scale=GIZMO_SCALE,
        line_width=1.5,
        opacity=0.55,
        disable_rotations=True,
        active_axes=(True, True, False),
        depth_test=False,
        position=_xyz(x_ee),
        translation_limits=((-floor, floor), (-floor, floor), (-0.1, 0.1)),  # also the boundary's range
    )

    @gizmo.on_update
    def _(event) -> None:
        on_drag(tuple(float(v) for v in event.target.position[:2]))

    @scene.on_click()
    def _(event) -> None:
        origin, direction = np.asarray(event.ray_origin), np.asarray(event.ray_direction)
        if abs(direction[2]) > 1e-9 and -origin[2] / direction[2] > 0:
            hit = origin + direction * (-origin[2] / direction[2])
            if abs(hit[0]) <= floor and abs(hit[1]) <= floor:  # (a click towards the horizon: off the floor)
                on_click((float(hit[0]), float(hit[1])))

    force = scene.add_arrows(
        "/force",
        np.zeros((1, 2, 3), np.float32),
        colors=(200, 30, 200),
        shaft_radius=0.006,
        head_radius=0.015,
        head_length=0.03,
        visible=False,
    )
    trail_ee = _polyline(scene, "/trail_ee", (40, 40, 40), 0.005, 2.0)
    trail_obj = _polyline(scene, "/trail_obj", LED_RGB, 0.005, 2.0)
    spring = _polyline(scene, "/spring", SPRING_RGB, 0.03, 3.0, np.zeros((2, 2)), visible=False)
    # The LED as the controller saw it: a pale ghost, shown only when it differs from the true one.
    ghost = scene.add_icosphere("/led_seen", radius=0.03, color=(255, 200, 60), opacity=0.55, visible=False)
    scene.add_label("/led_seen/label", "measured", font_screen_scale=0.7, position=(0.03, -0.03, 0.0))
    return SceneHandles(
        bodies,
        end_point,
        desired,
        virtual,
        sphere,
        ring,
        led,
        gizmo,
        force,
        trail_ee,
        trail_obj,
        [False],
        ghost,
        spring,
    )


def _scale_bar(scene: viser.SceneApi, reach: float) -> None:
    """A bar in metres on the floor, below the arm's base: ticks every 0.1 m, labelled."""
    length = 0.5 if reach > 1.0 else 0.2
    x0, y0, z = 0.0, -0.18 * reach, 0.002
    ticks = [(x0 + k * 0.1, y0) for k in range(int(round(length / 0.1)) + 1)]
    segments = [[(x0, y0, z), (x0 + length, y0, z)]] + [[(x, y - 0.015, z), (x, y + 0.015, z)] for x, y in ticks]
    scene.add_line_segments(
        "/scale_bar",
        np.array(segments, np.float32),
        colors=np.array((20, 20, 20), np.uint8),
        thickness=2.5,
        thickness_units="screen",
    )
    scene.add_label(
        "/scale_bar/label", f"{length:g} m (ticks 0.1 m)", font_screen_scale=1.4, position=(x0 + length + 0.03, y0, z)
    )


def spring_points(x_ee, x_obj, r: float, coils: int = 7, width: float = 0.012) -> np.ndarray:
    """A zigzag from the sphere's surface point X + r a to the LED (dX_o = X_r − r a, eq. 7), (N, 2)."""
    x_ee, x_obj = np.asarray(x_ee, float), np.asarray(x_obj, float)
    x_r = x_obj - x_ee
    dist = float(np.hypot(*x_r))
    a = x_r / dist if dist > 0 else np.array([1.0, 0.0])
    start = x_ee + r * a
    s = np.linspace(0.0, 1.0, 2 * coils + 3)
    side = np.zeros_like(s)
    side[2:-2:2], side[3:-2:2] = width, -width
    along = start + np.outer(s, x_obj - start)
    return along + np.outer(side, (-a[1], a[0]))


def draw(handles: SceneHandles, frame: SceneFrame) -> None:
    """Move every node to the frame's state (call inside one ``atomic()`` block); what did not change
    since the last frame is not sent again."""
    for pose in frame.bodies:
        body = handles.bodies.get(pose.name)
        if body is not None:
            _put(handles, body, "position", (float(pose.position[0]), float(pose.position[1]), 0.0))
            _put(handles, body, "wxyz", _yaw_wxyz(pose.yaw))
    _put(handles, handles.end_point, "position", _xyz(frame.x_ee, 0.02))
    _put(handles, handles.desired, "position", _xyz(frame.x_desired, 0.012))
    _put(handles, handles.virtual, "position", _xyz(frame.x_ee))
    _put(handles, handles.sphere, "scale", (frame.r, frame.r, frame.r * SPHERE_FLATNESS))
    _put(handles, handles.ring, "scale", frame.r)
    if frame.inside != handles.last_inside[0]:
        rgb = SPHERE_IN_RGB if frame.inside else SPHERE_OUT_RGB
        handles.sphere.color = rgb
        handles.ring.colors = np.array(rgb, np.uint8)
        handles.last_inside[0] = frame.inside
    _put(handles, handles.led, "position", _xyz(frame.x_obj))
    if handles.ghost is not None:
        if frame.x_obj_seen is not None:
            _put(handles, handles.ghost, "position", _xyz(frame.x_obj_seen, 0.01))
        if handles.ghost.visible != (frame.x_obj_seen is not None):
            handles.ghost.visible = frame.x_obj_seen is not None
    if frame.gizmo_follows:  # (not cached: the user's drag and the session move it too)
        send_pose(handles.gizmo, "position", _xyz(frame.x_obj))
    fx, fy = frame.f_virtual
    handles.force.visible = frame.inside and math.hypot(fx, fy) > 1e-6
    if handles.force.visible:
        start = _xyz(frame.x_ee, 0.06)
        end = (start[0] + FORCE_SCALE * fx, start[1] + FORCE_SCALE * fy, 0.06)
        _put(handles, handles.force, "points", (start, end), lambda: np.array([[start, end]], np.float32))
    _put(handles, handles.trail_ee, "points", _trail_key(frame.trail_ee), lambda: _segments(frame.trail_ee, 0.005))
    _put(handles, handles.trail_obj, "points", _trail_key(frame.trail_obj), lambda: _segments(frame.trail_obj, 0.005))
    handles.spring.visible = frame.inside
    if frame.inside:
        spring = lambda: _segments(spring_points(frame.x_ee, frame.x_obj, frame.r), 0.03)  # noqa: E731
        _put(handles, handles.spring, "points", (frame.x_ee, frame.x_obj, frame.r), spring)


def _rgb(hex_colour: str) -> tuple[int, int, int]:
    return tuple(int(hex_colour[i : i + 2], 16) for i in (1, 3, 5))


def show_paths(scene: viser.SceneApi, old: list, paths) -> list:
    """The reproduced figure's end-point paths on the floor, one colour per case (PALETTE);
    removes the ``old`` ones. Returns the new handles."""
    for handle in old:
        handle.remove()
    handles = []
    for i, path in enumerate(paths):
        colour = np.array(_rgb(PALETTE[i % len(PALETTE)]), np.uint8)
        handles.append(
            scene.add_line_segments(
                f"/figure_path/{i}",
                _segments(np.asarray(path), 0.004),
                colors=colour,
                thickness=3.0,
                thickness_units="screen",
            )
        )
    return handles
