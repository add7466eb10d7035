"""Live plots (viser uPlot): a rolling window of decimated samples, published at ~10 Hz.

``History`` is a pure-numpy ring buffer of the columns below; ``LivePlots``
builds the five uPlot panels and publishes the window into them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import viser

from ..run.simulation import StepSample

COLUMNS = ("t", "x", "xo", "y", "yo", "mo", "bo", "ko", "fo", "ex", "ey")


class History:
    """The last ``capacity`` samples of COLUMNS, oldest first on read."""

    def __init__(self, capacity: int) -> None:
        self.data = np.zeros((capacity, len(COLUMNS)))
        self.count = 0

    def clear(self) -> None:
        self.count = 0

    def push(self, s: StepSample) -> None:
        row = self.data[self.count % len(self.data)]
        row[:] = (
            s.t,
            s.x_ee_world[0],
            s.x_obj_world[0],
            s.x_ee_world[1],
            s.x_obj_world[1],
            s.mo_diag[0],
            s.bo_diag[0],
            s.ko_diag[0],
            math.hypot(*s.f_virtual),
            1e3 * (s.x_ee_world[0] - s.x_ideal_world[0]),
            1e3 * (s.x_ee_world[1] - s.x_ideal_world[1]),
        )
        self.count += 1

    def window(self) -> np.ndarray:
        """(N, len(COLUMNS)) in time order, N ≤ capacity."""
        n = len(self.data)
        if self.count <= n:
            return self.data[: self.count]
        start = self.count % n
        return np.concatenate([self.data[start:], self.data[:start]])

    def trails(self, seconds: float) -> tuple[np.ndarray, np.ndarray]:
        """(N, 2) end-point and object positions over the last ``seconds``."""
        w = self.window()
        if len(w) == 0:
            return np.zeros((0, 2)), np.zeros((0, 2))
        recent = w[w[:, 0] >= w[-1, 0] - seconds]
        return recent[:, [1, 3]], recent[:, [2, 4]]  # (x, y), (xo, yo): see COLUMNS


def _series(label: str, stroke: str, scale: str | None = None, dash=None) -> dict:
    s = {"label": label, "stroke": stroke, "width": 2}
    if scale:
        s["scale"] = scale
    if dash:
        s["dash"] = dash
    return s


# (title, columns after t, series, smallest y span shown or None for uPlot's auto, extra uplot kwargs).
# A smallest span keeps uPlot from zooming into round-off when a quantity is (nearly) constant.
PANELS = (
    (
        "x(t) and x_o(t), m  (Fig. 4 view)",
        ("x", "xo"),
        (_series("x", "#1f77b4"), _series("x_o", "#d62728", dash=[6, 4])),
        0.1,
        {},
    ),
    ("y(t) and y_o(t), m", ("y", "yo"), (_series("y", "#1f77b4"), _series("y_o", "#d62728", dash=[6, 4])), 0.1, {}),
    (
        "virtual impedance along x  (Fig. 7 view)",
        ("mo", "bo", "ko"),
        (
            _series("M_o kg", "#2ca02c", "kg"),
            _series("B_o N s/m", "#9467bd", "imp"),
            _series("K_o N/m", "#ff7f0e", "imp"),
        ),
        None,
        {
            "axes": (
                {},
                {"scale": "kg", "label": "kg"},
                {"scale": "imp", "side": 1, "label": "N s/m, N/m", "grid": {"show": False}},
            )
        },
    ),
    ("|F_o|, N", ("fo",), (_series("|F_o|", "#c020c0"),), 1.0, {}),
    ("e = X - X_v, mm  (Fig. 9b view)", ("ex", "ey"), (_series("e_x", "#1f77b4"), _series("e_y", "#ff7f0e")), 0.01, {}),
)


def y_range(values: np.ndarray, min_span: float) -> tuple[float, float]:
    """The data's range widened to at least ``min_span``, snapped to a grid of min_span / 4
    (so the scale changes, and is re-sent, only when the data leave it)."""
    lo, hi = float(values.min()), float(values.max())
    if hi - lo < min_span:
        mid = 0.5 * (lo + hi)
        lo, hi = mid - 0.5 * min_span, mid + 0.5 * min_span
    grid = min_span / 4.0
    return (math.floor(lo / grid) * grid, math.ceil(hi / grid) * grid)


@dataclass
class LivePlots:
    handles: list[viser.GuiUplotHandle]
    ranges: list[tuple[float, float] | None]

    @classmethod
    def build(cls, gui: viser.GuiApi) -> LivePlots:
        handles = []
        for title, cols, series, _, extra in PANELS:
            data = tuple(np.zeros(2) for _ in range(len(cols) + 1))
            handles.append(
                gui.add_uplot(
                    data,
                    ({"label": "t (s)"},) + series,
                    title=title,
                    aspect=2.0,
                    scales={"x": {"time": False}},
                    **extra,
                )
            )
        return cls(handles, [None] * len(handles))

    def publish(self, history: History) -> None:
        w = history.window()
        if len(w) < 2:
            return
        t = np.ascontiguousarray(w[:, 0])
        for i, (handle, (_, cols, _, min_span, _)) in enumerate(zip(self.handles, PANELS)):
            columns = [np.ascontiguousarray(w[:, COLUMNS.index(c)]) for c in cols]
            if min_span is not None:
                rng = y_range(np.concatenate(columns), min_span)
                if rng != self.ranges[i]:
                    handle.scales = {"x": {"time": False}, "y": {"auto": False, "range": rng}}
                    self.ranges[i] = rng
            handle.data = (t, *columns)
