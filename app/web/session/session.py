"""One live simulation with its panel and scene.

GUI and scene callbacks only ``post`` events to a queue (and ask the scheduler for an
early tick). The scheduler's one thread ticks every session: a tick drains the queue
(parameters, motion, drags … are sent to the worker process that steps this session's
simulation in real time), mirrors the worker's newest snapshot, and publishes the scene
in one atomic batch (plots at ~5 Hz). The tick owns all the session's state.
"""

from __future__ import annotations

import queue
import threading
from concurrent.futures import Future
from contextlib import contextmanager

import numpy as np
import viser

from ...exceptions import ParameterError, VbicError
from ...physics.robot import LinkPose, Robot
from ...physics.whole_arm import chain_positions, clearance, measured_links
from ...run.factory import build_simulation
from ...run.my_settings import with_my_settings
from ...run.simulation import Simulation, StepSample
from ...scenario import preset as preset_io
from ...scenario.objects import DraggedObject
from ...scenario.preset import Preset, PresetFile
from ...scenario.whole_arm import check_robot
from ..live import physics_link
from ..live.figure_pool import POOL
from ..live.live_physics import Snapshot
from ..live.pacing import Pacing
from ..live.physics_link import LinkedSimulation, WorkerPool
from ..live.scheduler import SCHEDULER, Gates, Scheduler
from ..panel import events as ev
from ..panel import gui as gui_mod
from ..panel import whole_arm_panel
from ..panel.contact_panel import contact_status, read_contact, write_contact
from ..panel.controls import params_from_values, values_from_params
from ..panel.motion_modes import DRAG, make_motion
from ..panel.plots import History
from ..panel.readout_text import analysis_markdown, status_markdown
from ..panel.reproduce import FigureRun, clear_figure, legend_markdown, show_figure
from ..scene.contact_view import add_contact_nodes, draw_contact
from ..scene.scene import SceneFrame, build_scene, draw, gizmo_dragged, place_gizmo, scene_point, show_paths
from ..scene.view import View, aim_camera, camera_target, is_top_down
from ..viser_ext.pose_wire import send_markdown
from .guard import frame_problem

PLOT_HZ = 5.0  # live plots refreshed per second, at most: viser re-sends a chart whole on each update
# (uPlot data cannot be appended to through viser 1.1), ~36 KB for the six
STATUS_PERIOD, READOUT_PERIOD = 0.25, 1.0  # s between status / eq. 14 read-out refreshes, at least (the read-out
# solves the static balance, ~1 ms: 30 tabs at 2 Hz took ~7 % of the publishing thread)
HISTORY_SECONDS, HISTORY_HZ = 10.0, 25.0
TRAIL_SECONDS = 3.0
TRAIL_HZ = 10.0  # trail redraws per second, at most (each sends its two polylines whole; the samples come at 25 Hz)
# ... and, while the frames are thinned, each at most once per this many frames (at 20 frames/s: plots at
# 2.5 Hz, status 2 Hz, trails 5 Hz; at 4: every 2, 2.5 and 1 s). A fixed halving had kept 60 tabs at
# 4 frames/s refreshing their plots at 2.5 Hz: the viser process spent 61-66 % of a core, now 53-58 %
PLOT_FRAMES, STATUS_FRAMES, READOUT_FRAMES, TRAIL_FRAMES = 8.0, 10.0, 20.0, 4.0


class Session:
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
        self.events: queue.SimpleQueue = queue.SimpleQueue()
        self._stop = threading.Event()
        self.link = (workers or physics_link.pool()).link()  # the worker process that steps our simulation
        self.sim: LinkedSimulation | None = None
        self._snapshot: Snapshot | None = None
        self._fresh = 0  # frame request after an input, whose answer ticks us at once (0: none)
        self._errors_seen = 0
        self._gates = Gates()
        self._trail: tuple | None = None  # ((history, clears), trails) as last drawn (``_trails``)
        self._changed = True  # something to draw since the last frame
        self._plots_stale = True  # the plots have not shown the history's last change yet
        self._cameras: set[int] = set()  # clients whose camera moves we follow (the top-down lock)
        self._readout_inside = False  # the object was inside when the eq. 14 read-out was last written
        self._figure_job: tuple[int, Future] | None = None  # (token, future) of a Reproduce in the pool
        self._writer: threading.Thread | None = None
        self.pacing = Pacing()
        self.history = History(int(HISTORY_SECONDS * HISTORY_HZ))
        self.figure: FigureRun | None = None  # the shown figure (always of the shown preset)
        self.scene_paths: list = []  # the figure's paths on the floor
        self.last_sample: StepSample | None = None
        self.error: str | None = None
        title = titles[preset_names.index(preset_name)] if preset_name in preset_names else None
        self.gui = gui_mod.build_gui(view.gui, titles, self.post, title)
        self.robot: Robot | None = None
        self.scene = None
        self.link_spheres: whole_arm_panel.SphereNodes | None = None
        self.preset_file: PresetFile | None = None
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
        self._cancel_figure()
        self.link.close()

    @property
    def alive(self) -> bool:
        return self.scheduler.has(self) and not self._stop.is_set()

    # ----- preset and parameters (loop thread) -----
    def _load_preset(self, name: str, case_index: int | None = None) -> None:
        """Show preset ``name`` on ``case_index`` (default: the case its ``[app]`` opens on), in its own
        object motion."""
        previous = self.preset_file
        self.preset_file = preset_io.load(name)
        if previous is not None and previous.name != name:
            self._clear_figure()
        if case_index is None:
            case_index = self.preset_file.opening.case_index
        self.case: Preset = self.preset_file.cases[case_index]
        robot_changed = self.robot is None or self.robot.name != self.case.robot
        if robot_changed:
            self.robot = Robot(self.case.robot)
            self.dim = self.robot.task_dim  # 2: a planar arm, top-down; 3: the Panda, an orbit camera
        self._link_simulation(build_simulation(self.case, self.robot))
        self.motion_mode = self.case.obj.motion
        self.camera_target = camera_target(self.sim.x0_world, self.robot.reach)
        if robot_changed:
            self._build_scene()
        points = check_robot(self.case.robot, self.case.params.whole_arm)
        self.link_spheres = whole_arm_panel.build_spheres(
            self.view.scene, len(points), None if robot_changed else self.link_spheres
        )
        self._clearance_links = measured_links(self.robot.nq, points)
        self._write_gui()
        self._restart()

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
        if isinstance(self.sim.motion, DraggedObject):
            self.dragged = self.sim.motion  # our copy; the worker moves its own (LinkedSimulation.drag)

    def _rebuild_sensor(self, model: str) -> None:
        """The sensor of ``model`` as the Sensor folder shows it (a fresh one: its history restarts)."""
        self.sim.sensor = self.gui.sensor.build(model, self.case.sensor).build(self.sim.dt)

    def _restart(self) -> None:
        self.sim.reset()
        self.history.clear()
        self.error = None
        self._withheld: str | None = None  # the frame problem last told (guard.frame_problem)
        self._rebuild_motion(initial=True)
        place_gizmo(self.scene, scene_point(self.sim.motion.state(0.0).position))
        self.last_sample = None
        self._snapshot = None

    # ----- scene -----
    def _build_scene(self) -> None:
        self.view.scene.reset()
        self.scene_paths = []
        self.scene = build_scene(
            self.view.scene,
            self.robot,
            self.case.q0,
            on_drag=lambda p: self.post(ev.LedDragged(p)),
            on_click=lambda p: self.post(ev.FloorClicked(p)),
            three_d=self.dim == 3,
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
        it back); from the front and above for a 3-D one (Orbit ticked: free)."""
        aim_camera(client, self.camera_target)
        if client.client_id not in self._cameras:
            self._cameras.add(client.client_id)
            client.camera.on_update(lambda _: self.post(ev.CameraMoved(client)))

    # ----- the loop (one tick per frame, on the scheduler's thread) -----
    def tick(self, now: float) -> None:
        """Drain the events (commands to our worker), mirror its newest snapshot, publish one frame."""
        if self._stop.is_set():  # stopped while it was being added: leave the schedule
            self.scheduler.remove(self)
            return
        try:
            self._drain()
            if self._figure_job is not None:
                self._poll_figure()
            answered = self._receive()
            self._publish(now)
            if answered:  # the frame showing an input's effect goes out now, not in viser's next window
                self.view.flush()
        except VbicError as err:  # a bad preset or input: say so, keep serving
            self.view.notify("Error", str(err))
        except Exception as err:  # a bug must not take the tab's loop down with it
            self._set_playing(False)
            self.error = f"internal error: {type(err).__name__}: {err}"
            self.view.notify("Simulation paused", self.error)

    def _drain(self) -> None:
        handled = False
        while True:
            try:
                event = self.events.get_nowait()
            except queue.Empty:
                break
            self._handle(event)
            handled = True
        if handled:  # the frame after an input shows its effect: ask for a snapshot after the commands
            self._fresh = self.link.request(fresh=True)

    def _handle(self, event: ev.Event) -> None:
        self._changed |= not isinstance(event, ev.CameraMoved)  # (a camera move draws nothing)
        self._HANDLERS[type(event)](self, event)

    def _on_values(self, e: ev.ValuesEdited) -> None:
        if e.key == "contact":  # the Contact folder
            self._apply_contact()
        else:
            self._apply_values()

    def _on_preset(self, e: ev.PresetChosen) -> None:
        self._load_preset(self.names[self.titles.index(e.title)])

    def _on_case(self, e: ev.CaseChosen) -> None:
        labels = [c.label for c in self.preset_file.cases]
        if e.label in labels:  # (choosing the case again after editing sliders reloads it)
            self._load_preset(self.preset_file.name, case_index=labels.index(e.label))

    def _on_motion(self, e: ev.MotionEdited) -> None:
        if e.mode is not None:
            self.motion_mode = e.mode
            self.gui.motion.show_entry(e.mode)
        self._rebuild_motion()

    def _on_sensor(self, _: ev.SensorEdited) -> None:
        g = self.gui
        g.sensor.show_entry(g.sensor.dropdown.value)
        self._rebuild_sensor(g.sensor.dropdown.value)

    def _to_drag_mode(self) -> None:
        if self.motion_mode != DRAG:
            self.motion_mode = DRAG
            self._rebuild_motion()
            with self._quiet():
                self.gui.motion.dropdown.value = DRAG
                self.gui.motion.show_entry(DRAG)

    def _on_drag(self, e: ev.LedDragged) -> None:
        if len(e.position) != self.dim:  # from the scene before a switch to an arm of another dimension: stale
            return
        gizmo_dragged(self.scene)
        self._to_drag_mode()
        self.sim.drag(e.position)

    def _on_click(self, e: ev.FloorClicked) -> None:
        if len(e.position) != self.dim:  # (as a drag: stale)
            return
        self._to_drag_mode()
        self.sim.place(e.position)
        place_gizmo(self.scene, scene_point(e.position))

    def _on_play(self, _: ev.PlayPressed | None = None) -> None:
        g = self.gui
        playing = not self.pacing.playing
        self.sim.control("play", playing)
        if not playing:  # the samples the worker took before pausing are shown before we say paused
            self._sync()
        self.pacing.playing = playing
        g.play.label = "Pause" if self.pacing.playing else "Play"
        g.play.icon = viser.Icon.PLAYER_PAUSE if self.pacing.playing else viser.Icon.PLAYER_PLAY

    def _on_single_step(self, _: ev.SingleStepPressed) -> None:
        self._set_playing(False)
        self.sim.control("step", 1)

    def _on_reset(self, _: ev.ResetPressed) -> None:
        """The case as the preset defines it: its sliders, its object motion (a click or a drag had put
        the LED in *drag*), its sensor; the case dropdown on it (not "edited")."""
        self._load_preset(
            self.preset_file.name, case_index=[c.label for c in self.preset_file.cases].index(self.case.label)
        )
        self._set_playing(True)

    def _on_speed(self, _: ev.SpeedEdited) -> None:
        self.pacing.speed = float(self.gui.speed.value)
        self.sim.control("speed", self.pacing.speed)

    def _on_view_reset(self, e: ev.ViewReset) -> None:
        if e.client is not None:
            self.aim(e.client)

    def _on_reproduce(self, e: ev.ReproducePressed) -> None:
        self._start_figure(mine=e.mine)

    def _on_download(self, e: ev.DownloadPressed) -> None:
        """The shown figure's CSV or PNG, saved at once (one click: not a toast with a link)."""
        if self.figure is not None:
            run = self.figure
            name, data = (
                (f"{run.preset}.png", run.png_bytes) if e.what == "png" else (f"{run.preset}.csv", run.csv_bytes)
            )
            for client in [e.client] if e.client is not None else self.view.clients():
                client.send_file_download(name, data, save_immediately=True)

    def _on_figure_style(self, _: ev.FigureStyleEdited) -> None:
        if self.figure is not None:
            with self.view.atomic():
                show_figure(self.gui.figure.plots, self.figure, self.gui.figure.analytic.value)

    def _on_camera(self, e: ev.CameraMoved) -> None:
        if self.dim == 2 and not self.gui.orbit.value and not is_top_down(e.client):
            self.aim(e.client)  # locked: a tilt (or a browser's own first view) goes back to the arm, top-down

    _HANDLERS = ev.exhaustive(
        {
            ev.ValuesEdited: _on_values,
            ev.PresetChosen: _on_preset,
            ev.CaseChosen: _on_case,
            ev.MotionEdited: _on_motion,
            ev.SensorEdited: _on_sensor,
            ev.LedDragged: _on_drag,
            ev.FloorClicked: _on_click,
            ev.PlayPressed: _on_play,
            ev.SingleStepPressed: _on_single_step,
            ev.ResetPressed: _on_reset,
            ev.SpeedEdited: _on_speed,
            ev.ViewReset: _on_view_reset,
            ev.ReproducePressed: _on_reproduce,
            ev.DownloadPressed: _on_download,
            ev.FigureStyleEdited: _on_figure_style,
            ev.CameraMoved: _on_camera,
        }
    )

    def _set_playing(self, playing: bool) -> None:
        if self.pacing.playing != playing:
            self._on_play()

    def _receive(self) -> bool:
        """Mirror the newest snapshot from our worker (never waiting: the scheduler ticks every session);
        True if it is the one that shows the last input (asked for by ``_drain``)."""
        if not self._fresh:
            snap, answered = self.link.take(), False
        else:  # after an input: when the snapshot showing it arrives, tick at once (not a period later)
            snap, answered = self.link.take_showing(self._fresh)
            hurry = lambda: self.scheduler.hurry(self, answer=True)  # noqa: E731
            if answered:
                self._fresh = 0
            elif not self.link.on_answer(self._fresh, hurry):  # it arrived just now: tick again at once
                hurry()
        self.link.request(later=self.scheduler.later)  # the next one, ready for the next tick
        self._apply(snap)
        return answered

    def _sync(self, wait: float = 1.0) -> None:
        """Mirror a snapshot that shows every command sent so far (waiting up to ``wait`` s)."""
        self._apply(self.link.take(self.link.request(fresh=True), wait=wait))

    def _apply(self, snap: Snapshot | None) -> None:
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

    # ----- publishing -----
    def _trails(self, now: float) -> tuple[np.ndarray, np.ndarray]:
        """The trails, redrawn at TRAIL_HZ, once per TRAIL_FRAMES frames at most (at once after the history
        restarts)."""
        cleared = (id(self.history), self.history.cleared)
        period = self.scheduler.load.every(1.0 / TRAIL_HZ, TRAIL_FRAMES)
        if self._trail is None or self._trail[0] != cleared or self._gates.due("trails", now, period):
            self._trail = (cleared, self.history.trails(TRAIL_SECONDS, self.dim))
        return self._trail[1]

    def _frame(self, now: float) -> SceneFrame:
        sim, s, snap = self.sim, self.last_sample, self._snapshot
        if snap is None:
            bodies = sim.robot.body_poses(sim.joints.q)
        else:  # the worker's forward kinematics
            bodies = [LinkPose(name, p, yaw, q) for name, p, yaw, q in snap.bodies]  # (floats: relative_pose's)
        tip = next(b.position for b in bodies if b.name == sim.robot.tip_frame_name)
        obj = self._object_position()
        f_virtual, inside = (s.f_virtual, s.inside) if s is not None else ((0.0,) * self.dim, False)
        trail_ee, trail_obj = self._trails(now)
        return SceneFrame(
            bodies,
            tuple(float(c) for c in tip[: self.dim]),
            obj,
            sim.x_desired_world,
            f_virtual,
            inside,
            sim.params.virtual.r,
            trail_ee,
            trail_obj,
            gizmo_follows=self.motion_mode != DRAG,
            x_obj_seen=None if s is None or s.x_obj_seen_world == s.x_obj_world else s.x_obj_seen_world,
        )

    def _publish(self, now: float) -> None:
        """One frame in one batch; only what changed (a paused, untouched session sends nothing but
        its status); plots at PLOT_HZ, status and read-out at theirs, each thinning with the frames."""
        if self._stop.is_set():  # the tab is closing: its handles are gone
            return
        gates, load = self._gates, self.scheduler.load
        changed, self._changed = self._changed, False
        self._plots_stale |= changed
        status_due = gates.due("status", now, load.every(STATUS_PERIOD, STATUS_FRAMES))
        if not changed and not status_due and not self._plots_stale:
            return
        scene_frame = self._frame(now)
        if (problem := frame_problem(scene_frame)) is not None:
            self._withhold(problem)
            changed = False  # nothing of this frame is drawn
        plot_period = load.every(1.0 / PLOT_HZ, PLOT_FRAMES)
        with self.view.atomic():
            if changed:
                draw(self.scene, scene_frame)
                links = self.last_sample.links if self.last_sample is not None else None
                whole_arm_panel.draw_spheres(self.link_spheres, links, self.sim.params.whole_arm.r)
                f_contact = self.last_sample.f_contact[:2] if self.last_sample is not None else (0.0, 0.0)
                draw_contact(self.contact_view, self.sim.contact, scene_frame.x_ee, f_contact)  # (planar only)
            if problem is None and self._plots_stale and gates.due("plots", now, plot_period):
                self._plots_stale = False  # (the last change too, though nothing else changed since)
                self.gui.plots.publish(self.history, self.sim.x_desired_world)
            if status_due:
                self._update_status(scene_frame)
            entered_or_left = scene_frame.inside != self._readout_inside
            due = scene_frame.inside and gates.due("readout", now, load.every(READOUT_PERIOD, READOUT_FRAMES))
            if problem is None and (entered_or_left or due):
                self._update_readout()
                self._readout_inside = scene_frame.inside

    def _withhold(self, problem: str) -> None:
        """A frame that is not finite is never drawn: pause, say what, until Reset (or new values)."""
        self._set_playing(False)
        self.history.clear()
        self.last_sample = None
        self.error = f"not drawn: {problem}"
        if self._withheld != problem:  # said once, not every frame (until Reset)
            self._withheld = problem
            self.view.notify("Simulation paused", f"{self.error}. Change the parameters, or press 'Reset to preset'.")

    def _update_status(self, f: SceneFrame) -> None:
        p = self.pacing
        near_singular = self.last_sample is not None and self.last_sample.near_singular
        text = status_markdown(
            self.sim.t, p.playing, p.speed, p.rtf, f.inside, self.error, near_singular, self.scheduler.load.notice()
        ) + self._clearance_line(f)
        f_contact = self.last_sample.f_contact[:2] if self.last_sample is not None else (0.0, 0.0)  # (planar only)
        contact = contact_status(self.sim.contact, f_contact, self.sim.contact_peak)
        send_markdown(self.gui.status, text + "  \n" + contact)

    def _clearance_line(self, f: SceneFrame) -> str:
        """The LED's clearance to links 1..n−1 (and any link carrying a sphere), as the CSV's ``clearance``."""
        gap = clearance(chain_positions(self.robot, self.sim.joints.q), self._clearance_links, f.x_obj)
        return f"  \nclearance LED ↔ links: {100.0 * gap:.1f} cm"

    def _update_readout(self) -> None:
        sim = self.sim
        obj = np.array(self._object_position())
        x_ee = np.array(self.last_sample.x_ee_world if self.last_sample else sim.x0_world)
        depth = max(0.0, sim.params.virtual.r - float(np.linalg.norm(obj - x_ee)))
        inside = self.last_sample is not None and self.last_sample.inside
        to_obj = obj - np.array(sim.x_desired_world)
        text = analysis_markdown(sim.params, sim.dt, depth, to_obj, obj - x_ee, held_inside=inside)
        send_markdown(self.gui.readout, text)

    # ----- reproduce figure (in the process pool) -----
    def _start_figure(self, mine: bool = False) -> None:
        """One figure per session at a time, run in the pool process (see figure_pool); ``mine`` adds
        the sliders as they are now as one more case (the preset's object, the current parameters)."""
        if self._figure_job is not None:
            self.view.notify("Reproduce figure", "already running for this tab", color="yellow")
            return
        presets = self.preset_file
        if mine:  # one more case, named by what differs from the case on show ("K_o = 300 N/m")
            presets = with_my_settings(presets, self.case, self.sim.params)
        self._figure_job = POOL.submit(presets)
        g = self.gui
        g.reproduce.disabled = g.figure.reproduce_mine.disabled = True
        g.progress.value = 0.0
        g.progress.visible = True
        g.figure.caption.content = legend_markdown(None, presets.base.title, running=True)

    def _poll_figure(self) -> None:
        """Progress of this session's figure; show it when done (called every tick)."""
        token, future = self._figure_job
        g = self.gui
        if not future.done():
            value = round(100.0 * POOL.progress(token))
            if value != g.progress.value:
                g.progress.value = value
            return
        self._figure_job = None
        POOL.forget(token)
        g.reproduce.disabled = g.figure.reproduce_mine.disabled = False
        g.progress.visible = False
        try:
            run = future.result()
            if run.preset == self.preset_file.name:  # (a figure of a preset left meanwhile is dropped)
                self._show_figure(run)
        except VbicError as err:
            self.view.notify("Reproduce figure failed", str(err))
        except Exception as err:  # the pool process died, or a bug in the figure: say so, keep serving
            self.view.notify("Reproduce figure failed", f"{type(err).__name__}: {err}")

    def _cancel_figure(self) -> None:
        if self._figure_job is not None:
            POOL.cancel(*self._figure_job)  # queued: never runs; running: stops at its next progress report
            self._figure_job = None

    def _show_figure(self, run: FigureRun) -> None:
        self.figure = run
        g = self.gui.figure
        with self.view.atomic():
            show_figure(g.plots, run, g.analytic.value)
            g.caption.content = legend_markdown(run, run.title)
            g.analytic.visible = run.has_analytic
            self.gui.download.disabled = g.download_png.disabled = False
            self.scene_paths = show_paths(self.view.scene, self.scene_paths, run.paths if _has_path(run) else ())

    def _clear_figure(self) -> None:
        """The figure belongs to its preset: gone (and any run for it cancelled) when the preset changes."""
        self._cancel_figure()
        self.figure = None
        g = self.gui
        g.reproduce.disabled = g.figure.reproduce_mine.disabled = False
        g.progress.visible = False
        clear_figure(g.figure.plots)
        g.download.disabled = g.figure.download_png.disabled = True
        self.scene_paths = show_paths(self.view.scene, self.scene_paths, ())


def _has_path(run: FigureRun) -> bool:
    return any(p.xy for p in run.panels)
