"""What a tab asks of its session: one small frozen dataclass per kind of event.

GUI and scene callbacks build one of these and ``post`` it; the session's loop
dispatches on its type through a table that ``exhaustive`` checks at import time
(every event type handled, nothing else), so adding an event without its handler
fails at once, not when a user first presses the button.

Values here have already passed the client boundary (``boundary.py``).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import field, make_dataclass
from typing import Any, Union


def _event(name: str, doc: str, /, **fields: Any) -> type:
    """A frozen dataclass ``name`` (its ``doc``) with ``fields``: name=type, or name=(type, default)."""
    spec = [(k, *v[:1], field(default=v[1])) if isinstance(v, tuple) else (k, v) for k, v in fields.items()]
    cls = make_dataclass(name, spec, frozen=True)
    cls.__module__, cls.__doc__ = __name__, doc
    return cls


# The events, one line each: what happened in the tab, and what it carries.
ValuesEdited = _event(
    "ValuesEdited", "An impedance slider or checkbox moved (``key`` names it); the loop reads them all back.", key=str
)
PresetChosen = _event("PresetChosen", "The Preset dropdown chose the preset titled ``title``.", title=str)
CaseChosen = _event("CaseChosen", "The Case dropdown chose the case labelled ``label``.", label=str)
MotionEdited = _event(
    "MotionEdited",
    "The Motion dropdown chose ``mode``, or (None) one of the chosen motion's sliders moved.",
    mode=(str | None, None),
)
SensorEdited = _event(
    "SensorEdited",
    "The Sensor dropdown chose ``name``, or (None) one of the sensor's controls moved.",
    name=(str | None, None),
)
LedDragged = _event(
    "LedDragged",
    "The LED's gizmo was dragged to ``position`` (world x, y, and z for a 3-D arm, in m; inside its box).",
    position=tuple[float, ...],
)
FloorClicked = _event(
    "FloorClicked",
    "The floor was clicked at ``position`` (world x, y, and z for a 3-D arm: the hand's height; m): the LED jumps"
    " there (a step input).",
    position=tuple[float, ...],
)
PlayPressed = _event("PlayPressed", "Play/Pause toggled.")
SingleStepPressed = _event("SingleStepPressed", "One control period, then paused.")
ResetPressed = _event("ResetPressed", "Reset to preset.")
SpeedEdited = _event("SpeedEdited", "The Speed slider moved (the loop reads it).")
ViewReset = _event("ViewReset", "Aim the camera of ``client`` (a viser ClientHandle) again.", client=Any)
ReproducePressed = _event(
    "ReproducePressed", "Reproduce figure (``mine``: with the sliders as one more case).", mine=(bool, False)
)
FigureStyleEdited = _event("FigureStyleEdited", "The figure's *Show eq. 14* box.")
CameraMoved = _event(
    "CameraMoved", "The camera of ``client`` (a viser ClientHandle) moved (the top-down lock).", client=Any
)
DownloadPressed = _event(
    "DownloadPressed",
    'Download the shown figure to ``client`` (a viser ClientHandle) as ``what``: "csv" or "png".',
    client=Any,
    what=(str, "csv"),
)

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
