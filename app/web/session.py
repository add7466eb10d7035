"""One live simulation with its panel and scene: the loop thread owns all state.

GUI and scene callbacks only ``post`` events to a queue. Each frame (~30 Hz)
the loop drains the queue, advances the physics by wall time × speed in 1 ms
control steps, and publishes the scene in one atomic batch (plots at ~10 Hz).
"""

from __future__ import annotations

import queue
import threading
import time
from concurrent.futures import Future
from contextlib import contextmanager

import numpy as np
import viser

from ..exceptions import DivergenceError, ParameterError, VbicError
from ..physics.robot import Robot
from ..physics.whole_arm import chain_positions, clearance, measured_links
from ..run.factory import build_simulation
from ..run.simulation import StepSample
from ..scenario import preset as preset_io
from ..scenario.objects import DraggedObject
from ..scenario.preset import Preset, PresetFile
from ..scenario.whole_arm import check_robot
from . import gui as gui_mod
from . import whole_arm_panel
from .controls import params_from_values, values_from_params
from .figure_pool import POOL
from .guard import frame_problem
from .motion_modes import DRAG, make_motion
from .pacing import Pacing
from .plots import History
from .readout_text import analysis_markdown, status_markdown
from .reproduce import FigureRun, show_figure
from .scene import SceneFrame, build_scene, draw
from .scheduler import FRAME_HZ, SCHEDULER, Gates, Scheduler
from .view import View, aim_camera

PLOT_HZ = 10.0  # live plots refreshed per second (5 when the server is busy)
STATUS_PERIOD, READOUT_PERIOD = 0.25, 0.5  # s between status / eq. 14 read-out refreshes
HISTORY_SECONDS, HISTORY_HZ = 10.0, 25.0
TRAIL_SECONDS = 3.0


class Session:
    """A simulation bound to one View (a tab, or all tabs with ``--shared``)."""

    def __init__(
        self,
        view: View,
        preset_name: str,
        preset_names: list[str],
        titles: list[str],
        scheduler: Scheduler | None = None,
    ) -> None:
        self.view = view
        self.names, self.titles = preset_names, titles
        self.events: queue.SimpleQueue = queue.SimpleQueue()
        self._stop = threading.Event()
        self.scheduler = scheduler or SCHEDULER
        self._gates = Gates()
        self._changed = True  # something to draw since the last frame
        self._figure_job: tuple[int, Future] | None = None  # (token, future) of a Reproduce in the pool
        self._writer: threading.Thread | None = None
        self.pacing = Pacing()
        self.history = History(int(HISTORY_SECONDS * HISTORY_HZ))
        self.figure: FigureRun | None = None
        self.last_sample: StepSample | None = None
        self.error: str | None = None
        title = titles[preset_names.index(preset_name)] if preset_name in preset_names else None
        self.gui = gui_mod.build_gui(view.gui, titles, self.post, title)
        self.robot: Robot | None = None
        self.scene = None
        self.link_spheres: whole_arm_panel.SphereNodes | None = None
        self._load_preset(preset_name, draggable=True)

    # ----- events (any thread) -----
    def post(self, kind: str, payload: object = None) -> None:
        if threading.current_thread() is self._writer:
            return  # the echo of our own write to a control (viser fires on_update synchronously)
        self.events.put((kind, payload))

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
        self._last_tick = time.perf_counter()
        self.scheduler.add(self)

    def stop(self, timeout: float = 2.0) -> None:
        """No tick runs after this returns (nor any publishing)."""
        self._stop.set()
        self.scheduler.remove(self, timeout)
        self._cancel_figure()

    @property
    def alive(self) -> bool:
        return self.scheduler.has(self) and not self._stop.is_set()

    # ----- preset and parameters (loop thread) -----
    def _load_preset(self, name: str, draggable: bool = False, case_index: int = 0) -> None:
        self.preset_file: PresetFile = preset_io.load(name)
        self.case: Preset = self.preset_file.cases[case_index]
        robot_changed = self.robot is None or self.robot.name != self.case.robot
        if robot_changed:
            self.robot = Robot(self.case.robot)
        self.sim = build_simulation(self.case, self.robot)
        self.motion_mode = DRAG if draggable else self.case.obj.motion
        x0 = self.sim.x0_world
        self.camera_target = ((0.5 * x0[0] + 0.15, 0.5 * x0[1]), 1.25 * self.robot.reach)
        if robot_changed:
            self._build_scene()
        points = check_robot(self.case.robot, self.case.params.whole_arm)
        self.link_spheres = whole_arm_panel.build_spheres(
            self.view.scene, len(points), None if robot_changed else self.link_spheres
        )
        self._clearance_links = measured_links(self.robot.nq, points)
        self._write_gui()
        self._restart()

    def _write_gui(self) -> None:
        with self._quiet():
            title = self.titles[self.names.index(self.preset_file.name)]
            gui_mod.show_preset(self.gui, title, self.case, [c.label for c in self.preset_file.cases], self.motion_mode)
            gui_mod.write_values(self.gui, values_from_params(self.case.params))
            whole_arm_panel.show_note(self.gui.whole_arm, self.case.robot, self.case.params.whole_arm)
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
        with self._quiet():
            gui_mod.mark_edited(g, [c.label for c in self.preset_file.cases])
        self._update_readout()

    def _rebuild_motion(self, initial: bool = False) -> None:
        """The object's motion for the current mode (a dragged LED starts where the object is now)."""
        current = None if initial else self.sim.motion.state(self.sim.t).position
        mode = self.motion_mode
        spec = self.case.obj if mode == DRAG else self.gui.motion.build(mode, self.case.obj)
        self.sim.motion = make_motion(mode, spec, self.sim.x0_world, self.sim.t, current)
        if isinstance(self.sim.motion, DraggedObject):
            self.dragged = self.sim.motion

    def _rebuild_sensor(self, model: str) -> None:
        """The sensor of ``model`` as the Sensor folder shows it (a fresh one: its history restarts)."""
        self.sim.sensor = self.gui.sensor.build(model, self.case.sensor).build(self.sim.dt)

    def _restart(self) -> None:
        self.sim.reset()
        self.history.clear()
        self.error = None
        self._rebuild_motion(initial=True)
        start = self.sim.motion.state(0.0).position
        self.scene.gizmo.position = (start[0], start[1], 0.0)
        self.last_sample = None
        self.pacing.budget = 0.0

    # ----- scene -----
    def _build_scene(self) -> None:
        self.view.scene.reset()
        self.scene = build_scene(
            self.view.scene,
            self.robot,
            self.case.q0,
            on_drag=lambda p: self.post("drag", p),
            on_click=lambda p: self.post("click", p),
        )
        for client in self.view.clients():
            self.aim(client)

    def aim(self, client) -> None:
        """Top-down camera on the arm (any thread: reads only values fixed at preset load)."""
        aim_camera(client, *self.camera_target)

    # ----- the loop (one tick per frame, on the scheduler's thread) -----
    def tick(self, now: float) -> None:
        """Drain the events, run the physics owed since the last tick, publish one frame."""
        wall, self._last_tick = now - self._last_tick, now
        if self._stop.is_set():  # stopped while it was being added: leave the schedule
            self.scheduler.remove(self)
            return
        try:
            self._drain()
            if self._figure_job is not None:
                self._poll_figure()
            advanced = self._advance(min(wall, 0.5)) if self.pacing.playing else 0.0
            if self.pacing.playing:
                self.pacing.measure(wall, advanced)
            self._publish(now)
        except VbicError as err:  # a bad preset or input: say so, keep serving
            self.view.notify("Error", str(err))
        except Exception as err:  # a bug must not take the tab's loop down with it
            self._set_playing(False)
            self.error = f"internal error: {type(err).__name__}: {err}"
            self.view.notify("Simulation paused", self.error)

    def _drain(self) -> None:
        while True:
            try:
                kind, payload = self.events.get_nowait()
            except queue.Empty:
                return
            self._handle(kind, payload)

    def _handle(self, kind: str, payload: object) -> None:
        g = self.gui
        self._changed = True
        if kind == "values":
            self._apply_values()
        elif kind == "preset":
            self._load_preset(self.names[self.titles.index(payload)])
        elif kind == "case":
            labels = [c.label for c in self.preset_file.cases]
            if payload in labels:  # (choosing the case again after editing sliders reloads it)
                self._load_preset(self.preset_file.name, case_index=labels.index(payload))
        elif kind == "motion":
            if payload is not None:
                self.motion_mode = payload
                g.motion.show_entry(payload)
            self._rebuild_motion()
        elif kind == "sensor":
            g.sensor.show_entry(g.sensor.dropdown.value)
            self._rebuild_sensor(g.sensor.dropdown.value)
        elif kind in ("drag", "click"):
            if self.motion_mode != DRAG:
                self.motion_mode = DRAG
                self._rebuild_motion()
                with self._quiet():
                    g.motion.dropdown.value = DRAG
                    g.motion.show_entry(DRAG)
            if kind == "click":
                self.dragged.place(payload)
                self.scene.gizmo.position = (payload[0], payload[1], 0.0)
            else:
                self.dragged.target = payload
        elif kind == "play":
            self.pacing.playing = not self.pacing.playing
            g.play.label = "Pause" if self.pacing.playing else "Play"
            g.play.icon = viser.Icon.PLAYER_PAUSE if self.pacing.playing else viser.Icon.PLAYER_PLAY
        elif kind == "single_step":
            self._set_playing(False)
            self._steps(1)
        elif kind == "reset":
            self._load_preset(
                self.preset_file.name,
                draggable=self.motion_mode == DRAG,
                case_index=[c.label for c in self.preset_file.cases].index(self.case.label),
            )
            self._set_playing(True)
        elif kind == "speed":
            self.pacing.speed = float(g.speed.value)
        elif kind == "reset_view" and payload is not None:
            self.aim(payload)
        elif kind == "reproduce":
            self._start_figure()
        elif kind == "download" and self.figure is not None:
            for client in [payload] if payload is not None else self.view.clients():
                client.send_file_download(f"{self.preset_file.name}.csv", self.figure.csv_bytes)

    def _set_playing(self, playing: bool) -> None:
        if self.pacing.playing != playing:
            self._handle("play", None)

    def _advance(self, wall: float) -> float:
        """Run the control steps wall × speed owes; returns the simulated seconds advanced."""
        return self._steps(self.pacing.owed_steps(wall, self.sim.dt)) * self.sim.dt

    def _steps(self, n: int) -> int:
        every = max(1, round(1.0 / (HISTORY_HZ * self.sim.dt)))
        sim = self.sim
        done = 0
        try:
            for _ in range(n):
                sample = sim.step()
                done += 1
                if sim.steps % every == 0:
                    self.history.push(sample)
            if done:
                sim.check_finite(sample)  # before the frame that would draw it
                self.last_sample = sample
                self._changed = True
        except DivergenceError as err:
            self.error = str(err)
            self._set_playing(False)
            self.history.clear()
            self.last_sample = None
            self.view.notify("Simulation paused", f"{err}. Change the parameters, or press 'Reset to preset'.")
        return done

    # ----- publishing -----
    def _frame(self) -> SceneFrame:
        sim, s = self.sim, self.last_sample
        bodies = sim.robot.body_poses(sim.joints.q)  # one forward kinematics for the whole frame
        tip = next(b.position for b in bodies if b.name == sim.robot.tip_frame_name)
        obj = sim.motion.state(sim.t).position
        f_virtual, inside = (s.f_virtual, s.inside) if s is not None else ((0.0, 0.0), False)
        trail_ee, trail_obj = self.history.trails(TRAIL_SECONDS)
        return SceneFrame(
            bodies,
            (float(tip[0]), float(tip[1])),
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
        its status); plots at PLOT_HZ, halved when the scheduler is stretching its frames."""
        if self._stop.is_set():  # the tab is closing: its handles are gone
            return
        gates, load = self._gates, self.scheduler.load
        changed, self._changed = self._changed, False
        status_due = gates.due("status", now, STATUS_PERIOD)
        if not changed and not status_due:
            return
        scene_frame = self._frame()
        if (problem := frame_problem(scene_frame)) is not None:
            self._withhold(problem)
            changed = False  # nothing of this frame is drawn
        plot_period = 1.0 / PLOT_HZ if load.frame_hz > 0.9 * FRAME_HZ else 2.0 / PLOT_HZ
        with self.view.atomic():
            if changed:
                draw(self.scene, scene_frame)
                links = self.last_sample.links if self.last_sample is not None else None
                whole_arm_panel.draw_spheres(self.link_spheres, links, self.sim.params.whole_arm.r)
                if gates.due("plots", now, plot_period):
                    self.gui.plots.publish(self.history, self.sim.x_desired_world)
            if status_due:
                self._update_status(scene_frame)
            if problem is None and scene_frame.inside and gates.due("readout", now, READOUT_PERIOD):
                self._update_readout()

    def _withhold(self, problem: str) -> None:
        """A frame that is not finite is never drawn: pause, say what, until Reset (or new values)."""
        self._set_playing(False)
        self.history.clear()
        self.last_sample = None
        if self.error != (error := f"not drawn: {problem}"):  # said once, not every frame
            self.error = error
            self.view.notify("Simulation paused", f"{error}. Change the parameters, or press 'Reset to preset'.")

    def _update_status(self, f: SceneFrame) -> None:
        p = self.pacing
        near_singular = self.last_sample is not None and self.last_sample.near_singular
        self.gui.status.content = status_markdown(
            self.sim.t, p.playing, p.speed, p.rtf, f.inside, self.error, near_singular, self.scheduler.load.notice()
        ) + self._clearance_line(f)

    def _clearance_line(self, f: SceneFrame) -> str:
        """The LED's clearance to links 1..n−1 (and any link carrying a sphere), as the CSV's ``clearance``."""
        gap = clearance(chain_positions(self.robot, self.sim.joints.q), self._clearance_links, f.x_obj)
        return f"  \nclearance LED ↔ links: {100.0 * gap:.1f} cm"

    def _update_readout(self) -> None:
        sim = self.sim
        obj = np.array(sim.motion.state(sim.t).position)
        x_ee = np.array(self.last_sample.x_ee_world if self.last_sample else sim.x0_world)
        depth = max(0.0, sim.params.virtual.r - float(np.hypot(*(obj - x_ee))))
        self.gui.readout.content = analysis_markdown(
            sim.params, sim.dt, depth, obj - np.array(sim.x_desired_world), obj - x_ee
        )

    # ----- reproduce figure (in the process pool) -----
    def _start_figure(self) -> None:
        """One figure per session at a time, run in the pool process (see figure_pool)."""
        if self._figure_job is not None:
            self.view.notify("Reproduce figure", "already running for this tab", color="yellow")
            return
        self._figure_job = POOL.submit(self.preset_file)
        g = self.gui
        g.reproduce.disabled = True
        g.progress.value = 0.0
        g.progress.visible = True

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
        g.reproduce.disabled = False
        g.progress.visible = False
        try:
            self._show_figure(future.result())
        except VbicError as err:
            self.view.notify("Reproduce figure failed", str(err))
        except Exception as err:  # the pool process died, or a bug in the figure: say so, keep serving
            self.view.notify("Reproduce figure failed", f"{type(err).__name__}: {err}")

    def _cancel_figure(self) -> None:
        if self._figure_job is not None:
            token, future = self._figure_job
            future.cancel()  # a figure still queued never runs; a running one is left to finish, unread
            POOL.forget(token)
            self._figure_job = None

    def _show_figure(self, run: FigureRun) -> None:
        self.figure = run
        with self.view.atomic():
            show_figure(self.gui.figure_plot, run)
            self.gui.download.disabled = False
