"""The presets as the Python API sees them: ``presets()``, ``load()`` and ``Preset``.

A preset is a TOML file (``presets/NAME.toml`` or any path, docs/design.md "Preset files"): the
robot, its posture, the end-point impedance (M_e, B_e, K_e of eq. 9), the virtual impedance
(M_o, B_o, K_o, r of eqs. 6-8), the object's motion and one case per ``[[sweep]]`` entry.
``set=`` overrides keys as ``vbic-demo run --set KEY=VALUE`` does, in every case, after the
sweep's own overrides; every key is validated on load (``PresetError`` naming the file and the key).
"""

from __future__ import annotations

import math
import numbers
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

from ..exceptions import PresetError, UsageError

if TYPE_CHECKING:
    from ..scenario.preset import Preset as Case
    from ..scenario.preset import PresetFile

__all__ = ["Preset", "load", "presets"]


def presets() -> list[str]:
    """The preset names ``vbic-demo presets`` lists, the paper's figures first (``"fig4"``, ``"fig5"``, ...).

    Each is a file ``presets/NAME.toml``; ``load(name)`` reads one, and every function taking a
    preset takes these names, a path to a ``.toml`` file of your own, or a ``Preset``.
    """
    from ..scenario.resources import preset_names

    return preset_names()


@dataclass(frozen=True, eq=False)
class Preset:
    """A validated preset file and its sweep cases (``load`` makes one).

    ``name``: the file's name without ``.toml``; ``source``: what it was loaded from (a name in
    ``presets/`` or a path); ``set``: the overrides applied (dotted key → value).
    ``cases[i]`` is sweep case i, fully validated: ``.label``, ``.duration`` (s), ``.dt`` (s, the
    control period), ``.params.endpoint`` (M, B, K: eq. 9's M_e, B_e, K_e as d×d matrices, kg, N s/m,
    N/m) and ``.params.virtual`` (r m, M, B, K: M_o, B_o, K_o of eq. 8), ``.obj`` (the object's motion).
    """

    name: str
    source: str
    set: Mapping[str, Any]
    file: PresetFile = field(repr=False)

    @property
    def title(self) -> str:
        """The preset's title (``title =``; the file name when it has none)."""
        return self.file.base.title

    @property
    def description(self) -> str:
        """What the preset shows, as the app's panel says it."""
        return self.file.base.description

    @property
    def figure(self) -> str:
        """The paper's figure it reproduces (``"9"``), or ``""``."""
        return self.file.base.figure

    @property
    def cases(self) -> tuple[Case, ...]:
        """The sweep cases in order (one when the file has no ``[[sweep]]``)."""
        return self.file.cases

    @property
    def labels(self) -> list[str]:
        """Each case's label, in order (the CSV's ``label`` column, the figure's legend)."""
        return [case.label for case in self.file.cases]

    def __repr__(self) -> str:
        extra = f", set={dict(self.set)!r}" if self.set else ""
        return f"Preset({self.name!r}, {len(self.cases)} case(s): {', '.join(self.labels)}{extra})"


def load(preset: str | os.PathLike | Preset, set: Mapping[str, Any] | None = None) -> Preset:
    """Read and validate a preset: a name from ``presets()``, a path to a ``.toml`` file, or a ``Preset``
    (then ``set`` adds to its own overrides).

    ``set``: ``{"virtual.K": [70, 70], "object.position": [0.1, 0.05]}``, each value what the TOML
    file would hold (numbers, strings, booleans, lists, tables; numpy arrays and tuples are taken as
    lists); as ``vbic-demo run --set``, it applies to every sweep case after the sweep's own keys.
    ``PresetError`` names the file and the key of anything invalid; ``UsageError`` a wrong argument.
    """
    from ..scenario import preset as preset_io

    source, base = _source(preset)
    overrides = {**base, **overrides_of(set)}
    file = preset_io.load(source, overrides)
    return Preset(file.name, source, MappingProxyType(overrides), file)


def _source(preset: object) -> tuple[str, dict[str, Any]]:
    """(the name or path to load, the overrides it already carries)."""
    if isinstance(preset, Preset):
        return preset.source, dict(preset.set)
    if isinstance(preset, os.PathLike):
        preset = os.fspath(preset)
    if not isinstance(preset, str):
        raise UsageError(f"preset: expected a preset name, a .toml path or a vb.Preset, got {_kind(preset)}")
    return preset, {}


def overrides_of(set: Mapping[str, Any] | None) -> dict[str, Any]:
    """``set=`` checked and turned into plain TOML values: dotted string keys, values TOML can hold."""
    if set is None:
        return {}
    if not isinstance(set, Mapping):
        raise UsageError(f"set: expected a dict of dotted keys to values, got {_kind(set)}")
    out = {}
    for key, value in set.items():
        if not isinstance(key, str) or not key.strip():
            raise UsageError(f"set: keys are dotted preset keys such as 'virtual.K', got {key!r:.60}")
        out[key.strip()] = _toml_value(value, key)
    return out


def _toml_value(value: Any, key: str, depth: int = 0) -> Any:
    from ..scenario.toml_file import MAX_DEPTH

    if depth > MAX_DEPTH:
        raise PresetError("set", key, f"nested more than {MAX_DEPTH} levels deep")
    if hasattr(value, "tolist") and not isinstance(value, (str, bytes)):  # a numpy array or scalar
        value = value.tolist()
    if isinstance(value, (bool, str)):
        return value
    if isinstance(value, numbers.Integral):
        if not -(2**63) <= int(value) < 2**63:  # TOML's integers are 64-bit
            raise PresetError("set", key, f"an integer of {int(value).bit_length()} bits is out of range (64 at most)")
        return int(value)
    if isinstance(value, numbers.Real):
        value = float(value)
        if not math.isfinite(value):
            raise PresetError("set", key, f"{value} is not a finite number")
        return value
    if isinstance(value, (list, tuple)):
        return [_toml_value(item, key, depth + 1) for item in value]
    if isinstance(value, Mapping):
        return {str(k): _toml_value(v, f"{key}.{k}", depth + 1) for k, v in value.items()}
    raise PresetError("set", key, f"{_kind(value)} is not a preset value (numbers, strings, booleans, lists, tables)")


def _kind(value: object) -> str:
    return "None" if value is None else f"a {type(value).__name__}"
