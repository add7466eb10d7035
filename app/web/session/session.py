"""One live simulation with its panel and scene.

GUI and scene callbacks only ``post`` events to an inbox that keeps the newest of each control
(``inbox.py``), and ask the scheduler for an early tick. The scheduler's one thread ticks every
session: a tick drains the inbox (parameters, motion, drags … are sent to the worker process that
steps this session's simulation in real time), mirrors the worker's newest snapshot, and publishes
the scene in one atomic batch (plots at ~5 Hz). The tick owns all the session's state.
"""

from __future__ import annotations

import threading
from contextlib import contextmanager

from ...exceptions import ParameterError, VbicError
from ...physics.robot import Robot
from ...physics.whole_arm import measured_links
from ...run.factory import build_simulation
from ...run.simulation import Simulation, StepSample
from ...scenario import preset as preset_io
from ...scenario.preset import Preset, PresetFile
from ...scenario.whole_arm import check_robot
from ..live import physics_link
from ..live.figure_pool import POOL
from ..live.linked_simulation import LinkedSimulation
from ..live.pacing import Pacing
from ..live.physics_link import WorkerPool
from ..live.scheduler import SCHEDULER, Gates, Scheduler
from ..live.snapshot import Snapshot
from ..panel import events as ev
from ..panel import gui as gui_mod
from ..panel import whole_arm_panel
from ..panel.contact_panel import read_contact, write_contact
from ..panel.controls import params_from_values, values_from_params
from ..panel.motion_modes import DRAG, make_motion
from ..panel.plots import History
from ..panel.reproduce import FigureRun, legend_markdown
from ..scene.contact_view import ContactHandles, add_contact_nodes
from ..scene.floor_labels import opening_path
from ..scene.narrow_view import fit_camera, frame_points, is_narrow
from ..scene.scene import Grabs, build_scene
from ..scene.view import CameraAim, View, aim_camera, camera_target
from ..viser_ext.page_script import collapse_bottom_sheet
from .figure_job import FigureJob
from .frame import HISTORY_HZ, HISTORY_SECONDS, Publishing
from .handlers import Handlers
from .inbox import Inbox
from .object_handlers import Objects
from .scene_wait import SceneWait
from .tab_recording import RecordJob

__all__ = ["Session"]


class Session(Handlers, Publishing):
    """A simulation bound to one View (a tab, or all tabs with ``--shared``)."""

    def __init__(
        self,
        view: View,
        preset_name: str,
        preset_names: list[str],
        titles: list[str],
        scheduler: Scheduler | None = None,
        workers: WorkerPool | None = None,
    ) -> None:
        self.scheduler = scheduler or SCHEDULER
        self.view = view.waking_later(self.scheduler.later)
        self.names, self.titles = preset_names, titles
        self.events = Inbox()  # the tab's inputs since the last tick, coalesced (see inbox)
        self.scene_wait = SceneWait(lambda: self.scheduler.hurry(self))  # another arm's run: held until drawn
        self._stop = threading.Event()
        self.link = (workers or physics_link.pool()).link()  # the worker process that steps our simulation
        self.sim: LinkedSimulation | None = None
        self._snapshot: Snapshot | None = None
        self.fresh = 0  # frame request after an input, whose answer ticks us at once (0: none)
        self._errors_seen = 0
        self._gates = Gates()
        self._trail: tuple | None = None  # ((history, clears), trails) as last drawn (``_trails``)
        self._changed = True  # something to draw since the last frame
        self._plots_stale = True  # the plots have not shown the history's last change yet
        self._cameras: set[int] = set()  # clients whose camera moves we follow (the top-down lock)
        self._readout_inside = False  # the object was inside when the eq. 14 read-out was last written
        self.grabs = Grabs()  # the user's gestures on the LED's handle (counted by the scene, on viser's loop)
        self._grab_floor = 0  # drags of gestures up to this one are stale: begun before the last preset load
        self._stated: tuple | None = None  # what the status line last said of the scene (``Claims.stated``)
        self._writer: threading.Thread | None = None
        self.pacing = Pacing()
        self.history = History(int(HISTORY_SECONDS * HISTORY_HZ))
        self.last_sample: StepSample | None = None
        self.error: str | None = None
        self.robot: Robot | None = None
        self.scene = None
        self.link_spheres: whole_arm_panel.SphereNodes | None = None
        self.preset_file: PresetFile | None = None
        # what the preset shows (each set by _load_preset, just below)
        self.case: Preset | None = None
        self.dim = 2  # the task space's dimension: 2, a planar arm seen top-down; 3, the Panda
        self.motion_mode = ""  # the object's motion (a MOTIONS name, or DRAG)
        self.camera_target: CameraAim | None = None
        self.led_path = None  # the LED's path over the preset's run, as it opens (``floor_labels``)
        self.frame_points = None  # what a narrow view's camera frames (``narrow_view``)
        self.aimed: dict[int, tuple] = {}  # client → the canvas size its camera was last aimed for
        self._collapsed: set[int] = set()  # clients whose panel was minimized (a narrow view, once)
        self._clearance_links: tuple[int, ...] = ()  # the links (1-based) the LED's clearance is measured to
        self._withheld: str | None = None  # the frame problem last told (guard.frame_problem)
        self.contact_view: ContactHandles | None = None
        self.objects_view = None  # objects_view.ObjectsView: objects 1 … n, the camera's lines of sight
        self.objects = Objects()  # objects 1 … n and the one the Objects folder shows (object_handlers)
        title = titles[preset_names.index(preset_name)] if preset_name in preset_names else None
        with view.atomic():  # the page gets the panel once every control has its callback (a press at once counts)
            self.gui = gui_mod.build_gui(view.gui, titles, self.post, title)
            self.figures = FigureJob(self.view, self.gui)  # Reproduce figure
            self.recording = RecordJob(self.view, self.gui.record, POOL)  # Record (the next N s, a page)
            self._load_preset(preset_name)

    # ----- events (any thread) -----
    def post(self, event: ev.Event) -> None:
        if threading.current_thread() is self._writer:
            return  # the echo of our own write to a control (viser fires on_update synchronously)
        self.events.put(event)
        self.scheduler.hurry(self)

    @contextmanager
    def _quiet(self):
        """Write controls without their callbacks posting events back to us."""
        self._writer = threading.current_thread()
        try:
            yield
        finally:
            self._writer = None

    # ----- lifecycle -----
    def start(self) -> None:
        """Hand the session to the scheduler (one thread ticks every session)."""
        if self._stop.is_set():
            return  # stopped before it started (a tab closed during set-up): never scheduled
        self.scheduler.add(self)

    def stop(self, timeout: float = 2.0) -> None:
        """No tick runs after this returns (nor any publishing)."""
        self._stop.set()
        self.scheduler.remove(self, timeout)
        self.figures.cancel()
        self.scene_wait.cancel()
        self.link.close()

    @property
    def alive(self) -> bool:
        return self.scheduler.has(self) and not self._stop.is_set()

    # ----- preset and parameters (loop thread) -----
    def _load_preset(self, name: str, case_index: int | None = None) -> None:
        """Show preset ``name`` on ``case_index`` (default: the case its ``[app]`` opens on), in its own
        object motion."""
        if self.grabs.held:  # the mouse still down on the old preset's LED: the rest of that drag is dropped
            self._grab_floor = self.grabs.count
        previous = self.preset_file
        self.preset_file = preset_io.load(name)
        if previous is not None and previous.name != name:
            self.figures.clear()
        if case_index is None:
            case_index = self.preset_file.opening.case_index
        self.case: Preset = self.preset_file.cases[case_index]
        if previous is not None:  # the description first, on its own: not behind the new scene's messages
            gui_mod.show_description(self.gui, self.case)
            self.view.flush()
        robot_changed = self.robot is None or self.robot.name != self.case.robot
        if robot_changed:
            self.robot = Robot(self.case.robot)
            self.dim = self.robot.task_dim  # 2: a planar arm, top-down; 3: the Panda, an orbit camera
        self._link_simulation(build_simulation(self.case, self.robot))
        self.motion_mode = self.case.obj.motion
        self._load_objects()
        self.camera_target = camera_target(self.sim.x0_world, self.robot.reach)
        if robot_changed:
            self.recording.cancel("the arm's scene was rebuilt for another robot")
            self._build_scene()
            self._hold_run(first=previous is None)  # (the run starts when the page has drawn the new arm)
        points = check_robot(self.case.robot, self.case.params.whole_arm)
        self._preset_nodes(len(points), robot_changed)  # its link spheres, objects 1 … n, camera
        self._clearance_links = measured_links(self.robot.nq, points)
        self._write_gui()
        self._restart()
        self.frame_points = frame_points(self.sim.x0_world, self.sim.params.virtual.r, self.sim.motion)
        self.led_path = opening_path(self.sim.motion, self.case.duration)  # (no floor label on it)
        for client in self.view.clients():
            if is_narrow(client.camera.image_width, client.camera.image_height):
                self.aim(client)  # (the scene's own aim came before the LED's motion was known)

    def _link_simulation(self, sim: Simulation) -> None:
        """Hand ``sim`` to our worker; from now on ``self.sim`` mirrors it (see physics_link)."""
        playing, speed = self.pacing.playing, self.pacing.speed
        if self.sim is None:
            self.sim = LinkedSimulation(sim, self.link, 1, playing, speed)
        else:
            self.sim = self.sim.reopen(sim, playing, speed)
        self._snapshot = None
        self.last_sample = None  # (the previous preset's: maybe of another robot, another task dimension)

    def _write_gui(self) -> None:
        with self._quiet():
            title = self.titles[self.names.index(self.preset_file.name)]
            gui_mod.show_preset(
                self.gui,
                title,
                self.case,
                [c.label for c in self.preset_file.cases],
                self.motion_mode,
                self.preset_file.opening.try_this,
            )
            if self.figure is None:
                self.gui.figure.caption.content = legend_markdown(None, self.preset_file.base.title)
            gui_mod.write_values(self.gui, values_from_params(self.case.params))
            whole_arm_panel.show_note(self.gui.whole_arm, self.case.robot, self.case.params.whole_arm)
            write_contact(self.gui.contact, self.case.table("contact"))
        self._show_objects()
        self._update_readout()

    def _apply_values(self) -> None:
        g = self.gui
        with self._quiet():
            gui_mod.show_layout(g)
        try:
            params = params_from_values(gui_mod.read_values(g), self.case.params)
            check_robot(self.case.robot, params.whole_arm)  # e.g. "nullspace" on an arm with no null space
            self.sim.params = params
            with self._quiet():
                whole_arm_panel.show_note(g.whole_arm, self.case.robot, params.whole_arm)
        except (ParameterError, ZeroDivisionError) as err:
            self.view.notify("Parameters not applied", f"{err}. The previous values stay in force.")
            with self._quiet():
                gui_mod.write_values(g, values_from_params(self.sim.params))
        labels = [c.label for c in self.preset_file.cases]
        shown = values_from_params(self.sim.params)
        same = next((c for c in self.preset_file.cases if values_from_params(c.params) == shown), None)
        with self._quiet():
            if same is None:
                gui_mod.mark_edited(g, labels)
            else:  # the sliders are a case again (e.g. K_o typed back to 100): say which
                self.case = same
                gui_mod.show_case(g, labels, same.label)
        self._update_readout()

    def _apply_contact(self) -> None:
        """The Contact folder's values into the simulation (between steps), or a notice and the old ones."""
        try:
            self.sim.contact = read_contact(self.gui.contact, self.sim.contact)
        except ParameterError as err:
            self.view.notify("Contact not applied", f"{err}. The previous values stay in force.")
            with self._quiet():
                write_contact(self.gui.contact, self.sim.contact)

    def _rebuild_motion(self, initial: bool = False) -> None:
        """The object's motion for the current mode (a dragged LED starts where the object is now)."""
        current = None if initial else self._object_position()
        mode = self.motion_mode
        at = None if current is None else tuple(float(c - x) for c, x in zip(current, self.sim.x0_world))
        spec = self.case.obj if mode == DRAG else self.gui.motion.build(mode, self.case.obj, at)
        self.sim.motion = make_motion(mode, spec, self.sim.x0_world, self.sim.t, current)

    def _rebuild_sensor(self, model: str) -> None:
        """The sensor of ``model`` as the Sensor folder shows it (a fresh one: its history restarts)."""
        self.sim.sensor = self.gui.sensor.build(model, self.case.sensor).build(self.sim.dt)

    def _restart(self) -> None:
        self.sim.reset()
        self.history.clear()
        self.error = None
        self._withheld = None
        self._rebuild_motion(initial=True)
        self._place_handle(self.sim.motion.state(0.0).position)
        self.last_sample = None
        self._snapshot = None

    # ----- scene -----
    def _build_scene(self) -> None:
        self.view.scene.reset()
        self.figures.scene_paths = []
        self.scene = build_scene(
            self.view.scene,
            self.robot,
            self.case.q0,
            on_drag=lambda p, grab: self.post(ev.LedDragged(p, grab)),
            on_click=lambda p: self.post(ev.FloorClicked(p)),
            three_d=self.dim == 3,
            grabs=self.grabs,
        )
        self.contact_view = add_contact_nodes(self.view.scene)
        with self._quiet():
            self.gui.orbit.value = self.dim == 3  # a 3-D arm is seen from any side; a planar one from above
            self.gui.plots.show_dim(self.dim)
        for client in self.view.clients():
            self.aim(client)

    def aim(self, client) -> None:
        """The camera on the arm (any thread: reads only values fixed at preset load): top-down for a
        planar arm, where it stays unless *Orbit* is ticked (its moves post "camera", the loop puts
        it back); from the front and above for a 3-D one (Orbit ticked: free). A narrow canvas (a phone
        upright, ``narrow_view``) gets its panel minimized once and a camera fitted to it."""
        cam = client.camera
        size = (cam.image_width, cam.image_height)
        aim = self.camera_target
        if is_narrow(*size) and self.frame_points is not None:  # a phone: panel minimized, camera fitted
            aim = fit_camera(self.frame_points, float(cam.fov), size[0] / size[1], self.dim == 3)
            if client.client_id not in self._collapsed:
                self._collapsed.add(client.client_id)
                client.gui.main_panel.minimize()  # (a narrow desktop window's dock)
                collapse_bottom_sheet(client)  # (a phone's sheet)
        self.aimed[client.client_id] = (size, aim)
        aim_camera(client, aim)
        if client.client_id not in self._cameras:
            self._cameras.add(client.client_id)
            client.camera.on_update(lambda _: self.post(ev.CameraMoved(client)))

    def narrow_resized(self, client) -> bool:
        """``client``'s canvas is narrow and not the size its camera was last aimed for (its first
        report after the connect, or a phone turned)."""
        cam = client.camera
        size = (cam.image_width, cam.image_height)
        aimed = self.aimed.get(client.client_id)
        return is_narrow(*size) and (aimed is None or aimed[0] != size)

    # ----- the loop (one tick per frame, on the scheduler's thread) -----
    def tick(self, now: float) -> None:
        """Drain the events (commands to our worker), mirror its newest snapshot, publish one frame."""
        if self._stop.is_set():  # stopped while it was being added: leave the schedule
            self.scheduler.remove(self)
            return
        try:
            self._drain()
            self.figures.poll(self.preset_file.name)
            self.recording.poll(now)
            answered = self.receive()
            self.publish(now, answered)
            if answered:  # the frame showing an input's effect goes out now, not in viser's next window
                self.view.flush()
        except VbicError as err:  # a bad preset or input: say so, keep serving
            self.view.notify("Error", str(err))
        except Exception as err:  # a bug must not take the tab's loop down with it
            self._set_playing(False)
            self.error = f"internal error: {type(err).__name__}: {err}"
            self.view.notify("Simulation paused", self.error)

    def receive(self) -> bool:
        """Mirror the newest snapshot from our worker (never waiting: the scheduler ticks every session);
        True if it is the one that shows the last input (asked for by ``_drain``)."""
        if not self.fresh:
            snap, answered = self.link.take(), False
        else:  # after an input: when the snapshot showing it arrives, tick at once (not a period later)
            snap, answered = self.link.take_showing(self.fresh)
            hurry = lambda: self.scheduler.hurry(self, answer=True)  # noqa: E731
            if answered:
                self.fresh = 0
            elif not self.link.on_answer(self.fresh, hurry):  # it arrived just now: tick again at once
                hurry()
        self.link.request(later=self.scheduler.later)  # the next one, ready for the next tick
        self.apply_snapshot(snap)
        return answered

    def _sync(self, wait: float = 1.0) -> None:
        """Mirror a snapshot that shows every command sent so far (waiting up to ``wait`` s)."""
        self.apply_snapshot(self.link.take(self.link.request(fresh=True), wait=wait))

    def apply_snapshot(self, snap: Snapshot | None) -> None:
        if snap is None or snap.epoch != self.sim.epoch:
            return  # nothing new, or from before our last reset
        old, self._snapshot = self._snapshot, snap
        self.scheduler.load.physics_late(snap.lag)  # physics first: a late worker thins every tab's frames
        self.sim.mirror(snap)
        for sample in snap.samples:
            self.history.push(sample)
        self.last_sample = snap.last
        self.pacing.rtf = snap.rtf
        # a paused run's snapshots repeat the same state: nothing to draw (the page can go idle)
        self._changed |= old is None or snap.steps != old.steps or bool(snap.samples) or snap.x_obj != old.x_obj
        if snap.error_count > self._errors_seen:  # diverged (the worker paused it)
            self._errors_seen = snap.error_count
            self.pacing.playing = True  # so that _set_playing updates the button
            self._set_playing(False)  # (first: whoever sees the error sees the session paused)
            self.error = snap.error
            self.history.clear()
            self.view.notify("Simulation paused", f"{snap.error}. Change the parameters, or press 'Reset to preset'.")

    def _object_position(self) -> tuple[float, float]:
        """The object's true position now (from the worker's last snapshot)."""
        if self._snapshot is not None:
            return self._snapshot.x_obj
        return self.sim.motion.state(self.sim.t).position

    # ----- reproduce figure (in the process pool) -----
    @property
    def figure(self) -> FigureRun | None:
        """The shown figure (always of the shown preset)."""
        return self.figures.figure

    @property
    def snapshot(self) -> Snapshot | None:
        """The worker's newest snapshot this session has mirrored (None before the first)."""
        return self._snapshot
