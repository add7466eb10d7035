"""Preset keys declared once, on the dataclass field they fill: type, range, default, GUI control.

A table's class is a frozen, keyword-only dataclass whose fields are ``key(...)``::

    @dataclass(frozen=True, kw_only=True)
    class Contact:
        radius: float = key("float", 0.05, lo=0.0, lo_open=True, control=Slider("radius (m)", 0.01, 0.3, 0.01))

``read(cls, table)`` validates a TOML table into an instance (unknown keys refused,
arrays read-only); ``controls(cls)`` lists the GUI controls; ``defaults(cls)`` the
raw values of its defaults. Preset validation, ``--set`` (it edits the raw table
before ``read``), the GUI and the session all read this one declaration.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..exceptions import ParameterError, PresetError
from ..mat2 import frozen
from .schema import REQUIRED, Table


class _Shown:
    """A control that shows the key's value as it is (a float, a bool, a string)."""

    def to_gui(self, value: Any) -> Any:
        return value

    def from_gui(self, value: Any) -> Any:
        return value


@dataclass(frozen=True)
class Slider(_Shown):
    """A GUI slider for a ``float`` key (``lo``..``hi`` is the slider's span, within the key's range)."""

    label: str
    lo: float
    hi: float
    step: float


@dataclass(frozen=True)
class IntSlider(Slider):
    """A GUI slider for an ``int`` key (the slider's float is rounded to the whole number it shows)."""

    def from_gui(self, value: Any) -> int:
        return int(round(float(value)))


@dataclass(frozen=True)
class AngleSlider:
    """A GUI slider in degrees for a 2-vector ``direction`` key (shown as its angle from +x)."""

    label: str
    lo: float = -180.0
    hi: float = 180.0
    step: float = 5.0

    def to_gui(self, value: Any) -> float:
        return math.degrees(math.atan2(float(value[1]), float(value[0])))

    def from_gui(self, value: float) -> np.ndarray:
        angle = math.radians(value)
        return frozen([math.cos(angle), math.sin(angle)])


@dataclass(frozen=True)
class Checkbox(_Shown):
    """A GUI checkbox for a ``bool`` key."""

    label: str


@dataclass(frozen=True)
class Dropdown(_Shown):
    """A GUI dropdown for a ``str`` key with ``choices``."""

    label: str


@dataclass(frozen=True)
class DiagonalSlider:
    """A GUI slider for a 2×2 ``matrix`` key: the slider is both diagonal entries (isotropic)."""

    label: str
    lo: float
    hi: float
    step: float

    def to_gui(self, value: Any) -> float:
        return float(value[0][0])

    def from_gui(self, value: float) -> np.ndarray:
        return frozen(np.diag([value, value]))


Control = Slider | AngleSlider | Checkbox | Dropdown | DiagonalSlider
KINDS = ("float", "int", "bool", "str", "names", "vector", "points", "matrix")


@dataclass(frozen=True)
class Key:
    """How one preset key is read: ``kind`` (one of KINDS), default (REQUIRED: must be given),
    range ``lo``..``hi`` (``lo_open``: lo itself refused), ``length`` of a vector (and the size of a
    matrix or point; None: the task dimension d of the table, a default padded with zeros), ``choices``
    of a string, ``nonzero`` (a vector must not be all zeros), the GUI ``control`` (None: none),
    and ``doc`` (meaning and unit)."""

    kind: str
    default: Any = REQUIRED
    lo: float = -math.inf
    hi: float = math.inf
    lo_open: bool = False
    length: int | None = None
    choices: tuple[str, ...] = ()
    nonzero: bool = False
    control: Control | None = None
    doc: str = ""

    def read(self, table: Table, name: str) -> Any:
        """The validated value of key ``name`` of ``table`` (PresetError naming it otherwise)."""
        if self.default is None and name not in table.data:  # an optional key: None when absent
            table.used.add(name)
            return None
        if self.kind == "float":
            return table.take_float(name, self.default, lo=self.lo, hi=self.hi, lo_open=self.lo_open)
        if self.kind == "int":
            value = table.take_float(name, self.default, lo=self.lo, hi=self.hi, lo_open=self.lo_open)
            if value != int(value):
                table.fail(name, f"expected a whole number, got {value:g}")
            return int(value)
        if self.kind == "bool":
            return table.take_bool(name, self.default)
        if self.kind == "str":
            return table.take_str(name, self.default, choices=self.choices)
        if self.kind == "names":
            return table.take_names(name, self.default)
        dim = self.length or table.dim
        default = self.default if self.default is REQUIRED else _sized(self.kind, self.default, dim)
        if self.kind == "vector":
            value = table.take_vector(name, dim, default)
            if self.nonzero and not np.any(value):
                table.fail(name, f"must not be {[0] * dim}")
        elif self.kind == "points":
            value = table.take_points(name, default, dim)
        else:
            value = table.take_matrix(name, default, dim)
        return frozen(value)


def key(kind: str, default: Any = REQUIRED, **spec: Any) -> Any:
    """A dataclass field declaring a preset key (see ``Key``); the field's default is the key's."""
    if kind not in KINDS:
        raise ValueError(f"unknown key kind {kind!r}")
    meta = {"key": Key(kind, default, **spec)}
    if default is REQUIRED:
        return dataclasses.field(metadata=meta)
    if default is None:  # an optional key (a vector absent: None)
        return dataclasses.field(default=None, metadata=meta)
    if kind in ("vector", "points", "matrix"):
        return dataclasses.field(default_factory=lambda: _as_array(kind, default), metadata=meta)
    return dataclasses.field(default=default, metadata=meta)


def keys(cls: type) -> dict[str, Key]:
    """The preset keys a table class declares, in field order."""
    return {f.name: f.metadata["key"] for f in dataclasses.fields(cls) if "key" in f.metadata}


def read(cls: type, table: Table, finish: bool = True) -> Any:
    """An instance of ``cls`` from ``table``; with ``finish``, a key ``cls`` does not declare is refused."""
    values = {name: spec.read(table, name) for name, spec in keys(cls).items()}
    if finish:
        table.finish()
    try:
        return cls(**values)
    except ParameterError as err:  # a class's own cross-key check (``__post_init__``)
        raise PresetError(table.source, err.key, err.problem) from None


def controls(cls: type) -> dict[str, Control]:
    """The GUI controls of a table class: field name → control, for the keys that have one."""
    return {name: spec.control for name, spec in keys(cls).items() if spec.control is not None}


def gui_values(instance: Any) -> dict[str, Any]:
    """What each control of ``instance``'s class shows for its values."""
    return {name: c.to_gui(getattr(instance, name)) for name, c in controls(type(instance)).items()}


def with_gui_values(instance: Any, values: dict[str, Any]) -> Any:
    """``instance`` with the fields that have controls set from the GUI's ``values``."""
    ctrls = controls(type(instance))
    return dataclasses.replace(instance, **{name: ctrls[name].from_gui(v) for name, v in values.items()})


def _sized(kind: str, default: Any, dim: int) -> list:
    """A default as a list for a d-dimensional key: a vector (or a diagonal) padded with zeros to d."""
    value = np.asarray(default, dtype=float)
    if kind in ("vector", "matrix") and value.ndim == 1 and len(value) < dim:
        value = np.concatenate([value, np.zeros(dim - len(value))])
    return value.tolist()


def _as_array(kind: str, value: Any) -> np.ndarray:
    return frozen(np.diag(value) if kind == "matrix" and np.ndim(value) == 1 else value)
