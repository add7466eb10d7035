"""One session's live physics, paced by the wall clock, wherever it runs (a worker process).

``LivePhysics`` owns a ``Simulation`` and its pacing: ``advance(now)`` runs the control
steps that wall time × speed owes since the last call (at most ``pacing.MAX_CATCH_UP``
of simulated time at once), keeps the samples the live plots need (HISTORY_HZ), and
``snapshot()`` returns what one rendered frame shows, as a small picklable ``Snapshot``.
Commands (``apply``, the typed ``commands.PhysicsCommand``) are the only way in: new parameters,
motion, sensor or contact, a drag, play/pause, speed, a single step, a reset.

Pacing here and not in the viser process is what puts physics first: a worker keeps
every simulation at real time whether or not the frames of its tabs are published.
"""

from __future__ import annotations

import time

from ...exceptions import DivergenceError
from ...physics.plant import JointState
from ...physics.robot import Robot
from ...run.compiled_window import CompiledWindow
from ...run.object_tracks import add_object, object_sensor, remove_object, set_sensor
from ...run.simulation import Simulation, StepSample
from ...scenario.objects import DraggedObject
from .commands import (
    AddObject,
    Drag,
    DragObject,
    PhysicsCommand,
    Place,
    Play,
    RemoveObject,
    Reset,
    SetContact,
    SetMotion,  # fmt: skip
    SetObjectMotion,
    SetParams,
    SetSensor,
    Speed,
    Step,
)
from .pacing import Pacing
from .snapshot import Snapshot

__all__ = ["HISTORY_HZ", "MAX_PENDING", "LivePhysics", "restore"]

HISTORY_HZ = 25.0  # samples per second kept for the live plots and trails
MAX_PENDING = 250  # samples held for a view that does not ask for frames (10 s at 25 Hz)


class LivePhysics:
    """A Simulation advanced in real time × speed; commands in, snapshots out."""

    def __init__(self, sim: Simulation, epoch: int = 0, playing: bool = True, speed: float = 1.0) -> None:
        self.sim = sim
        self.pacing = Pacing(speed=speed, playing=playing)
        self.epoch = epoch
        self.every = max(1, round(1.0 / (HISTORY_HZ * sim.dt)))
        self.pending: list[StepSample] = []
        self.last: StepSample | None = None
        self.error: str | None = None
        self.error_count = 0
        self._last_advance = time.perf_counter()
        self.window = CompiledWindow()  # the steps' compiled loop (where the simulation fits it)

    # ----- commands -----
    def apply(self, command: PhysicsCommand) -> None:
        """Apply one command (``commands.py``) between two steps; a ``TypeError`` if it is none of them."""
        sim = self.sim
        match command:
            case SetParams(params):
                sim.params = params
            case SetMotion(motion):
                sim.motion = motion
            case SetSensor(sensor):
                if sim.sensor_origin is not None and hasattr(sensor, "place"):  # its ranges (``[sensor] kind``)
                    sensor.place(sim.sensor_origin)
                set_sensor(sim, sensor)  # (and each object's own of the same device)
            case SetContact(contact):
                sim.contact = contact
            case Drag(point) | Place(point):
                what = type(command).__name__.lower()
                if not isinstance(sim.motion, DraggedObject):
                    raise ValueError(f"a {what} of an object that is not dragged ({type(sim.motion).__name__})")
                if len(point) != len(sim.motion.target):  # (the session drops these: a point of another arm's space)
                    raise ValueError(f"a {len(point)}-D {what} for a {len(sim.motion.target)}-D object")
                if isinstance(command, Drag):
                    sim.motion.target = point
                else:
                    sim.motion.place(point)
            case AddObject(track):  # its own sensor of the device the others have now (the folder's)
                track.sensor = object_sensor(
                    getattr(sim.sensor, "spec", sim.sensor), len(sim.objects) + 1, sim.dt, sim.sensor_origin
                )
                add_object(sim, track)
            case RemoveObject(index):
                remove_object(sim, int(index))
            case SetObjectMotion(index, motion):
                _track(sim, index).motion = motion
            case DragObject(index, point):
                dragged = _track(sim, index).motion
                if not isinstance(dragged, DraggedObject) or len(point) != len(dragged.target):
                    raise ValueError(f"a drag of object {index}, which is not dragged or not {len(point)}-D")
                dragged.target = tuple(point)
            case Play(playing):
                self.pacing.playing = bool(playing)
                self._last_advance = time.perf_counter()
            case Speed(speed):
                self.pacing.speed = float(speed)
            case Step(steps):
                self.pacing.playing = False
                self._run(int(steps))
            case Reset(epoch):
                sim.reset()
                self.epoch = int(epoch)
                self.pending.clear()
                self.last, self.error = None, None
                self.pacing.budget = 0.0
            case _:
                raise TypeError(f"not a physics command: {command!r}")

    # ----- time -----
    def advance(self, now: float) -> None:
        """Run the steps owed since the last call (nothing while paused, or if ``now`` is not after the
        last call: a fresh frame request advanced it past the moment its worker's wake-up began)."""
        if now <= self._last_advance:
            return
        wall, self._last_advance = now - self._last_advance, now
        if not self.pacing.playing:
            return
        done = self._run(self.pacing.owed_steps(min(wall, 0.5), self.sim.dt))
        self.pacing.measure(wall, done * self.sim.dt)

    def _run(self, n: int) -> int:
        """n steps: in compiled calls where the simulation ``fits`` the window (``compiled_window``), else
        (and for a step the window stops before) one ``Simulation.step`` each."""
        sim, every, done, window, sample = self.sim, self.every, 0, self.window, None
        try:
            while done < n:
                if window.fits(sim):
                    ran, last = window.advance(sim, n - done, every, self.pending)
                    if ran:
                        done, sample = done + ran, last
                        continue
                sample = sim.step()
                done += 1
                if sim.steps % every == 0:
                    self.pending.append(sample)
            if done:
                sim.check_finite(sample)  # nothing non-finite leaves the worker
                self.last = sample
                if len(self.pending) > MAX_PENDING:
                    del self.pending[: len(self.pending) - MAX_PENDING]
        except DivergenceError as err:
            self.fail(str(err))
        except Exception as err:  # a bug must not take the other sessions of the worker down
            self.fail(f"internal error: {type(err).__name__}: {err}")
        return done

    def fail(self, message: str) -> None:
        """Pause with ``message``: the next snapshot carries it (and a new error count) to the tab."""
        self.error, self.error_count = message, self.error_count + 1
        self.pacing.playing = False
        self.pending.clear()
        self.last = None

    # ----- out -----
    def snapshot(self, lag: float = 0.0) -> Snapshot:
        sim, p = self.sim, self.pacing
        spatial = sim.robot.task_dim == 3
        bodies = tuple(sim.robot.body_pose_tuples(sim.joints.q, rotations=spatial))
        samples, self.pending = tuple(self.pending), []
        x_obj = sim.motion.state(sim.t).position
        return Snapshot(
            self.epoch,
            sim.t,
            sim.steps,
            JointState(sim.joints.q.copy(), sim.joints.v.copy()),
            bodies,
            tuple(float(c) for c in x_obj),
            samples,
            self.last,
            p.playing,
            p.speed,
            p.rtf,
            self.error,
            self.error_count,
            sim.contact_peak,
            lag,
            sim.contact_run_peak,
        )


def _track(sim: Simulation, index: int):
    """Object ``index`` (1 … n) of ``sim``, or ValueError naming the index."""
    if not 1 <= index <= len(sim.objects):
        raise ValueError(f"object {index}: there are objects 1 … {len(sim.objects)} besides object 0")
    return sim.objects[index - 1]


def restore(robot: Robot, state: dict) -> Simulation:
    """The Simulation a session built, from its attributes (all but the robot) and this process's Robot."""
    sim = object.__new__(Simulation)
    vars(sim).update(state)
    sim.robot = robot
    return sim
