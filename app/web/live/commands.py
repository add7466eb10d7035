"""The worker link's vocabulary: typed commands to one session's physics, and the messages on a pipe.

A session changes its simulation only by a ``PhysicsCommand`` (``LivePhysics.apply``); the viser
process and a worker talk only in the ``ToWorker`` and ``Answers`` messages below, pickled on the
worker's pipe in the order they were sent (so a frame request is answered after every command sent
before it). Each is a frozen dataclass: a type checker sees every field, and ``apply`` and the
worker's ``dispatch`` match on the class, so a message of any other type is a ``TypeError``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ...run.object_tracks import ObjectTrack
    from ...scenario.contact import ContactParams
    from ...scenario.objects import Motion
    from ...scenario.params import ControlParams
    from ...scenario.sensor import ObjectSensor
    from .snapshot import Snapshot

__all__ = [
    "AddObject",
    "Answers",
    "Close",
    "Do",
    "Drag",
    "DragObject",
    "FrameRequest",
    "FrameRequests",
    "Open",
    "PhysicsCommand",
    "Place",
    "Play",
    "RemoveObject",
    "Reset",
    "SetContact",
    "SetMotion",
    "SetObjectMotion",
    "SetParams",
    "SetSensor",
    "Speed",
    "Step",
    "ToWorker",
]

frozen = dataclass(frozen=True, slots=True)


# ----- commands to one session's physics (LivePhysics.apply) -----
@frozen
class SetParams:
    """New control parameters (the sliders), from the next step on."""

    params: ControlParams


@frozen
class SetMotion:
    """A new object motion (the Motion folder, or the LED put in *drag*)."""

    motion: Motion


@frozen
class SetSensor:
    """A new sensor (the Sensor folder): a fresh one, its history empty."""

    sensor: ObjectSensor


@frozen
class SetContact:
    """The object's body (the Contact folder)."""

    contact: ContactParams


@frozen
class Drag:
    """The dragged LED's target, m (world frame, the task space's d floats)."""

    target: tuple[float, ...]


@frozen
class Place:
    """The dragged LED put at ``point`` at once, m (a click on the floor)."""

    point: tuple[float, ...]


@frozen
class Play:
    """Run in real time × speed (True) or pause (False)."""

    playing: bool


@frozen
class Speed:
    """Simulated seconds per wall second."""

    speed: float


@frozen
class Step:
    """Pause and run ``steps`` control periods at once (the *Step* button: 1)."""

    steps: int


@frozen
class Reset:
    """Back to t = 0; snapshots are numbered ``epoch`` from now on (older ones are ignored)."""

    epoch: int


@frozen
class AddObject:
    """One more object, n + 1 (the Objects folder): its motion, its own fresh sensor, its radius."""

    track: ObjectTrack


@frozen
class RemoveObject:
    """Object ``index`` (1 … n) gone; the ones after it move down one."""

    index: int


@frozen
class SetObjectMotion:
    """A new motion for object ``index`` (1 … n; object 0's is ``SetMotion``)."""

    index: int
    motion: Motion


@frozen
class DragObject:
    """Dragged object ``index``'s (1 … n) target, m (world frame, the task space's d floats)."""

    index: int
    target: tuple[float, ...]


PhysicsCommand = (
    SetParams | SetMotion | SetSensor | SetContact | Drag | Place | Play | Speed | Step | Reset
    | AddObject | RemoveObject | SetObjectMotion | DragObject
)  # fmt: skip


# ----- the viser process → a worker -----
@frozen
class Open:
    """Session ``sid``'s simulation, to step from now on (again on a preset switch: it replaces the last).

    state: the ``Simulation``'s attributes but its robot (the worker has its own ``Robot`` of that name).
    """

    sid: int
    robot: str
    state: dict[str, Any]
    epoch: int
    playing: bool
    speed: float


@frozen
class Close:
    """Session ``sid`` is gone (its tab closed)."""

    sid: int


@frozen
class Do:
    """``command`` applied to session ``sid``'s physics."""

    sid: int
    command: PhysicsCommand


@frozen
class FrameRequest:
    """A snapshot of session ``sid``, answering request ``n``: at once if ``fresh`` (the frame showing an
    input), else at the session's next quantum."""

    sid: int
    n: int
    fresh: bool


@frozen
class FrameRequests:
    """Several sessions' requests that are not fresh, in one write: (sid, n) each."""

    requests: tuple[tuple[int, int], ...]


ToWorker = Open | Close | Do | FrameRequest | FrameRequests


# ----- a worker → the viser process -----
@frozen
class Answers:
    """Snapshots answering frame requests: (sid, n, snapshot) each."""

    answers: tuple[tuple[int, int, Snapshot], ...]
