"""``record``: a preset case's 3-D scene as a recording that plays without a server.

The case is simulated headless (``capture``) and its frames are drawn by the app's own scene code
(``web.scene.build_scene`` / ``draw``, the contact body, the link spheres) into a viser server with no
tab, whose scene serializer keeps every message with its time: one ``insert_sleep(Δ)`` per frame, Δ
of simulated time, so the replay runs at the simulation's pace. ``draw`` sends only what changed
since the last frame (a link's rotation, the LED), the trails at the app's rate, the plot's growing
curve in pieces (``plot_nodes``). Every object is drawn as the live page draws it
(``web.scene.objects_view``): objects 1 … n (``[[objects]]``) in their colours with their F_o,k
arrows, and with a ``[sensor] camera`` the camera, its lines of sight and a hidden object veiled and
labelled *hidden*. Not recorded, as viser records scene nodes only: the GUI, the charts (hence the
plot drawn in the scene beside the arm), the drag handles (a replay cannot be dragged: the LED's is
hidden, the other objects' are not made).
"""

from __future__ import annotations

import contextlib
import io
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import viser

from ..exceptions import ParameterError
from ..physics.robot import Robot
from ..run.factory import build_simulation
from ..scenario import preset as preset_io
from ..scenario.cases import case_index
from ..scenario.params import VirtualImpedance
from ..scenario.preset import Preset, PresetFile
from ..scenario.whole_arm import check_robot
from ..web.panel import whole_arm_panel
from ..web.scene.contact_view import add_contact_nodes, draw_contact
from ..web.scene.draw import draw
from ..web.scene.objects_view import ObjectsLayout, build_objects, draw_objects
from ..web.scene.scene import SceneFrame, build_scene
from ..web.session.frame_claims import impedance_acts
from ..web.viser_ext.player_page import iframe, player_html
from .capture import Capture, capture
from .plot_layout import PlotLayout, lay_out
from .plot_nodes import Placement, add_plot, grow

__all__ = ["Recording", "record"]

FOV = 50.0 * math.pi / 180.0  # the opening camera's vertical field of view
ASPECT = 1.4  # the narrowest player the opening camera frames everything for (width / height)
PLOT_3D_SCALE = 1.5  # a 3-D arm's plot, in arm reaches per plot reach of a planar one
VIEW_3D = np.array((0.62, -1.0, 0.5))  # a 3-D arm seen from the front right and above (as the app)


@dataclass(frozen=True)
class Recording:
    """A recorded case: ``viser_bytes()`` the ``.viser`` file, ``html()`` its player page."""

    preset: str
    title: str
    label: str
    seconds: float
    frames: int
    data: bytes

    def viser_bytes(self) -> bytes:
        return self.data

    def html(self) -> str:
        """One self-contained page that plays the recording from ``file://`` with no network."""
        return player_html(self.data, f"{self.title} ({self.label})")

    def _repr_html_(self) -> str:
        return iframe(self.html())


def record(
    preset: str | Path | PresetFile,
    case: int | str = 0,
    *,
    seconds: float | None = None,
    fps: float = 30.0,
    set: dict[str, Any] | None = None,  # noqa: A002 - the API's name for overrides (as load, simulate)
) -> Recording:
    """Record case ``case`` (index or sweep label) of ``preset`` (a name, a .toml path or a loaded
    file; ``set`` overrides keys as ``--set``) for ``seconds`` of simulated time (default: the case's
    duration) at ``fps`` frames per simulated second."""
    presets = _presets(preset, set)
    index = case_index(presets, case)
    frames = capture(presets, index, seconds, fps)
    data = draw_capture(frames)
    return Recording(
        presets.name, presets.base.title, frames.case.label, float(frames.times[-1]), len(frames.rows), data
    )


def _presets(preset, overrides) -> PresetFile:
    if isinstance(preset, str | Path):
        return preset_io.load(str(preset), overrides)
    if not isinstance(preset, PresetFile | Preset):
        raise ParameterError("preset", f"expected a preset name, a .toml path or a loaded preset, got {preset!r:.60}")
    if overrides:
        raise ParameterError("set", "applies to a preset name or path (a loaded preset has its values already)")
    if isinstance(preset, Preset):  # one case
        return PresetFile(preset.title, preset.title, preset, (preset,))
    return preset


def draw_capture(frames: Capture) -> bytes:
    """The recording of ``frames``: the scene built and drawn frame by frame, serialized."""
    with contextlib.redirect_stdout(io.StringIO()):  # (viser's banner and its "server stopped")
        server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        return _record_into(server, frames)
    finally:
        with contextlib.redirect_stdout(io.StringIO()):
            server.stop()


def _record_into(server: viser.ViserServer, frames: Capture) -> bytes:
    robot, case, three_d = frames.robot, frames.case, frames.dim == 3
    nothing = lambda point: None  # noqa: E731 - a replay takes no input
    handles = build_scene(server.scene, robot, case.q0, nothing, nothing, three_d=three_d)
    handles.gizmo.visible = False
    contact = add_contact_nodes(server.scene)
    spheres = whole_arm_panel.build_spheres(server.scene, len(check_robot(case.robot, case.params.whole_arm)))
    objects = build_objects(server.scene, None, ObjectsLayout.of(build_simulation(case, robot)), True)
    size = robot.reach * (PLOT_3D_SCALE if three_d else 1.0)  # (seen in perspective, from further away)
    layout = lay_out(frames.panel, frames.rows, frames.colour_index, size, float(frames.times[-1]))
    placement = place_plot(frames, layout)
    plot = add_plot(server.scene, layout, placement)
    _aim(server, frames, layout, placement)
    serializer = server.get_scene_serializer()
    x_d = frames.x_desired()
    trails = (np.zeros((0, frames.dim)), np.zeros((0, frames.dim)))
    for f, sample in enumerate(frames.samples):
        rows = frames.trail_rows(f)
        if rows is not None:
            trails = _trails(frames, rows)
        with server.atomic():
            draw(handles, scene_frame(robot, sample, x_d, case.params.virtual, trails, case.params.law))
            whole_arm_panel.draw_spheres(spheres, sample.links, case.params.whole_arm.r)
            draw_contact(contact, case.table("contact"), sample.x_ee_world[:2], sample.f_contact[:2])
            draw_objects(objects, sample, sample.x_ee_world, sample.x_obj_world)
            grow(plot, f)
        serializer.insert_sleep(frames.period)
    return serializer.serialize()


def scene_frame(
    robot: Robot, sample, x_d: tuple[float, ...], virtual: VirtualImpedance, trails, law=None
) -> SceneFrame:
    """What the app's scene shows for a step sample (the session's frame, from a recorded state): the
    sphere orange while the LED is inside and the virtual impedance acts (``frame_claims``); under a
    ``[law]`` apf or cbf, its circle (ρ₀, r_min) orange while that law acts."""
    other = law is not None and law.kind != "vbic"
    seen = sample.x_obj_seen_world
    return SceneFrame(
        robot.body_poses(np.asarray(sample.q)),
        tuple(float(c) for c in sample.x_ee_world),
        tuple(float(c) for c in sample.x_obj_world),
        x_d,
        tuple(float(c) for c in sample.f_virtual),
        bool(sample.inside),
        law.radius(virtual.r) if law is not None else virtual.r,
        trails[0],
        trails[1],
        gizmo_follows=False,
        x_obj_seen=None if tuple(seen) == tuple(sample.x_obj_world) else tuple(float(c) for c in seen),
        engaged=bool(sample.inside) and (other or impedance_acts(virtual)),
    )


def _trails(frames: Capture, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    axes = "xyz"[: frames.dim]
    run = frames.run
    ee = np.column_stack([run.column(a)[rows] for a in axes])
    obj = np.column_stack([run.column(a + "o")[rows] for a in axes])
    return ee, obj


def _extent(frames: Capture) -> tuple[np.ndarray, np.ndarray]:
    """The box (lo, hi) (3,) of what moves: every link, the end-point and every object over the recording,
    and the camera of a ``[sensor] camera``."""
    points = [np.asarray(p.position, float)[:3] for s in frames.samples[:: max(1, len(frames.rows) // 40)]
              for p in frames.robot.body_poses(np.asarray(s.q))]  # fmt: skip
    run = frames.run
    camera = getattr(frames.case.sensor, "camera", None)
    if camera is not None:
        x0 = frames.robot.tip_position(frames.case.q0)
        points.append(np.append(np.add(x0, camera), np.zeros(3 - len(camera)))[:3])
    for suffix in ("", "o", *(f"o_{k}" for k in range(1, len(frames.case.objects) + 1))):
        cols = [run.column(a + suffix)[frames.rows] for a in "xyz"[: frames.dim]]
        if frames.dim == 2:
            cols.append(np.zeros(len(frames.rows)))
        points.extend(np.column_stack(cols))
    points = np.array(points)
    return points.min(axis=0), points.max(axis=0)


def place_plot(frames: Capture, layout: PlotLayout) -> Placement:
    """Beside the arm: a planar arm's plot on the floor below its drawing (and the scale bar); a 3-D
    arm's upright, facing the opening camera, to the right of the arm."""
    lo, hi = _extent(frames)
    reach = frames.robot.reach
    if frames.dim == 2:
        top = min(lo[1], -0.18 * reach) - 0.3 * reach  # (the scale bar at y = -0.18 reach, its label below it)
        left = 0.5 * (lo[0] + hi[0]) - 0.5 * layout.width
        return Placement((left, top - layout.height, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0))
    right = np.cross(-VIEW_3D, (0.0, 0.0, 1.0))
    right /= np.linalg.norm(right)
    corner = np.array((0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.1 * reach))
    corner += (0.5 * float(np.dot(hi - lo, np.abs(right))) + 0.45 * reach) * right  # (clear of the X_d label)
    return Placement(tuple(corner.tolist()), tuple(right.tolist()), (0.0, 0.0, 1.0))


def _aim(server: viser.ViserServer, frames: Capture, layout: PlotLayout, at: Placement) -> None:
    """The opening camera frames the arm's motion and the plot (with its labels): top-down for a planar
    arm, from VIEW_3D for a 3-D one."""
    lo, hi = _extent(frames)
    margin = 0.12 * frames.robot.reach  # tick labels, the title (twice that below: the axis labels' two lines)
    corners = at.world(np.array([(-margin, -2.0 * margin), (layout.width + margin, layout.height + margin)]))
    lo, hi = np.minimum(lo - margin, corners.min(axis=0)), np.maximum(hi + margin, corners.max(axis=0))
    centre = 0.5 * (lo + hi)
    if frames.dim == 2:
        half_w, half_h = 0.5 * (hi[0] - lo[0]), 0.5 * (hi[1] - lo[1])
        distance = 1.2 * max(half_h, half_w / ASPECT) / math.tan(0.5 * FOV)
        position = (centre[0], centre[1] - 0.02 * distance, distance)  # (a hair off vertical: +y stays up)
        look = (centre[0], centre[1], 0.0)
    else:
        view = VIEW_3D / np.linalg.norm(VIEW_3D)
        right = np.cross(-view, (0.0, 0.0, 1.0))
        right /= np.linalg.norm(right)
        up = np.cross(right, -view)
        box = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]) - centre
        half_w, half_h = np.abs(box @ right).max(), np.abs(box @ up).max()
        distance = 1.1 * max(half_h, half_w / ASPECT) / math.tan(0.5 * FOV) + np.abs(box @ view).max()
        position, look = tuple((centre + distance * view).tolist()), tuple(centre.tolist())
    server.initial_camera.fov = FOV
    server.initial_camera.up = (0.0, 0.0, 1.0)
    server.initial_camera.position = tuple(float(c) for c in position)
    server.initial_camera.look_at = tuple(float(c) for c in look)
