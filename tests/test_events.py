"""The panel's events are plain frozen dataclasses, each a ``class`` statement a type checker reads, and the
session's dispatch table handles every one of them (``exhaustive``)."""

from __future__ import annotations

import ast
import dataclasses
import inspect

import pytest

from vbic_demo.web.panel import events as ev
from vbic_demo.web.session.handlers import Handlers


def test_every_event_is_a_frozen_dataclass_written_as_a_class():
    classes = {n.name for n in ast.parse(inspect.getsource(ev)).body if isinstance(n, ast.ClassDef)}
    assert {t.__name__ for t in ev.EVENT_TYPES} == classes, "every event a class statement of events.py"
    for kind in ev.EVENT_TYPES:
        assert dataclasses.is_dataclass(kind) and kind.__dataclass_params__.frozen, kind.__name__
    drag = ev.LedDragged((0.3, 0.2))
    with pytest.raises(dataclasses.FrozenInstanceError):
        drag.position = (0.0, 0.0)
    assert ev.DownloadPressed(None) == ev.DownloadPressed(None, "csv") and ev.MotionEdited().mode is None


def test_the_dispatch_table_names_what_it_lacks_or_does_not_know():
    assert set(Handlers.HANDLERS) == set(ev.EVENT_TYPES)
    partial = {t: print for t in ev.EVENT_TYPES if t is not ev.PlayPressed}
    with pytest.raises(TypeError, match=r"missing \['PlayPressed'\], unknown \[\]"):
        ev.exhaustive(partial)
    with pytest.raises(TypeError, match=r"unknown \['int'\]"):
        ev.exhaustive({**partial, ev.PlayPressed: print, int: print})
