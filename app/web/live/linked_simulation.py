"""A session's simulation as the session sees it: its own copy, and the worker's state as last mirrored.

The worker process steps the real ``Simulation`` (``worker.py``); the session keeps the copy it built,
never stepped, for what it set (parameters, motion, sensor, contact) and what is fixed (robot, dt, X(0),
X_d), and ``state``, a ``Mirrored`` record of the worker's t, steps, joints and contact peaks as of the
last snapshot. Every change (the four setters, ``reset``, ``drag``, ``place``, ``pace``) is applied to
the copy and sent to the worker as a typed command (``commands.py``), in order on the session's
``Link``. ``LinkedSimulation`` declares every name it has (``__slots__`` and properties): reading or
writing any other is an ``AttributeError``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from ...physics.plant import JointState
from ...physics.robot import Robot
from ...run.object_tracks import ObjectTrack, add_object, remove_object
from ...run.simulation import Simulation
from ...scenario.contact import ContactParams
from ...scenario.objects import DraggedObject, Motion
from ...scenario.params import ControlParams
from ...scenario.sensor import ObjectSensor
from .commands import (
    AddObject,
    Drag,
    DragObject,
    Open,
    Place,
    Play,
    RemoveObject,
    Reset,
    SetContact,
    SetMotion,
    SetObjectMotion,  # fmt: skip
    SetParams,
    SetSensor,
    Speed,
    Step,
)
from .snapshot import Snapshot

if TYPE_CHECKING:
    from .physics_link import Link

__all__ = ["LinkedSimulation", "Mirrored"]


@dataclass(frozen=True)
class Mirrored:
    """The worker's simulation as of the last snapshot a session took: simulated time t, s; control
    steps since the reset; the joints θ, θ̇; the largest |F_c| of the current or last touch, and since
    the reset, N."""

    t: float
    steps: int
    joints: JointState
    contact_peak: float
    contact_run_peak: float

    @classmethod
    def of(cls, sim: Simulation | Snapshot) -> Mirrored:
        return cls(sim.t, sim.steps, sim.joints, sim.contact_peak, sim.contact_run_peak)


class LinkedSimulation:
    """A ``Simulation`` stepped by a worker: the session's copy (never stepped here) for what the session
    set, ``state`` for what the worker did; every change goes to both."""

    __slots__ = ("_sim", "_link", "epoch", "state")

    def __init__(self, sim: Simulation, link: Link, epoch: int, playing: bool, speed: float) -> None:
        self._sim, self._link, self.epoch = sim, link, epoch
        self.state = Mirrored.of(sim)
        state = {k: v for k, v in vars(sim).items() if k != "robot"}  # the worker has its own Robot
        link.send(Open(link.sid, sim.robot.name, state, epoch, playing, speed))

    def reopen(self, sim: Simulation, playing: bool, speed: float) -> LinkedSimulation:
        """The same link for a new simulation (another preset or case); older snapshots are ignored."""
        return LinkedSimulation(sim, self._link, self.epoch + 1, playing, speed)

    # ----- what the session built: fixed for the simulation's life -----
    @property
    def robot(self) -> Robot:
        return self._sim.robot

    @property
    def dt(self) -> float:
        """The control period, s."""
        return self._sim.dt

    @property
    def x0_world(self) -> tuple[float, ...]:
        """X(0): the tip at q0, m."""
        return self._sim.x0_world

    @property
    def x_desired_world(self) -> tuple[float, ...]:
        """X_d = X(0) + the parameters' offset, m."""
        return self._sim.x_desired_world

    # ----- what the session sets (each a command to the worker) -----
    @property
    def params(self) -> ControlParams:
        return self._sim.params

    @params.setter
    def params(self, params: ControlParams) -> None:
        self._sim.params = params
        self._link.do(SetParams(params))

    @property
    def motion(self) -> Motion:
        return self._sim.motion

    @motion.setter
    def motion(self, motion: Motion) -> None:
        self._sim.motion = motion
        self._link.do(SetMotion(motion))

    @property
    def sensor(self) -> ObjectSensor:
        return self._sim.sensor

    @sensor.setter
    def sensor(self, sensor: ObjectSensor) -> None:
        self._sim.sensor = sensor
        self._link.do(SetSensor(sensor))

    @property
    def objects(self) -> tuple:
        """Objects 1 … n (``[[objects]]``, and those the Objects folder added: ``ObjectTrack``)."""
        return self._sim.objects

    @property
    def sight(self):
        """The camera's line of sight (``line_of_sight.Sight``; None: it sees every object)."""
        return self._sim.sight

    def add_object(self, track: ObjectTrack) -> None:
        """Object n + 1, here and in the worker (which steps its own copy of ``track``)."""
        add_object(self._sim, track)
        self._link.do(AddObject(track))

    def remove_object(self, index: int) -> None:
        """Object ``index`` (1 … n) gone, here and in the worker (ValueError naming it if none)."""
        remove_object(self._sim, index)
        self._link.do(RemoveObject(index))

    def set_object_motion(self, index: int, motion: Motion) -> None:
        """Object ``index``'s (1 … n) motion, from the next step on."""
        self._sim.objects[index - 1].motion = motion
        self._link.do(SetObjectMotion(index, motion))

    def drag_object(self, index: int, target: tuple[float, ...]) -> None:
        """Dragged object ``index``'s (1 … n) target, m."""
        motion = self._sim.objects[index - 1].motion
        if isinstance(motion, DraggedObject):
            motion.target = tuple(target)
        self._link.do(DragObject(index, tuple(target)))

    @property
    def contact(self) -> ContactParams:
        return self._sim.contact

    @contact.setter
    def contact(self, contact: ContactParams) -> None:
        self._sim.contact = contact
        self._link.do(SetContact(contact))

    # ----- what the worker did, as of the last snapshot (``state``) -----
    @property
    def t(self) -> float:
        return self.state.t

    @property
    def steps(self) -> int:
        return self.state.steps

    @property
    def joints(self) -> JointState:
        return self.state.joints

    @property
    def contact_peak(self) -> float:
        return self.state.contact_peak

    @property
    def contact_run_peak(self) -> float:
        return self.state.contact_run_peak

    def mirror(self, snapshot: Snapshot) -> None:
        self.state = Mirrored.of(snapshot)

    # ----- commands -----
    def reset(self) -> None:
        """Back to t = 0 here and in the worker; snapshots from before are ignored (their epoch)."""
        self._sim.reset()
        self.state = Mirrored.of(self._sim)
        self.epoch += 1
        self._link.do(Reset(self.epoch))

    def pace(self, command: Play | Speed | Step) -> None:
        """A pacing command for the worker: play or pause, the speed, n steps at once (pausing)."""
        if not isinstance(command, Play | Speed | Step):
            raise TypeError(f"not a pacing command: {command!r}")
        self._link.do(command)

    def drag(self, target: tuple[float, ...]) -> None:
        if isinstance(self._sim.motion, DraggedObject):
            self._sim.motion.target = target
        self._link.do(Drag(tuple(target)))

    def place(self, point: tuple[float, ...]) -> None:
        if isinstance(self._sim.motion, DraggedObject):
            self._sim.motion.place(point)
        self._link.do(Place(tuple(point)))
