"""Live plots (viser uPlot): a rolling window of decimated samples, published at ~5 Hz.

``History`` is a pure-numpy ring buffer of the columns below; ``LivePlots``
builds the uPlot panels and publishes the window into them.

Each chart's x axis is the time before now, t − t_now, pinned to [−10 s, 0] by a
fixed x ``range`` (and every update spans exactly that range: a point at −10 s
holds the oldest sample's values; before t = 0 the arm rested there). Why pinned:
viser's client otherwise keeps the user's *relative* x zoom across data updates
with a React effect that re-runs whenever the data's x extent changes and reads
back uPlot's x scale, which uPlot commits only in a later microtask; under load
(several updates per frame, software WebGL) it reads a stale scale against the new
extent and records a wrong relative window that it applies to every later update
("x(t) shows 265-491 s while the newest sample is at 3 s"). With a fixed range
viser skips that effect (the scale is not auto), honours a drag-zoom, and resets a
double-click to the range itself.

Options (title, series, scales, axes) are sent once, at build, and never again:
changing any of them makes viser re-create the chart (another run of that effect).
So the y axes have no explicit range: uPlot's auto range with *soft* bounds (mode
1: the axis always includes [soft min, soft max] and grows with the data) keeps a
constant quantity from being zoomed into round-off. For that the end-point is
plotted as the displacement dX = X − X_d in mm (centred on 0), the object on its
own axis, in m from X_d.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import viser

from ... import colours
from ...run.simulation import StepSample
from ..viser_ext.pose_wire import send_chart_data
from .figure_view import axis_font

__all__ = ["COLUMNS", "History", "LIVE_SPAN_S", "LivePlots", "PANELS", "Panel", "panel_columns", "soft_range"]

COLUMNS = ("t", "x", "xo", "y", "yo", "mo", "bo", "ko", "fo", "ex", "ey", "xo_meas", "z", "zo")  # world, SI; e in mm
_XY, _XYZ = [COLUMNS.index(c) for c in ("x", "y")], [COLUMNS.index(c) for c in ("x", "y", "z")]
_XY_OBJ, _XYZ_OBJ = [COLUMNS.index(c) for c in ("xo", "yo")], [COLUMNS.index(c) for c in ("xo", "yo", "zo")]
LIVE_SPAN_S = 10.0  # s the live plots' time axis spans (the session keeps as much history: HISTORY_SECONDS)


class History:
    """The last ``capacity`` samples of COLUMNS, oldest first on read."""

    def __init__(self, capacity: int) -> None:
        self.data = np.zeros((capacity, len(COLUMNS)))
        self.count = 0
        self.cleared = 0  # clears so far: (cleared, count) names the window's contents
        self._trails: tuple | None = None  # ((cleared, count, seconds), trails): a frame with no new sample reuses them

    def clear(self) -> None:
        self.count = 0
        self.cleared += 1

    def push(self, s: StepSample) -> None:
        """One sample; a planar one (2-vectors) has z = z_o = 0."""
        row = self.data[self.count % len(self.data)]
        spatial = len(s.x_ee_world) == 3
        row[:] = (
            s.t,
            s.x_ee_world[0],
            s.x_obj_world[0],
            s.x_ee_world[1],
            s.x_obj_world[1],
            s.mo_diag[0],
            s.bo_diag[0],
            s.ko_diag[0],
            math.sqrt(sum(f * f for f in s.f_virtual)),
            1e3 * (s.x_ee_world[0] - s.x_ideal_world[0]),
            1e3 * (s.x_ee_world[1] - s.x_ideal_world[1]),
            s.x_obj_seen_world[0],  # what the vision sensor delivered
            s.x_ee_world[2] if spatial else 0.0,
            s.x_obj_world[2] if spatial else 0.0,
        )
        self.count += 1

    def window(self) -> np.ndarray:
        """(N, len(COLUMNS)) in time order, N ≤ capacity."""
        n = len(self.data)
        if self.count <= n:
            return self.data[: self.count]
        start = self.count % n
        return np.concatenate([self.data[start:], self.data[:start]])

    def trails(self, seconds: float, dim: int = 2) -> tuple[np.ndarray, np.ndarray]:
        """(N, dim) end-point and object positions over the last ``seconds`` (dim 2: x, y; 3: x, y, z;
        the same arrays until a sample arrives: frames outnumber samples)."""
        key = (self.cleared, self.count, seconds, dim)
        if self._trails is None or self._trails[0] != key:
            self._trails = (key, self._trails_now(seconds, dim))
        return self._trails[1]

    def _trails_now(self, seconds: float, dim: int) -> tuple[np.ndarray, np.ndarray]:
        """The rows of the last ``seconds`` only, read from the ring in place (not the whole window
        copied, masked and indexed: 10 times a second per tab)."""
        n = len(self.data)
        rows = (np.arange(self.count - min(self.count, n), self.count)) % n  # oldest first
        if len(rows) == 0:
            return np.zeros((0, dim)), np.zeros((0, dim))
        t = self.data[rows, 0]
        recent = rows[np.searchsorted(t, t[-1] - seconds) :]  # (t rises along the ring)
        ee, obj = (_XYZ, _XYZ_OBJ) if dim == 3 else (_XY, _XY_OBJ)
        return self.data[np.ix_(recent, ee)], self.data[np.ix_(recent, obj)]


def _series(label: str, stroke: str, scale: str = "y", dash=None) -> dict:
    s = {"label": label, "stroke": stroke, "width": 2, "scale": scale}
    if dash:
        s["dash"] = dash
    return s


def soft_range(lo: float, hi: float) -> dict:
    """A uPlot range config: auto, always including [lo, hi] (soft bounds, mode 1), 5 % padding."""
    return {"min": {"pad": 0.05, "soft": lo, "mode": 1}, "max": {"pad": 0.05, "soft": hi, "mode": 1}}


@dataclass(frozen=True)
class Panel:
    """One live chart: its columns as (column, offset from X_d along "x"/"y"/None, factor), series, scales."""

    title: str
    columns: tuple[tuple[str, str | None, float], ...]
    series: tuple[dict, ...]
    scales: dict
    axes: tuple[dict, ...]
    spatial: bool = False  # shown only for a 3-D arm (its z)


def _obj_axis(label: str) -> dict:
    return {"scale": "obj", "side": 1, "label": label, "grid": {"show": False}}


def _displacement(axis: str, view: str = "") -> Panel:
    """d<axis> = <axis> − <axis>_d in mm, the object on the right axis in m from X_d (z: a 3-D arm's only)."""
    return Panel(
        f"{axis} - {axis}_d, mm{view}; object on the right axis, m",
        ((axis, axis, 1e3), (f"{axis}o", axis, 1.0)),
        (_series(f"d{axis} (mm)", colours.BLUE), _series(f"{axis}_o - {axis}_d (m)", colours.RED, "obj", dash=[6, 4])),
        {"y": {"range": soft_range(-5.0, 5.0)}, "obj": {"range": soft_range(-0.3, 0.3)}},
        ({}, {"label": "mm"}, _obj_axis("object, m")),
        spatial=axis == "z",
    )


PANELS = (
    _displacement("x", " (Fig. 4 view)"),
    _displacement("y"),
    _displacement("z"),
    Panel(
        "virtual impedance along x (Fig. 7 view)",
        (("mo", None, 1.0), ("bo", None, 1.0), ("ko", None, 1.0)),
        (
            _series("M_o kg", colours.GREEN, "kg"),
            _series("B_o N s/m", colours.PURPLE, "imp"),
            _series("K_o N/m", colours.ORANGE, "imp"),
        ),
        {"kg": {"range": soft_range(0.0, 1.0)}, "imp": {"range": soft_range(0.0, 10.0)}},
        (
            {},
            {"scale": "kg", "label": "kg"},
            {"scale": "imp", "side": 1, "label": "N s/m, N/m", "grid": {"show": False}},
        ),
    ),
    Panel(
        "|F_o|, N",
        (("fo", None, 1.0),),
        (_series("|F_o| (N)", colours.F_VIRTUAL_LINE),),
        {"y": {"range": soft_range(0.0, 1.0)}},
        ({}, {"label": "N"}),
    ),
    Panel(
        "e = X - X_v, mm (Fig. 9b view)",
        (("ex", None, 1.0), ("ey", None, 1.0)),
        (_series("e_x (mm)", colours.BLUE), _series("e_y (mm)", colours.ORANGE)),
        {"y": {"range": soft_range(-0.01, 0.01)}},
        ({}, {"label": "mm"}),
    ),
    Panel(
        "x_o true vs measured, m from x_d (Vision sensor)",
        (("xo", "x", 1.0), ("xo_meas", "x", 1.0)),
        (_series("x_o true (m)", colours.RED), _series("x_o measured (m)", colours.MEASURED_LINE, dash=[4, 3])),
        {"y": {"range": soft_range(-0.05, 0.05)}},
        ({}, {"label": "m"}),
    ),
)


def panel_columns(panel: Panel, w: np.ndarray, x_desired: tuple[float, ...]) -> list[np.ndarray]:
    """The panel's y columns from a History window: offsets from X_d removed, scaled."""
    out = []
    for name, along, factor in panel.columns:
        values = w[:, COLUMNS.index(name)]
        if along is not None:
            values = values - x_desired["xyz".index(along)]
        out.append(np.ascontiguousarray(factor * values))
    return out


@dataclass
class LivePlots:
    handles: list[viser.GuiUplotHandle]

    @classmethod
    def build(cls, gui: viser.GuiApi) -> LivePlots:
        handles = []
        for p in PANELS:
            data = (np.array([-LIVE_SPAN_S, 0.0]),) + tuple(np.zeros(2) for _ in p.columns)
            handles.append(
                gui.add_uplot(
                    data,
                    ({"label": "t - now (s)"},) + p.series,
                    title=p.title,
                    aspect=2.0,
                    scales={"x": {"time": False, "range": (-LIVE_SPAN_S, 0.0)}, **p.scales},
                    axes=({"label": "t - now (s)"},) + p.axes[1:],
                    visible=not p.spatial,
                )
            )
        return cls(handles)

    def set_text_scale(self, scale: float) -> None:
        """Every chart's axes with the fonts and room of text at ``scale`` (``figure_view.axis_font``);
        viser re-creates each chart once for it."""
        x_axis, y_axis = axis_font(scale, "x"), axis_font(scale, "y")
        for handle, p in zip(self.handles, PANELS):
            handle.axes = ({"label": "t - now (s)", **x_axis},) + tuple({**a, **y_axis} for a in p.axes[1:])

    def show_dim(self, dim: int) -> None:
        """The z chart only for a 3-D arm."""
        for handle, panel in zip(self.handles, PANELS):
            if panel.spatial and handle.visible != (dim == 3):
                handle.visible = dim == 3

    def publish(self, history: History, x_desired: tuple[float, ...]) -> None:
        """The window into every shown chart (data only: see the module docstring)."""
        w = history.window()
        if len(w) < 2:
            return
        w = np.vstack([w[:1], w])
        t = w[:, 0] - w[-1, 0]
        t[0] = -LIVE_SPAN_S
        for handle, panel in zip(self.handles, PANELS):
            if handle.visible:
                send_chart_data(handle, (t, *panel_columns(panel, w, x_desired)))
