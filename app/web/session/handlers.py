"""A session's event handlers: what each posted event does (on the scheduler's thread, in a tick).

The panel's and the scene's callbacks only post frozen events (``panel/events.py``); ``Handlers._drain``
takes them out of the inbox (the newest of each control: ``inbox.py``) and hands each to its handler
in ``HANDLERS``, which every event class has one of (``events.exhaustive``). The state they change is
the session's (``session.py``).
"""

from __future__ import annotations

import math
import time

import viser

from ...run.my_settings import with_my_settings
from ..live.commands import Play, Speed, Step
from ..panel import events as ev
from ..panel.motion_modes import DRAG
from ..panel.record_panel import MAX_SECONDS, MIN_SECONDS
from ..scene.draw import gizmo_dragged, place_gizmo
from ..scene.scene import scene_point
from ..scene.view import is_top_down
from .object_handlers import ObjectHandlers
from .tab_recording import TabScene

__all__ = ["Handlers"]


class Handlers(ObjectHandlers):
    """The handlers of ``Session`` (a mixin: the state is declared in ``Session.__init__``; the Objects
    folder's in ``ObjectHandlers``)."""

    def _drain(self) -> None:
        """Handle the inputs pending: the newest of each control, a flood's rest later (``inbox.py``); and
        play a run held for its scene once the tabs have drawn it (``scene_wait``: not an input)."""
        if self.scene_wait.answered() and self.pacing.playing:
            self.sim.pace(Play(True))
        if self.events.drain(self._handle):  # the frame after an input shows its effect: ask for a
            self.fresh = self.link.request(fresh=True)  # snapshot after the commands

    def _handle(self, event: ev.Event) -> None:
        self._changed |= not isinstance(event, ev.CameraMoved)  # (a camera move draws nothing)
        self.HANDLERS[type(event)](self, event)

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
        if e.grab is not None and e.grab <= self._grab_floor:  # a gesture begun before the last preset switch
            return
        gizmo_dragged(self.scene)
        self._to_drag_mode()
        self.sim.drag(e.position)

    def _on_click(self, e: ev.FloorClicked) -> None:
        if len(e.position) != self.dim:  # (as a drag: stale)
            return
        self._to_drag_mode()
        self.sim.place(e.position)
        self._place_handle(e.position)

    def _place_handle(self, position) -> None:
        """Show the LED's handle at ``position`` (world, m), once (``place_gizmo``), in a frame of its own:
        the frames drawn earlier and not sent yet (the handle on the moving LED) go out before it. Sent
        outside a frame it overtook them, and the handle stayed where the last of them put it."""
        with self.view.atomic():
            place_gizmo(self.scene, scene_point(position))

    def _on_play(self, _: ev.PlayPressed | None = None) -> None:
        g = self.gui
        playing = not self.pacing.playing
        if not (playing and self.scene_wait.held):  # (a run held for its scene plays when the page has it)
            self.sim.pace(Play(playing))
        if not playing:  # the samples the worker took before pausing are shown before we say paused
            self._sync()
        self.pacing.playing = playing
        g.play.label = "Pause" if self.pacing.playing else "Play"
        g.play.icon = viser.Icon.PLAYER_PAUSE if self.pacing.playing else viser.Icon.PLAYER_PLAY

    def _hold_run(self, first: bool = False) -> None:
        """Hold the new arm's run at t = 0 until every tab has drawn its scene (``scene_wait``; not the
        page's ``first``); before its reset."""
        if not first and self.scene_wait.hold(self.view.clients()):
            self.sim.pace(Play(False))

    def _on_single_step(self, _: ev.SingleStepPressed) -> None:
        self._set_playing(False)
        self.sim.pace(Step(1))

    def _on_reset(self, _: ev.ResetPressed) -> None:
        """The case as the preset defines it: its sliders, its object motion (a click or a drag had put
        the LED in *drag*), its sensor; the case dropdown on it (not "edited")."""
        self._load_preset(
            self.preset_file.name, case_index=[c.label for c in self.preset_file.cases].index(self.case.label)
        )
        self._set_playing(True)

    def _on_speed(self, _: ev.SpeedEdited) -> None:
        self.pacing.speed = float(self.gui.speed.value)
        self.sim.pace(Speed(self.pacing.speed))

    def _on_view_reset(self, e: ev.ViewReset) -> None:
        if e.client is not None:
            self.aim(e.client)

    def _on_reproduce(self, e: ev.ReproducePressed) -> None:
        self._start_figure(mine=e.mine)

    def _start_figure(self, mine: bool = False) -> None:
        """The preset's figure (``figure_job``); ``mine`` adds the sliders as they are now as one more case
        (the preset's object, the current parameters), named by what differs from the case on show."""
        mine = mine and not self.figures.running
        self.figures.start(with_my_settings(self.preset_file, self.case, self.sim.params) if mine else self.preset_file)

    def _on_download(self, e: ev.DownloadPressed) -> None:
        """The shown figure's CSV or PNG, saved at once (one click: not a toast with a link)."""
        if self.figure is not None:
            run = self.figure
            name, data = (
                (f"{run.preset}.png", run.png_bytes) if e.what == "png" else (f"{run.preset}.csv", run.csv_bytes)
            )
            for client in [e.client] if e.client is not None else self.view.clients():
                client.send_file_download(name, data, save_immediately=True)

    def _on_record(self, e: ev.RecordPressed) -> None:
        """The next N s of this scene (N from 2 to 30, the slider's range), downloaded to the tab that asked."""
        seconds = min(max(float(e.seconds), MIN_SECONDS), MAX_SECONDS) if math.isfinite(e.seconds) else MIN_SECONDS
        camera = None
        if e.client is not None:
            c = e.client.camera
            camera = (tuple(c.position), tuple(c.look_at), tuple(c.up_direction), float(c.fov))
        scene = TabScene(self.robot.name, tuple(self.case.q0), self.dim == 3, camera, f"{self.case.title} (recorded)")
        name = f"{self.preset_file.name}-recording"
        self.recording.start(e.client, seconds, scene, name, time.perf_counter())  # (the scheduler's clock)

    def _on_figure_style(self, _: ev.FigureStyleEdited) -> None:
        with self.view.atomic():
            self.figures.redraw()

    def _on_figure_view(self, e: ev.FigureViewEdited) -> None:
        self.figures.view_edited(e.client, e.open)

    def _on_camera(self, e: ev.CameraMoved) -> None:
        if self.dim == 2 and not self.gui.orbit.value and not is_top_down(e.client):
            self.aim(e.client)  # locked: a tilt (or a browser's own first view) goes back to the arm, top-down
        elif self.narrow_resized(e.client):
            self.aim(e.client)  # a narrow canvas reported (or resized): the camera fitted to it

    HANDLERS = ev.exhaustive(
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
            ev.RecordPressed: _on_record,
            ev.ObjectAdded: ObjectHandlers._on_object_added,
            ev.ObjectRemoved: ObjectHandlers._on_object_removed,
            ev.ObjectChosen: ObjectHandlers._on_object_chosen,
            ev.ObjectMotionEdited: ObjectHandlers._on_object_motion,
            ev.ObjectDragged: ObjectHandlers._on_object_drag,
            ev.FigureViewEdited: _on_figure_view,
        }
    )

    def _set_playing(self, playing: bool) -> None:
        if self.pacing.playing != playing:
            self._on_play()
