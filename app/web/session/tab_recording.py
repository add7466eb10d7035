"""A tab's *Record*: the next N s of its 3-D scene as a page that plays offline (N from 2 to 30).

While a recording runs, the session hands ``RecordJob.keep`` each frame it draws (the ``SceneFrame``,
the link spheres, the contact force, objects 1 … n and the camera: ``objects_view.ObjectsFrame`` and
``ObjectsLayout``, drawn anew where the Objects folder changed it), and keeps one at most every 1/FPS
s of wall-clock time with the time it showed, so the page replays what the tab showed at the pace it
showed it. After N s the frames go to the figure pool's process (``live/figure_pool.py``: niced, the
live tabs come first), which draws them with the app's own scene code into a viser server no browser
is connected to, serializes them (viser's scene serializer) and puts the recording into viser's player page
(``viser_ext/player_page.py``, as ``vbic-demo record`` does). The page comes back to the tab that asked
as a download. Only this session's frames are kept: no other tab's scene or frame is touched, and the
drawing is not done on the loop that publishes them (its cost: docs/performance.md).
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
from concurrent.futures import Future
from dataclasses import dataclass
from typing import Any

import numpy as np
import viser

from ...colours import NOTICE_WARNING
from ...physics.robot import Robot
from ...scenario.contact import ContactParams
from ..panel import whole_arm_panel
from ..panel.record_panel import RecordHandles
from ..scene.contact_view import add_contact_nodes, draw_contact
from ..scene.draw import draw
from ..scene.objects_view import ObjectsFrame, ObjectsLayout, build_objects, draw_objects
from ..scene.scene import SceneFrame, build_scene
from ..viser_ext.player_page import player_html

__all__ = ["FPS", "RecordJob", "TabFrame", "TabScene", "render_page"]

FPS = 30.0  # frames kept per second of the tab's wall clock, at most


@dataclass(frozen=True)
class TabScene:
    """What the page's scene is built from: the robot, its first posture, the task's dimension, the tab's
    camera when Record was pressed, a title."""

    robot: str
    q0: tuple[float, ...]
    three_d: bool
    camera: tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...], float] | None  # position, look_at, up, fov
    title: str


@dataclass(frozen=True)
class TabFrame:
    """One kept frame, shown for ``shown`` s; what ``Publishing.publish`` drew (the link spheres of radius
    ``sphere_r`` m, the contact ball and force, objects 1 … n and the camera as ``layout`` has them)."""

    shown: float
    scene: SceneFrame
    links: Any  # LinkSpheres | None
    sphere_r: float
    contact: ContactParams
    f_contact: tuple[float, float]
    objects: ObjectsFrame | None = None
    layout: ObjectsLayout | None = None


def render_page(spec: TabScene, frames: tuple[TabFrame, ...]) -> bytes:
    """The player page of ``frames`` (runs in the pool process: its own viser server, no client)."""
    with contextlib.redirect_stdout(io.StringIO()):  # (viser's banner)
        server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        nothing = lambda point: None  # noqa: E731 - a replay takes no input
        q0 = np.asarray(spec.q0, dtype=float)
        handles = build_scene(server.scene, Robot(spec.robot), q0, nothing, nothing, three_d=spec.three_d)
        handles.gizmo.visible = False
        contact = add_contact_nodes(server.scene)
        count = max((len(f.links.positions) for f in frames if f.links is not None), default=0)
        spheres = whole_arm_panel.build_spheres(server.scene, count)
        if spec.camera is not None:
            position, look_at, up, fov = spec.camera
            server.initial_camera.fov, server.initial_camera.up = fov, up
            server.initial_camera.position, server.initial_camera.look_at = position, look_at
        serializer = server.get_scene_serializer()
        view, layout = None, None
        for f in frames:
            with server.atomic():
                if f.layout is not None and f.layout != layout:  # (an object added or removed meanwhile)
                    view, layout = build_objects(server.scene, view, f.layout, view is None), f.layout
                draw(handles, f.scene)
                whole_arm_panel.draw_spheres(spheres, f.links, f.sphere_r)
                draw_contact(contact, f.contact, f.scene.x_ee[:2], f.f_contact)
                if view is not None:
                    draw_objects(view, f.objects, f.scene.x_ee, f.scene.x_obj)
            serializer.insert_sleep(f.shown)
        return player_html(serializer.serialize(), spec.title).encode()
    finally:
        with contextlib.redirect_stdout(io.StringIO()):
            server.stop()


class RecordJob:
    """One session's recording: idle, keeping frames, or being drawn in the pool."""

    def __init__(self, view, handles: RecordHandles, pool) -> None:
        self.view, self.handles, self.pool = view, handles, pool
        self._client = None  # who asked: the download goes to this tab
        self._spec: TabScene | None = None
        self._frames: list[TabFrame] = []
        self._start = self._end = self._last = 0.0
        self._future: Future | None = None
        self._name = ""

    @property
    def busy(self) -> bool:
        """Recording, or making its page."""
        return self._spec is not None

    @property
    def keeping(self) -> bool:
        return self._spec is not None and self._future is None

    def start(self, client, seconds: float, spec: TabScene, name: str, now: float) -> None:
        if self._spec is not None:
            self.view.notify("Record", "already recording for this tab", color=NOTICE_WARNING)
            return
        self._client, self._spec, self._name, self._frames = client, spec, name, []
        self._start, self._end, self._last = now, now + seconds, now
        self.handles.button.disabled = True
        self.handles.status.content = f"Recording the next {seconds:g} s …"

    def keep(
        self, now: float, frame: SceneFrame, links, sphere_r: float, contact: ContactParams, f_contact,
        objects: ObjectsFrame | None = None, layout: ObjectsLayout | None = None,
    ) -> None:  # fmt: skip
        """A frame the session drew at ``now`` (s, the scheduler's clock): kept if 1/FPS s since the last."""
        if not self.keeping or now > self._end:
            return
        if self._frames and now - self._last < 1.0 / FPS:
            return
        if self._frames:  # the previous frame showed until this one (the first: from the press on)
            self._frames[-1] = _shown(self._frames[-1], now - self._last)
        f_contact = (float(f_contact[0]), float(f_contact[1]))
        self._frames.append(TabFrame(0.0, frame, links, float(sphere_r), contact, f_contact, objects, layout))
        self._last = now if len(self._frames) > 1 else self._start

    def poll(self, now: float) -> None:
        """Each tick: at the end of the N s, hand the frames to the pool; when it is done, the download."""
        if self._spec is None:
            return
        if self._future is None:
            if now < self._end:
                return
            if not self._frames:
                self._finish("nothing was drawn (a tab draws only what changes: press Play)")
                return
            self._frames[-1] = _shown(self._frames[-1], self._end - self._last)  # the N s, whole
            self._future = self.pool.call(render_page, self._spec, tuple(self._frames))
            self._frames = []
            self.handles.status.content = "Making the page …"
        elif self._future.done():
            future, client = self._future, self._client
            try:
                page = future.result()
            except Exception as err:  # noqa: BLE001 - said to the user, the tab keeps running
                self._finish(f"could not be made ({type(err).__name__}: {err})")
                return
            if client is not None:
                client.send_file_download(f"{self._name}.html", page, save_immediately=True)
            self._finish(f"done: {self._name}.html, {len(page) / 1e6:.2f} MB")

    def cancel(self, why: str) -> None:
        """The preset changed (its scene is rebuilt): a recording in progress stops, saying ``why``."""
        if self._spec is not None:
            if self._future is not None:
                self._future.cancel()
            self._finish(f"stopped: {why}")

    def _finish(self, status: str) -> None:
        self._spec, self._future, self._client, self._frames = None, None, None, []
        self.handles.button.disabled = False
        self.handles.status.content = f"Record {status}"


def _shown(frame: TabFrame, seconds: float) -> TabFrame:
    return dataclasses.replace(frame, shown=seconds)
