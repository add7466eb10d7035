"""A figure panel laid out as lines on a rectangle of the scene (the replay shows no GUI, so no chart).

``lay_out`` maps a ``run.figure_data.PanelData`` onto a W × H m rectangle, in the rectangle's own
coordinates (a along its width, b along its height, metres, the axes' corner at (0, 0)):

    a = W (x − x_lo) / (x_hi − x_lo),   b = H (y − y_lo) / (y_hi − y_lo)

with ticks at the multiples of 1, 2 or 5 · 10^k that give three to six per axis. A curve on the
panel's right-hand axis (the moving object, m) has its own y range. An x–y panel (the path) gets
equal scales. Each curve keeps one point per frame (``rows``: the run's rows shown), so a replay
grows it in step with the arm.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..colours import OBJECT_LINE, PALETTE, rgb_of
from ..run.figure_data import PanelData

WIDTH_REACHES, HEIGHT_REACHES = 1.0, 0.55  # the plot's size in arm reaches


@dataclass(frozen=True)
class Curve:
    """One line of the panel in plot coordinates: ``points`` (N, 2) m; it ``grows`` with the frames
    (one point per frame) or shows whole from the start (eq. 14's prediction, a fixed object's marker)."""

    label: str
    points: np.ndarray
    rgb: tuple[int, int, int]
    dashed: bool
    grows: bool
    marker: bool = False


@dataclass(frozen=True)
class PlotLayout:
    """The panel on a ``width`` × ``height`` m rectangle: ticks as (text, position along the axis, m)."""

    title: str
    x_label: str
    y_label: str
    right_label: str
    width: float
    height: float
    x_ticks: tuple[tuple[str, float], ...]
    y_ticks: tuple[tuple[str, float], ...]
    right_ticks: tuple[tuple[str, float], ...]
    curves: tuple[Curve, ...]


def nice_step(span: float, most: int = 6) -> float:
    """The smallest of 1, 2, 5 × 10^k that cuts ``span`` into at most ``most`` intervals."""
    if not span > 0.0 or not math.isfinite(span):
        return 1.0
    base = 10.0 ** math.floor(math.log10(span / most))
    return next(m * base for m in (1.0, 2.0, 5.0, 10.0) if span / (m * base) <= most)


def nice_range(values: np.ndarray) -> tuple[float, float, float]:
    """(lo, hi, step): the values' range widened to whole ticks (a flat series gets ±1)."""
    finite = values[np.isfinite(values)]
    lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    if hi - lo < 1e-9 * max(1.0, abs(hi)):
        lo, hi = lo - 1.0, hi + 1.0
    step = nice_step(hi - lo)
    return math.floor(lo / step + 1e-9) * step, math.ceil(hi / step - 1e-9) * step, step


def _ticks(lo: float, hi: float, step: float, length: float) -> tuple[tuple[str, float], ...]:
    count = int(round((hi - lo) / step))
    digits = max(0, -math.floor(math.log10(step) + 1e-9))
    return tuple((f"{lo + i * step:.{digits}f}", length * i / count) for i in range(count + 1))


def lay_out(panel: PanelData, rows: np.ndarray, colour_index: int, reach: float, t_end: float) -> PlotLayout:
    """The panel's curves at the run's ``rows`` (one per frame), on a rectangle sized to the arm's reach;
    a time axis spans 0 … ``t_end`` s from the start (the curve grows into it)."""
    width, height = WIDTH_REACHES * reach, HEIGHT_REACHES * reach
    n_rows = max(len(line.x) for line in panel.lines)

    def shown(line) -> tuple[np.ndarray, np.ndarray, bool]:
        index = rows if len(line.x) == n_rows else np.arange(len(line.x))  # (a marker: its one point)
        grows = line.role in ("case", "object") and len(line.x) == n_rows
        return np.asarray(line.x)[index], np.asarray(line.y)[index], grows

    left = [shown(line) for line in panel.lines if not line.right]
    right = [shown(line) for line in panel.lines if line.right]
    xs = np.concatenate([x for x, _, _ in left + right])
    ys = np.concatenate([y for _, y, _ in left])
    if panel.xy:  # equal scales: one m of plot per the larger of the two spans
        x_lo, x_hi, x_step = nice_range(xs)
        y_lo, y_hi, y_step = nice_range(ys)
        scale = max((x_hi - x_lo) / width, (y_hi - y_lo) / height)
        width, height = (x_hi - x_lo) / scale, (y_hi - y_lo) / scale
    else:
        x_lo, x_hi, x_step = 0.0, float(t_end), nice_step(float(t_end))
        x_hi = math.ceil(x_hi / x_step - 1e-9) * x_step
        y_lo, y_hi, y_step = nice_range(ys)
    r_lo, r_hi, r_step = nice_range(np.concatenate([y for _, y, _ in right])) if right else (0.0, 1.0, 1.0)

    curves = []
    for line, (x, y, grows) in zip(panel.lines, [shown(line) for line in panel.lines]):
        lo, hi = (r_lo, r_hi) if line.right else (y_lo, y_hi)
        points = np.column_stack([width * (x - x_lo) / (x_hi - x_lo), height * (y - lo) / (hi - lo)])
        colour = OBJECT_LINE if line.role in ("object", "marker") else PALETTE[colour_index % len(PALETTE)]
        dashed = line.role in ("object", "analytic")
        curves.append(Curve(line.label, points, rgb_of(colour), dashed, grows, line.role == "marker"))
    return PlotLayout(
        panel.title,
        panel.x_label,
        panel.y_label,
        panel.right_label,
        width,
        height,
        _ticks(x_lo, x_hi, x_step, width),
        _ticks(y_lo, y_hi, y_step, height),
        _ticks(r_lo, r_hi, r_step, height) if right else (),
        tuple(curves),
    )
