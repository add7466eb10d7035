"""The frame a session publishes: the scene, the plots, the status line and the eq. 14 read-out.

One frame is one ``atomic()`` batch with only what changed since the last (a paused, untouched
session sends nothing but its status); plots, status, read-out and trails refresh at their own
rates, each thinning with the frames when the scheduler thins them.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ...physics.robot import LinkPose
from ...physics.whole_arm import chain_positions, clearance
from ..panel import events as ev
from ..panel import whole_arm_panel
from ..panel.contact_panel import contact_status
from ..panel.motion_modes import DRAG
from ..panel.readout_text import analysis_markdown, status_markdown
from ..scene.contact_view import draw_contact
from ..scene.draw import draw
from ..scene.objects_view import ObjectsFrame, ObjectsLayout, build_objects, draw_objects
from ..scene.scene import SceneFrame
from ..viser_ext.pose_wire import send_markdown
from .frame_claims import Claims, claims_of
from .guard import frame_problem

__all__ = [
    "HISTORY_HZ",
    "HISTORY_SECONDS",
    "PLOT_FRAMES",
    "PLOT_HZ",
    "Publishing",
    "READOUT_FRAMES",
    "READOUT_PERIOD",
    "STATUS_FRAMES",
    "STATUS_PERIOD",
    "TRAIL_FRAMES",
    "TRAIL_HZ",
    "TRAIL_SECONDS",
]

# Tuning constants (what chose each value: docs/performance.md, "The tuning constants").
PLOT_HZ = 5.0  # live plot refreshes/s, at most: viser re-sends a chart whole (~36 KB for the six) on each
STATUS_PERIOD, READOUT_PERIOD = 0.25, 1.0  # s between status / eq. 14 read-out refreshes (the read-out costs ~1 ms)
HISTORY_SECONDS, HISTORY_HZ = 10.0, 25.0  # the live plots' window, s, and its samples/s (the worker samples at 25 Hz)
TRAIL_SECONDS = 3.0  # s of path the trails show: the recent motion, not the whole run's scribble
TRAIL_HZ = 10.0  # trail redraws/s, at most: each sends its two polylines whole
# ... and, while the frames are thinned, each at most once per this many frames: they thin with the frames
PLOT_FRAMES, STATUS_FRAMES, READOUT_FRAMES, TRAIL_FRAMES = 8.0, 10.0, 20.0, 4.0


class Publishing:
    """The publishing half of ``Session`` (a mixin: the state is declared in ``Session.__init__``)."""

    def _preset_nodes(self, n_spheres: int, fresh: bool) -> None:
        """The nodes a preset brings: its link spheres, its objects 1 … n and camera (``objects_view``);
        the old ones removed unless the scene is ``fresh`` (rebuilt for another robot)."""
        old = None if fresh else self.link_spheres
        self.link_spheres = whole_arm_panel.build_spheres(self.view.scene, n_spheres, old)
        self._object_nodes(fresh)

    def _object_nodes(self, fresh: bool) -> None:
        """Objects 1 … n's nodes and drag handles, and the camera's (the old ones removed unless ``fresh``)."""
        drag = lambda k, p, grab: self.post(ev.ObjectDragged(k, p, grab))  # noqa: E731
        self.objects_view = build_objects(self.view.scene, self.objects_view, self.sim, fresh, drag, self.grabs)

    def _trails(self, now: float) -> tuple[np.ndarray, np.ndarray]:
        """The trails, redrawn at TRAIL_HZ, once per TRAIL_FRAMES frames at most (at once after the history
        restarts)."""
        cleared = (id(self.history), self.history.cleared)
        period = self.scheduler.load.every(1.0 / TRAIL_HZ, TRAIL_FRAMES)
        if self._trail is None or self._trail[0] != cleared or self._gates.due("trails", now, period):
            self._trail = (cleared, self.history.trails(TRAIL_SECONDS, self.dim))
        return self._trail[1]

    def _claims(self) -> Claims:
        """What the frame of the newest snapshot shows and its status says (``frame_claims``)."""
        s, sim = self.last_sample, self.sim
        if s is None:
            return Claims(peak=sim.contact_peak, run_peak=sim.contact_run_peak)
        f_contact = s.f_contact[:2] if sim.contact.enabled else (0.0, 0.0)  # (planar only)
        claims = claims_of(s.inside, sim.params.virtual, f_contact, sim.contact_peak, sim.contact_run_peak)
        if sim.params.law.kind != "vbic":  # apf within rho0, cbf's filter active: its force acts
            claims = dataclasses.replace(claims, engaged=claims.inside)
        return claims

    def _frame(self, now: float, claims: Claims) -> SceneFrame:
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
            sim.params.law.radius(sim.params.virtual.r),  # the sphere, or apf's rho0, cbf's r_min circle
            trail_ee,
            trail_obj,
            gizmo_follows=self.motion_mode != DRAG,
            x_obj_seen=None if s is None or s.x_obj_seen_world == s.x_obj_world else s.x_obj_seen_world,
            engaged=claims.engaged,
            keep_clear=self.led_path,
        )

    def publish(self, now: float, answered: bool = False) -> None:
        """One frame in one batch; only what changed (a paused, untouched session sends nothing but
        its status); plots at PLOT_HZ, status and read-out at theirs, each thinning with the frames.
        ``answered``: the frame shows the last input's effect, and its status with it (a Single step's
        new t, a pause: not up to a status period later, 1-2.5 s while the frames are thinned)."""
        if self._stop.is_set():  # the tab is closing: its handles are gone
            return
        gates, load = self._gates, self.scheduler.load
        changed, self._changed = self._changed, False
        self._plots_stale |= changed
        status_due = gates.due("status", now, load.every(STATUS_PERIOD, STATUS_FRAMES)) or answered
        if not changed and not status_due and not self._plots_stale:
            self.scene_wait.drawn(False)  # (a tick after a held run's first frame: its scene stays still)
            return
        claims = self._claims()
        status_due |= claims.stated() != self._stated  # the scene changes what the status says: in this frame
        scene_frame = self._frame(now, claims)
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
                if self.objects_view is not None:  # objects 1 … n, the camera's lines of sight
                    follows = tuple(e.mode != DRAG for e in self.objects.entries)  # (a dragged one's stays put)
                    draw_objects(self.objects_view, self.last_sample, scene_frame.x_ee, scene_frame.x_obj, follows)
                r_spheres = self.sim.params.whole_arm.r
                if self.recording.keeping:  # (objects 1 … n and the camera as they are now)
                    seen = ObjectsFrame.of(self.last_sample), ObjectsLayout.of(self.sim)
                    self.recording.keep(now, scene_frame, links, r_spheres, self.sim.contact, f_contact, *seen)
            if problem is None and self._plots_stale and gates.due("plots", now, plot_period):
                self._plots_stale = False  # (the last change too, though nothing else changed since)
                self.gui.plots.publish(self.history, self.sim.x_desired_world)
            if status_due:
                self._update_status(scene_frame, claims)
            entered_or_left = scene_frame.inside != self._readout_inside
            due = scene_frame.inside and gates.due("readout", now, load.every(READOUT_PERIOD, READOUT_FRAMES))
            if problem is None and (entered_or_left or due):
                self._update_readout()
                self._readout_inside = scene_frame.inside
        self.scene_wait.drawn(changed)  # (a new arm's run plays once its tabs have drawn its first frames)

    def _withhold(self, problem: str) -> None:
        """A frame that is not finite is never drawn: pause, say what, until Reset (or new values)."""
        self._set_playing(False)
        self.history.clear()
        self.last_sample = None
        self.error = f"not drawn: {problem}"
        if self._withheld != problem:  # said once, not every frame (until Reset)
            self._withheld = problem
            self.view.notify("Simulation paused", f"{self.error}. Change the parameters, or press 'Reset to preset'.")

    def _update_status(self, f: SceneFrame, claims: Claims) -> None:
        """The status line, from the claims the frame ``f`` is drawn with (sent in the same batch)."""
        p = self.pacing
        near_singular = self.last_sample is not None and self.last_sample.near_singular
        text = status_markdown(
            self.sim.t,
            p.playing,
            p.speed,
            p.rtf,
            claims.inside,
            self.error,
            near_singular,
            self.scheduler.load.notice(),
            engaged=claims.engaged,
            law=self.sim.params.law.kind,
        ) + self._clearance_line(f)
        f_contact = (claims.f_contact, 0.0)
        contact = contact_status(self.sim.contact, f_contact, claims.peak, claims.run_peak)
        send_markdown(self.gui.status, text + "  \n" + contact)
        self._stated = claims.stated()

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
