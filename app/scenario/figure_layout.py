"""Figure layouts: what a preset's reproduced figure plots, one registry entry per panel kind.

A preset lists its panels as ``[[panel]]`` tables (in order; one figure, panels stacked):

    [[panel]]
    kind = "time"      # dX = X − X_d along an axis, mm, one line per case; object on its own axis
    axis = "x"         # "x" | "y" | "auto" (the axis with the larger motion)

Kinds (``LAYOUTS``; each declares its keys, defaults and choices, read by preset validation,
the figure computation ``run/figure_data.py``, the app's panel and the PNG export):

- ``time``: dX(t) in mm per case, the moving object in m on a right-hand axis, eq. 14's analytic
  step response dashed where it applies (``analytic``: a fixed object on the axis, φ = 0,
  constant diagonal impedance).
- ``error``: e(t) = X − X_v along the axis, mm (Fig. 9 (b)).
- ``path``: the x–y path of the end-point, dX and dY in mm, equal scales; the object's path
  dashed (Figs. 5, 10). Also drawn on the scene's floor, one colour per case.
- ``impedance``: M_o, B_o or K_o along the axis over t (Fig. 7).
- ``contact``: |F_c|(t), N, per case (CSV ``f_contact``): the bump that the virtual sphere avoids.
- ``distance``: |X − X_o|(t), mm, per case, with the sphere's r, the potential's ρ₀ and the barrier's
  r_min of the cases marked (dash-dotted): how close each ``[law]`` lets the object come.
- ``force``: |F|(t), N, per case (CSV ``fo_*``): F_o (vbic), −∇U (apf), M_e (Ẍ − Ẍ_imp) (cbf).
- ``clearance``: the LED's clearance to the links (CSV ``clearance``), mm; ``deviation``: |X − X_d|, mm
  (the whole-arm story: the links get out of the way while the hand holds still).

A preset without ``[[panel]]`` gets ``DEFAULT``: one ``time`` panel on the axis of larger motion.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..exceptions import PresetError
from .schema import Table


@dataclass(frozen=True)
class Key:
    """One preset key of a panel kind: its default and, for a string, its choices."""

    default: object
    choices: tuple[str, ...] = ()
    doc: str = ""


@dataclass(frozen=True)
class LayoutKind:
    """A panel kind: its keys, whether it is an x–y plot, and the y label (``{axis}`` filled in)."""

    name: str
    keys: dict[str, Key]
    xy: bool
    y_label: str
    doc: str


_AXIS = Key("auto", ("x", "y", "z", "auto"), "the axis plotted (z: a 3-D robot); auto = the one with the larger motion")
_TITLE = Key("", doc="panel title (default from the kind)")

LAYOUTS: dict[str, LayoutKind] = {
    k.name: k
    for k in (
        LayoutKind(
            "time",
            {"axis": _AXIS, "analytic": Key(True, doc="eq. 14's step response, where it applies"), "title": _TITLE},
            False,
            "d{axis} = {axis} - {axis}_d (mm)",
            "displacement along an axis over t, one line per case",
        ),
        LayoutKind(
            "error",
            {"axis": _AXIS, "title": _TITLE},
            False,
            "e_{axis} = {axis} - {axis}_v (mm)",
            "error to the ideal trajectory X_v over t",
        ),
        LayoutKind("path", {"title": _TITLE}, True, "dy (mm)", "x-y path of the end-point (and object)"),
        LayoutKind(
            "clearance",
            {"title": _TITLE},
            False,
            "clearance (mm)",
            "the LED's clearance to the arm's links over t (the CSV's clearance, whole arm)",
        ),
        LayoutKind(
            "distance",
            {"title": _TITLE},
            False,
            "|X - X_o| (mm)",
            "the end-point's distance to the object over t, r, rho0 and r_min marked",
        ),
        LayoutKind("force", {"title": _TITLE}, False, "|F| (N)", "the law's force on the end-point over t"),
        LayoutKind("deviation", {"title": _TITLE}, False, "|X - X_d| (mm)", "how far the end-point is from X_d over t"),
        LayoutKind(
            "contact",
            {"title": _TITLE},
            False,
            "|F_c| (N)",
            "the contact force's magnitude over t (the CSV's f_contact; 0 without [contact])",
        ),
        LayoutKind(
            "impedance",
            {"quantity": Key("ko", ("mo", "bo", "ko")), "axis": Key("x", ("x", "y", "z")), "title": _TITLE},
            False,
            "{quantity_label}",
            "the virtual impedance in force over t (Fig. 7)",
        ),
    )
}

QUANTITY_LABELS = {"mo": "M_o (kg)", "bo": "B_o (N s/m)", "ko": "K_o (N/m)"}


@dataclass(frozen=True)
class PanelSpec:
    """One validated ``[[panel]]`` entry: its kind and every key of that kind (defaults filled in)."""

    kind: str
    options: tuple[tuple[str, object], ...]

    def get(self, key: str):
        return dict(self.options)[key]


DEFAULT = (PanelSpec("time", (("axis", "auto"), ("analytic", True), ("title", ""))),)


def read_panels(entries: object, source: str) -> tuple[PanelSpec, ...]:
    """Validate the ``[[panel]]`` array (None → DEFAULT); PresetError names ``panel[i].key``."""
    if entries is None:
        return DEFAULT
    if not isinstance(entries, list) or not entries or not all(isinstance(e, dict) for e in entries):
        raise PresetError(source, "panel", "expected one or more [[panel]] tables")
    return tuple(_read_one(Table(entry, source, f"panel[{i}]")) for i, entry in enumerate(entries))


def _read_one(t: Table) -> PanelSpec:
    kind = LAYOUTS[t.take_str("kind", choices=tuple(LAYOUTS))]
    options = []
    for name, key in kind.keys.items():
        if isinstance(key.default, bool):
            value = t.take_bool(name, key.default)
        else:
            value = t.take_str(name, key.default, choices=key.choices)
        options.append((name, value))
    t.finish()
    return PanelSpec(kind.name, tuple(options))
