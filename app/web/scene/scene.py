"""The 3-D scene of one view: arm (from its URDF), X_d, virtual sphere, LED, F_o, trails.

``build_scene`` creates the nodes once and returns their handles; ``draw.draw`` sets
their poses from a ``SceneFrame`` (the loop calls it inside one atomic batch
per rendered frame, never per 1 ms step). Callbacks here only forward the
user's drag or click to the session through the callables it passes in.

A planar arm (task dimension 2) lives in the plane z = 0: the sphere is drawn as a
flat disc with a ring, the LED's handle moves in x and y, markers are lifted a little
for legibility. A 3-D arm (the Panda, task dimension 3) gets a true translucent sphere
and a handle free in x, y and z; every point is drawn where it is.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import viser

from ... import colours
from ...physics.robot import LinkPose, Robot
from .arm_nodes import add_arm
from .floor_labels import LABEL_HEIGHT, FloorLabel, Place

__all__ = [
    "FLOOR_REACHES",
    "FORCE_SCALE",
    "GIZMO_SCALE",
    "Grabs",
    "RING_POINTS",
    "SPHERE_FLATNESS",
    "SPHERE_OPACITY_3D",
    "SceneFrame",
    "SceneHandles",
    "build_scene",
    "drag_gizmo",
    "scene_point",
    "segments",
    "show_paths",
]

FORCE_SCALE = 0.01  # m of arrow per N of F_o
SPHERE_FLATNESS = 0.05  # the sphere is drawn squashed into the plane, below the LED, so that
# transparency sorting (far first) never hides the LED or X_d behind it
RING_POINTS = 96  # points on the virtual sphere's outline: round at the close zoom a drag is made at
GIZMO_SCALE = 0.15  # m: the drag handle's arrows
FLOOR_REACHES = 2.0  # the floor (grid, drag and click range) spans ± this many arm reaches
SPHERE_OPACITY_3D = 0.22  # the 3-D sphere: see-through, the hand and the LED inside it stay visible


@dataclass(frozen=True)
class SceneFrame:
    """What one rendered frame shows (world frame, m): points have the task's dimension, 2
    (a planar arm, in the plane z = 0) or 3."""

    bodies: list[LinkPose]
    x_ee: tuple[float, ...]
    x_obj: tuple[float, ...]
    x_desired: tuple[float, ...]
    f_virtual: tuple[float, ...]
    inside: bool
    r: float
    trail_ee: np.ndarray  # (N, dim)
    trail_obj: np.ndarray  # (N, dim)
    gizmo_follows: bool  # move the drag gizmo onto the object (not while the user drags it)
    x_obj_seen: tuple[float, ...] | None = None  # the vision sensor's measurement (None: the true LED)
    keep_clear: np.ndarray | None = None  # (N, dim) the LED's opening path: no label on it (``floor_labels``)
    engaged: bool | None = None  # inside with a virtual impedance that acts (``frame_claims``; None: ``inside``)

    @property
    def acting(self) -> bool:
        """The sphere is orange and the spring drawn: the LED inside, the virtual impedance not zero."""
        return self.inside if self.engaged is None else self.engaged


@dataclass
class Grabs:
    """The user's gestures on the LED's handle, counted on viser's loop (a session's, across its scenes):
    ``count`` begun so far, ``held`` one in progress (the mouse still down)."""

    count: int = 0
    held: bool = False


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
    ghost: viser.IcosphereHandle | None = None  # the measured LED
    spring: viser.LineSegmentsHandle | None = None  # the virtual spring-damper dX_o, r·a to the LED (inside)
    flatness: float = SPHERE_FLATNESS  # the sphere's z scale over r: flat for a planar arm, 1 in 3-D
    sent: dict = field(default_factory=dict)  # (node, attribute) → what ``draw`` last gave it (``_put``)
    body_parent: dict = field(default_factory=dict)  # link → its parent link in the scene (none: world)
    inside: tuple = ()  # (sphere, ring) in colours.SPHERE_IN, shown instead of ``sphere``, ``ring`` (inside)
    labels: tuple = ()  # (FloorLabel, its handle, its point: None for X_d's (it rides on X_d), else world m)


def scene_point(p, z: float = 0.0) -> tuple[float, float, float]:
    """A scene point: a planar (x, y) lifted to z; a 3-D point where it is."""
    return (float(p[0]), float(p[1]), float(p[2]) if len(p) > 2 else z)


def segments(points: np.ndarray, z: float) -> np.ndarray:
    """(N, 2) polyline lifted to z, or (N, 3) → (N−1, 2, 3) segments for add_line_segments (at least one)."""
    points = np.asarray(points, float)
    dim = points.shape[1] if points.ndim == 2 and points.shape[1] in (2, 3) else 2
    if len(points) < 2:
        points = np.zeros((2, dim)) if len(points) == 0 else np.vstack([points, points])
    pts = points if dim == 3 else np.column_stack([points, np.full(len(points), z)])
    pts = pts.astype(np.float32)
    return np.stack([pts[:-1], pts[1:]], axis=1)


def _polyline(scene, name: str, rgb, z: float, width: float, points=None, **options):
    """Line segments along ``points`` (N, 2; None: none yet) at height ``z``, ``width`` screen pixels wide."""
    lines = segments(np.zeros((0, 2)) if points is None else points, z)
    colors = np.array(rgb, np.uint8)
    return scene.add_line_segments(name, lines, colors=colors, thickness=width, thickness_units="screen", **options)


def build_scene(
    scene: viser.SceneApi,
    robot: Robot,
    q: np.ndarray,
    on_drag: Callable[[tuple[float, ...], int], None],
    on_click: Callable[[tuple[float, ...]], None],
    three_d: bool = False,
    grabs: Grabs | None = None,
) -> SceneHandles:
    """Create every node of the view; ``on_drag``/``on_click`` receive task points: (x, y) for a
    planar arm, (x, y, z) for a 3-D one (a click lands at the height of the arm's X(0)); ``on_drag``
    also the number of the gesture (``grabs``) the drag belongs to."""
    span = robot.reach
    floor = FLOOR_REACHES * span  # half width of the floor: the LED is dragged and clicked within it
    scene.add_grid(
        "/grid",
        width=2.0 * floor,
        height=2.0 * floor,
        plane="xy",
        cell_size=0.1,
        section_size=0.5,
        position=(0.0, 0.0, -0.002 if three_d else -0.031),
    )
    bodies, body_parent = add_arm(scene, robot.urdf_path, robot.package_dirs, robot.body_poses(q))
    x_ee = robot.tip_position(q)
    # The end-point's marker and the virtual sphere ride on the tip's frame (both are round about the
    # tip's z axis, which is the world's for a planar arm): no message of their own per frame.
    tip = bodies[robot.tip_frame_name].name
    end_point = scene.add_icosphere(
        f"{tip}/end_point", radius=0.018, color=colours.END_POINT, position=(0.0, 0.0, 0.0 if three_d else 0.02)
    )
    desired = scene.add_cylinder(
        "/desired", radius=0.025, height=0.004, color=colours.DESIRED, position=scene_point(x_ee, 0.012)
    )
    labels = () if three_d else _floor_labels(robot.reach)  # (a planar arm's: placed clear each frame)
    x_d_label = scene.add_label(  # above X_d (its text over the anchor): the presets push the end-point
        # left or down (Fig. 9: 50 mm down, onto a label hanging below X_d)
        "/desired/label",
        "X_d",
        position=(0.03, 0.03, 0.0),
        anchor="bottom-left",
        **_label_size(labels, 1.8),
    )
    bar_label = _scale_bar(scene, robot.reach, labels)
    placed = tuple(zip(labels, (x_d_label, bar_label), (None, (0.0, 0.0))))
    virtual = scene.add_frame(f"{tip}/virtual", show_axes=False)
    flatness = 1.0 if three_d else SPHERE_FLATNESS
    sphere, ring = _virtual_sphere(scene, f"{virtual.name}/sphere", colours.SPHERE_OUT, flatness, three_d, shown=True)
    inside = _virtual_sphere(scene, f"{virtual.name}/sphere_in", colours.SPHERE_IN, flatness, three_d, shown=False)
    led = scene.add_frame("/led", show_axes=False, position=scene_point(x_ee, 0.0))
    scene.add_icosphere("/led/core", radius=0.02, color=colours.LED)
    scene.add_icosphere("/led/glow", radius=0.045, color=colours.LED_GLOW, opacity=0.35)
    gizmo = _led_handle(scene, x_ee, floor, three_d, on_drag, grabs or Grabs())
    click_z = float(x_ee[2]) if three_d else 0.0  # the horizontal plane a click lands in

    @scene.on_click()
    def _(event) -> None:
        origin, direction = np.asarray(event.ray_origin), np.asarray(event.ray_direction)
        if abs(direction[2]) > 1e-9 and (click_z - origin[2]) / direction[2] > 0:
            hit = origin + direction * ((click_z - origin[2]) / direction[2])
            if abs(hit[0]) <= floor and abs(hit[1]) <= floor:  # (a click towards the horizon: off the floor)
                on_click(tuple(float(v) for v in hit[: 3 if three_d else 2]))

    force = scene.add_arrows(
        "/force",
        np.zeros((1, 2, 3), np.float32),
        colors=colours.F_VIRTUAL,
        shaft_radius=0.006,
        head_radius=0.015,
        head_length=0.03,
        visible=False,
    )
    trail_ee = _polyline(scene, "/trail_ee", colours.TRAIL_EE, 0.005, 2.0)
    trail_obj = _polyline(scene, "/trail_obj", colours.LED, 0.005, 2.0)
    spring = _polyline(scene, "/spring", colours.SPRING, 0.03, 3.0, np.zeros((2, 2)), visible=False)
    # The LED as the controller saw it: a pale ghost, shown only when it differs from the true one.
    ghost = scene.add_icosphere("/led_seen", radius=0.03, color=colours.LED_SEEN, opacity=0.55, visible=False)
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
        flatness,
        body_parent=body_parent,
        inside=inside,
        labels=placed,
    )


def _virtual_sphere(scene: viser.SceneApi, name: str, rgb, flatness: float, three_d: bool, shown: bool) -> tuple:
    """The virtual sphere in one colour (a unit sphere and, for a planar arm, its outline; ``draw``
    scales them to r): one pair per colour, and ``draw`` shows the pair of the moment (a page redraws
    a changed colour a frame or two after the poses, visibility with them: at software WebGL's 3
    frames/s the sphere stayed blue for a second with the LED inside)."""
    sphere = scene.add_icosphere(
        name,
        radius=1.0,
        color=rgb,
        opacity=SPHERE_OPACITY_3D if three_d else 0.15,
        subdivisions=4 if three_d else 3,
        scale=(0.3, 0.3, 0.3 * flatness),
        position=(0.0, 0.0, 0.0 if three_d else -0.025),
        cast_shadow=False,
        receive_shadow=False,
        visible=shown,
    )
    angle = np.linspace(0.0, 2.0 * np.pi, RING_POINTS)
    ring = scene.add_line_segments(  # (a planar arm's sphere outline; a 3-D sphere shows its own)
        name + "_ring",
        segments(np.column_stack([np.cos(angle), np.sin(angle)]), 0.0),
        colors=np.array(rgb, np.uint8),
        thickness=3.0,
        thickness_units="screen",
        scale=0.3,
        visible=shown and not three_d,
    )
    return sphere, ring


def drag_gizmo(scene: viser.SceneApi, name: str, start, floor: float, three_d: bool) -> viser.TransformControlsHandle:
    """A drag handle at ``start`` (the LED's and every object's): small, thin, see-through, moving in the
    floor's plane (and up and down in 3-D) within ±``floor`` of where a drag starts."""
    return scene.add_transform_controls(
        name,
        scale=GIZMO_SCALE,
        line_width=1.5,
        opacity=0.55,
        disable_rotations=True,
        active_axes=(True, True, three_d),
        depth_test=False,
        position=scene_point(start),
        translation_limits=((-floor, floor), (-floor, floor), (-floor, floor) if three_d else (-0.1, 0.1)),
    )


def _led_handle(
    scene: viser.SceneApi, x_ee, floor: float, three_d: bool, on_drag, grabs: Grabs
) -> viser.TransformControlsHandle:
    """The LED's drag handle: small, thin, see-through (a handle on the LED, not world axes). Its
    translation limits are also the boundary's range for a drag (a box in world coordinates): the
    floor's half width in x, y and, in 3-D, z. The page applies them to the offset from where a
    drag starts, so they are symmetric (an asymmetric z range would stop a drag downwards)."""
    gizmo = drag_gizmo(scene, "/led_gizmo", x_ee, floor, three_d)
    dim = 3 if three_d else 2

    @gizmo.on_update
    async def _(event) -> None:
        """On viser's event loop, in message order, right after it stored an update's position: a
        plain ``def`` ran on a thread pool, where start/update/end could swap and read the handle
        after a frame had moved it back to the LED (a lost drag). Only an update moves the LED: a
        start or an end carries no position (the handle's is the last accepted update's, or, after a
        refused one, older still). A start and an end count the gesture (``grabs``): a session
        drops the rest of one begun before a preset switch. Only posts an event."""
        if event.phase == "start":
            grabs.count += 1
            grabs.held = True
        elif event.phase == "end":
            grabs.held = False
        else:
            on_drag(tuple(float(v) for v in event.target.position[:dim]), grabs.count)

    return gizmo


def _scale_bar(scene: viser.SceneApi, reach: float, labels: tuple) -> viser.LabelHandle:
    """A bar in metres on the floor, below the arm's base: ticks every 0.1 m, labelled."""
    length = _bar_length(reach)
    x0, y0, z = 0.0, -0.18 * reach, 0.002
    ticks = [(x0 + k * 0.1, y0) for k in range(int(round(length / 0.1)) + 1)]
    bars = [[(x0, y0, z), (x0 + length, y0, z)]] + [[(x, y - 0.015, z), (x, y + 0.015, z)] for x, y in ticks]
    scene.add_line_segments(
        "/scale_bar",
        np.array(bars, np.float32),
        colors=np.array(colours.SCALE_BAR, np.uint8),
        thickness=2.5,
        thickness_units="screen",
    )
    return scene.add_label(
        "/scale_bar/label",
        _bar_text(reach),
        position=(x0 + length + 0.03, y0, z),
        anchor="center-left",
        **_label_size(labels, 1.4),
    )


def _bar_length(reach: float) -> float:
    return 0.5 if reach > 1.0 else 0.2


def _bar_text(reach: float) -> str:
    return f"{_bar_length(reach):g} m (ticks 0.1 m)"


def _floor_labels(reach: float) -> tuple[FloorLabel, FloorLabel]:
    """A planar arm's two labels and their places, in order: X_d's about X_d (up-right first: the presets
    push the end-point left or down), the scale bar's about its left end (right of the bar first)."""
    h, d, length, y0 = LABEL_HEIGHT * reach, 0.03, _bar_length(reach), -0.18 * reach
    x_d = FloorLabel(
        "/desired/label",
        "X_d",
        h,
        (Place((d, d), "bottom-left"), Place((-d, d), "bottom-right"), Place((d, -d), "top-left"),
         Place((-d, -d), "top-right")),
    )  # fmt: skip
    bar = FloorLabel(
        "/scale_bar/label",
        _bar_text(reach),
        h,
        (Place((length + d, y0), "center-left"), Place((-d, y0), "center-right"),
         Place((0.5 * length, y0 - d), "top-center"), Place((0.5 * length, y0 + d), "bottom-center")),
    )  # fmt: skip
    return x_d, bar


def _label_size(labels: tuple, screen_scale: float) -> dict:
    """A floor label's size: in scene units (its box known in metres: ``floor_labels``) for a planar
    arm, in screen units (``screen_scale``) for a 3-D one."""
    if labels:
        return {"font_size_mode": "scene", "font_scene_height": labels[0].height}
    return {"font_screen_scale": screen_scale}


def show_paths(scene: viser.SceneApi, old: list, paths) -> list:
    """The reproduced figure's end-point paths on the floor, one colour per case (colours.PALETTE);
    removes the ``old`` ones. Returns the new handles."""
    for handle in old:
        handle.remove()
    handles = []
    for i, path in enumerate(paths):
        colour = np.array(colours.rgb_of(colours.PALETTE[i % len(colours.PALETTE)]), np.uint8)
        handles.append(
            scene.add_line_segments(
                f"/figure_path/{i}",
                segments(np.asarray(path), 0.004),
                colors=colour,
                thickness=3.0,
                thickness_units="screen",
            )
        )
    return handles
