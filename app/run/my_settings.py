"""*Reproduce with my settings*: the extra case named by what differs from the preset.

The sliders' parameters are one more case of the figure; its legend entry and the figure's title say
what was changed, against the sweep case they were changed from::

    settings_difference(case.params, mine)  ->  ("K_o = 300 N/m", "B_e = [20, 40] N s/m")

A value equal on every axis is written once (``K_o = 300 N/m``), otherwise as the diagonal
(``K_o = [300, 100] N/m``); a full matrix whose off-diagonal terms changed is written whole.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from typing import Any

import numpy as np

from ..scenario import keys
from ..scenario.params import ControlParams
from ..scenario.preset import Preset, PresetFile

__all__ = ["settings_difference", "settings_label", "with_my_settings"]

MAX_LABEL = 120  # characters: a legend entry, not a paragraph

# (name shown, unit, how to read it from ControlParams); the order is the panel's
_FIELDS: tuple[tuple[str, str, Callable[[ControlParams], Any]], ...] = (
    ("M_e", "kg", lambda p: p.endpoint.M),
    ("B_e", "N s/m", lambda p: p.endpoint.B),
    ("K_e", "N/m", lambda p: p.endpoint.K),
    ("X_d", "m", lambda p: p.endpoint.x_desired_offset),
    ("r", "m", lambda p: p.virtual.r),
    ("adaptive", "", lambda p: "on" if p.virtual.adaptive is not None else "off"),
    ("M_o", "kg", lambda p: None if p.virtual.adaptive is not None else p.virtual.M),
    ("B_o", "N s/m", lambda p: None if p.virtual.adaptive is not None else p.virtual.B),
    ("K_o", "N/m", lambda p: None if p.virtual.adaptive is not None else p.virtual.K),
    ("zeta", "", lambda p: None if p.virtual.adaptive is None else p.virtual.adaptive.zeta),
    ("omega_n", "rad/s", lambda p: None if p.virtual.adaptive is None else p.virtual.adaptive.omega_n),
    ("M_max", "kg", lambda p: None if p.virtual.adaptive is None else p.virtual.adaptive.m_max),
    ("phi", "deg", lambda p: p.virtual.phi_deg),
    ("axis", "", lambda p: p.virtual.axis),
    ("kinematics", "", lambda p: p.virtual.kinematics),
    ("injection", "", lambda p: p.virtual.injection),
    ("null space", "", lambda p: "on" if p.nullspace.enabled else "off"),
    ("D_n", "N m s/rad", lambda p: p.nullspace.damping),
    ("K_n", "N m/rad", lambda p: p.nullspace.stiffness),
)


def _number(v: float) -> str:
    return f"{float(v):.4g}"


def _text(value: Any, unit: str) -> str:
    """``value`` as the panel shows it: a word, a number, a diagonal or a full matrix, then its unit."""
    if isinstance(value, (str, bool)):
        return value if isinstance(value, str) else ("on" if value else "off")
    a = np.asarray(value, dtype=float)
    if a.ndim == 0:
        shown = _number(a)
    elif a.ndim == 2 and np.count_nonzero(a - np.diag(np.diag(a))):
        shown = "[" + ", ".join("[" + ", ".join(map(_number, row)) + "]" for row in a) + "]"
    elif a.ndim == 2 and np.all(np.diag(a) == a[0, 0]):
        shown = _number(a[0, 0])
    else:
        shown = "[" + ", ".join(map(_number, np.diag(a) if a.ndim == 2 else a.reshape(-1))) + "]"
    return f"{shown} {unit}" if unit else shown


def _same(a: Any, b: Any) -> bool:
    if a is None or b is None or isinstance(a, str) or isinstance(b, str):
        return a == b
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and bool(np.allclose(a, b, rtol=1e-9, atol=1e-12))


def settings_difference(preset: ControlParams, mine: ControlParams) -> tuple[str, ...]:
    """Each parameter of ``mine`` that differs from ``preset``, as ``"name = value unit"``."""
    changed = []
    for name, unit, read in _FIELDS:
        value = read(mine)
        if value is not None and not _same(read(preset), value):
            changed.append(f"{name} = {_text(value, unit)}")
    ours, theirs = keys.gui_values(mine.whole_arm), keys.gui_values(preset.whole_arm)
    labels = {field: control.label for field, control in keys.controls(type(mine.whole_arm)).items()}
    for field, value in ours.items():
        if not _same(theirs.get(field), value):
            changed.append(f"whole arm {labels[field]} = {_text(value, '')}")
    return tuple(changed)


def settings_label(case: Preset, mine: ControlParams, taken: tuple[str, ...] = ()) -> str:
    """The legend entry of the sliders' case: what differs from ``case`` (e.g. ``"K_o = 300 N/m"``);
    unchanged, ``"my settings (= <case label>)"``; one already in ``taken`` gets ``" (my settings)"``."""
    changed = ", ".join(settings_difference(case.params, mine))
    if len(changed) > MAX_LABEL:
        changed = changed[: MAX_LABEL - 1].rsplit(", ", 1)[0] + ", …"
    if not changed:
        return f"my settings (= {case.label})"
    return f"{changed} (my settings)" if changed in taken else changed


def with_my_settings(presets: PresetFile, case: Preset, mine: ControlParams) -> PresetFile:
    """``presets`` plus one case: ``case`` with the parameters ``mine``, labelled by ``settings_label``;
    the title names it (the preset's own title lists only its sweep)."""
    label = settings_label(case, mine, tuple(c.label for c in presets.cases))
    own = replace(case, params=mine, label=label)
    base = replace(presets.base, title=f"{presets.base.title}; with my settings: {label}")
    return replace(presets, base=base, cases=(*presets.cases, own))
