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
from typing import Any, Union, get_args

from ..mat2 import Vec2


@dataclass(frozen=True)
class ValuesEdited:
    """An impedance slider or checkbox moved (``key`` names it); the loop reads them all back."""

    key: str


@dataclass(frozen=True)
class PresetChosen:
    title: str


@dataclass(frozen=True)
class CaseChosen:
    label: str


@dataclass(frozen=True)
class MotionEdited:
    """The Motion dropdown chose ``mode``, or (None) one of the chosen motion's sliders moved."""

    mode: str | None = None


@dataclass(frozen=True)
class SensorEdited:
    """The Sensor dropdown chose ``name``, or (None) one of the sensor's controls moved."""

    name: str | None = None


@dataclass(frozen=True)
class LedDragged:
    """The LED's gizmo was dragged to ``position`` (world x, y in m, inside the floor)."""

    position: Vec2


@dataclass(frozen=True)
class FloorClicked:
    """The floor was clicked at ``position`` (world x, y in m): the LED jumps there (a step input)."""

    position: Vec2


@dataclass(frozen=True)
class PlayPressed:
    """Play/Pause toggled."""


@dataclass(frozen=True)
class SingleStepPressed:
    """One control period, then paused."""


@dataclass(frozen=True)
class ResetPressed:
    """Reset to preset."""


@dataclass(frozen=True)
class SpeedEdited:
    """The Speed slider moved (the loop reads it)."""


@dataclass(frozen=True)
class ViewReset:
    client: Any  # the viser ClientHandle whose camera to aim


@dataclass(frozen=True)
class ReproducePressed:
    """Reproduce figure (``mine``: with the sliders as one more case)."""

    mine: bool = False


@dataclass(frozen=True)
class FigureStyleEdited:
    """The figure's *Show eq. 14* box."""


@dataclass(frozen=True)
class CameraMoved:
    client: Any  # the viser ClientHandle whose camera moved (the top-down lock)


@dataclass(frozen=True)
class DownloadPressed:
    client: Any  # the viser ClientHandle to send the CSV to
    what: str = "csv"  # "csv" | "png" (the shown figure's)


Event = Union[  # noqa: UP007 (get_args needs the Union object)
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
]
EVENT_TYPES: tuple[type, ...] = get_args(Event)
Post = Callable[[Event], None]


def exhaustive(handlers: Mapping[type, Callable]) -> dict[type, Callable]:
    """``handlers`` as a dispatch table, or TypeError naming the event types missing or unknown."""
    missing = [t.__name__ for t in EVENT_TYPES if t not in handlers]
    unknown = [getattr(t, "__name__", str(t)) for t in handlers if t not in EVENT_TYPES]
    if missing or unknown:
        raise TypeError(f"event dispatch not exhaustive: missing {missing}, unknown {unknown}")
    return dict(handlers)
