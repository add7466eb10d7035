"""What a tab asks of its session: one small frozen dataclass per kind of event.

GUI and scene callbacks build one of these and ``post`` it; the session's loop
dispatches on its type through a table that ``exhaustive`` checks at import time
(every event type handled, nothing else), so adding an event without its handler
fails at once, not when a user first presses the button.

Values here have already passed the client boundary (``boundary.py``).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Union

__all__ = [
    "EVENT_TYPES",
    "CameraMoved",
    "CaseChosen",
    "DownloadPressed",
    "Event",
    "FigureStyleEdited",
    "FigureViewEdited",
    "FloorClicked",
    "LedDragged",
    "MotionEdited",
    "ObjectAdded",
    "ObjectChosen",
    "ObjectDragged",
    "ObjectMotionEdited",
    "ObjectRemoved",
    "PlayPressed",
    "Post",
    "PresetChosen",
    "RecordPressed",
    "ReproducePressed",
    "ResetPressed",
    "SensorEdited",
    "SingleStepPressed",
    "SpeedEdited",
    "ValuesEdited",
    "ViewReset",
    "exhaustive",
]

event = dataclass(frozen=True)  # every event: a frozen dataclass, its fields what it carries


# The events: what happened in the tab (the docstring), and what it carries (the fields).
@event
class ValuesEdited:
    """An impedance slider or checkbox moved (``key`` names it); the loop reads them all back."""

    key: str


@event
class PresetChosen:
    """The Preset dropdown chose the preset titled ``title``."""

    title: str


@event
class CaseChosen:
    """The Case dropdown chose the case labelled ``label``."""

    label: str


@event
class MotionEdited:
    """The Motion dropdown chose ``mode``, or (None) one of the chosen motion's sliders moved."""

    mode: str | None = None


@event
class SensorEdited:
    """The Sensor dropdown chose ``name``, or (None) one of the sensor's controls moved."""

    name: str | None = None


@event
class LedDragged:
    """The LED's gizmo was dragged to ``position`` (world x, y, and z for a 3-D arm, in m; inside its box) in
    the ``grab``-th gesture on it (``scene.Grabs``; None: not from the page's handle)."""

    position: tuple[float, ...]
    grab: int | None = None


@event
class FloorClicked:
    """The floor was clicked at ``position`` (world x, y, and z for a 3-D arm: the hand's height; m): the LED
    jumps there (a step input)."""

    position: tuple[float, ...]


@event
class PlayPressed:
    """Play/Pause toggled."""


@event
class SingleStepPressed:
    """One control period, then paused."""


@event
class ResetPressed:
    """Reset to preset."""


@event
class SpeedEdited:
    """The Speed slider moved (the loop reads it)."""


@event
class ViewReset:
    """Aim the camera of ``client`` (a viser ClientHandle) again."""

    client: Any


@event
class ReproducePressed:
    """Reproduce figure (``mine``: with the sliders as one more case)."""

    mine: bool = False


@event
class FigureStyleEdited:
    """The figure's *Show eq. 14* box."""


@event
class CameraMoved:
    """The camera of ``client`` (a viser ClientHandle) moved (the top-down lock)."""

    client: Any


@event
class DownloadPressed:
    """Download the shown figure to ``client`` (a viser ClientHandle) as ``what``: "csv" or "png"."""

    client: Any
    what: str = "csv"


@event
class RecordPressed:
    """Record the next ``seconds`` s (2 to 30) of the scene, downloaded to ``client`` (a viser ClientHandle)."""

    client: Any
    seconds: float


@event
class ObjectAdded:
    """The Objects folder's *Add object*: one more object (at most four in all)."""


@event
class ObjectRemoved:
    """The Objects folder's *Remove object*: object ``index`` (1 … n; object 0, the LED, stays) gone."""

    index: int


@event
class ObjectChosen:
    """The Objects folder's dropdown chose object ``index`` (1 … n): its motion controls shown."""

    index: int


@event
class ObjectMotionEdited:
    """The chosen object's Motion dropdown chose ``mode``, or (None) one of its motion's sliders moved."""

    mode: str | None = None


@event
class ObjectDragged:
    """Object ``index``'s (1 … n) handle was dragged to ``position`` (world x, y, and z for a 3-D arm, m;
    inside its box) in the ``grab``-th gesture on a handle (``scene.Grabs``)."""

    index: int
    position: tuple[float, ...]
    grab: int | None = None


@event
class FigureViewEdited:
    """The large figure view opened (``open`` True) or closed (False) by ``client``, or (None) the text size
    chosen."""

    client: Any
    open: bool | None = None


EVENT_TYPES: tuple[type, ...] = (
    ValuesEdited,
    PresetChosen,
    CaseChosen,
    MotionEdited,
    SensorEdited,
    LedDragged,
    FloorClicked,
    PlayPressed,
    SingleStepPressed,
    ResetPressed,
    SpeedEdited,
    ViewReset,
    ReproducePressed,
    DownloadPressed,
    FigureStyleEdited,
    CameraMoved,
    RecordPressed,
    ObjectAdded,
    ObjectRemoved,
    ObjectChosen,
    ObjectMotionEdited,
    ObjectDragged,
    FigureViewEdited,
)
Event = Union[EVENT_TYPES]  # noqa: UP007 (a Union of the classes above, for annotations)
Post = Callable[[Event], None]


def exhaustive(handlers: Mapping[type, Callable]) -> dict[type, Callable]:
    """``handlers`` as a dispatch table, or TypeError naming the event types missing or unknown."""
    missing = [t.__name__ for t in EVENT_TYPES if t not in handlers]
    unknown = [getattr(t, "__name__", str(t)) for t in handlers if t not in EVENT_TYPES]
    if missing or unknown:
        raise TypeError(f"event dispatch not exhaustive: missing {missing}, unknown {unknown}")
    return dict(handlers)
