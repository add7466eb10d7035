"""'Reproduce figure' in the app: the figure's panels in uPlot, its paths on the scene's floor.

``show_figure`` fills the panel's uPlot handles from a ``FigureRun``: time panels one line per
case, the moving object on a right-hand axis, eq. 14's curves dashed and thinner (when
``analytic``); an x–y panel (Figs. 5, 10) as an x–y chart in mm, equal scales, one colour per case
and the LED marked (its path, or its place as a red dot), as the PNG draws it. The paths are also
drawn on the floor (``scene.show_paths``) and listed with their colours in ``legend_markdown``.

uPlot's charts share one x array across their series; an x–y chart's cases have paths of their own,
so the x array is the cases' x values one after another (between the x range's two ends) and each
series holds its y values on its own stretch, NaN elsewhere. A path is drawn as its points, close
together (uPlot draws a point only where its y is a number; its lines would join across the NaN).
"""

from __future__ import annotations

import numpy as np
import viser

from ...colours import ANALYTIC_LINE, LED, OBJECT_LINE, PALETTE, PALETTE_NAMES
from ...run.figure_data import FigureRun, PanelData

__all__ = [
    "EMPTY_TITLE",
    "LED_HEX",
    "MAX_PANELS",
    "TIME_ASPECT",
    "XY_POINTS",
    "FigureRun",
    "clear_figure",
    "legend_markdown",
    "progress_markdown",
    "show_figure",
    "xy_series",
]

MAX_PANELS = 4  # uPlot handles kept for a figure's panels
XY_POINTS = 1000  # points per path of an x–y chart, at most (every k-th sample: 1 ms runs have thousands)
LED_HEX = "#{:02x}{:02x}{:02x}".format(*LED)
TIME_ASPECT = 1.6  # a time panel's width over its height
EMPTY_TITLE = "Figure (run 'Reproduce figure')"


def _series(panel: PanelData, analytic: bool) -> tuple[list[dict], list[np.ndarray]]:
    t = next(line.x for line in panel.lines if line.role == "case")
    series, data = [{"label": panel.x_label}], [t]
    for line in panel.lines:
        if line.role == "analytic" and not analytic:
            continue
        style = {"label": line.label, "scale": "obj" if line.right else "y"}
        if line.role == "case":
            style.update(stroke=PALETTE[line.case % len(PALETTE)], width=2)
        elif line.role == "analytic":
            style.update(stroke=ANALYTIC_LINE, width=1, dash=[4, 3])
        else:
            style.update(stroke=OBJECT_LINE, width=1, dash=[3, 3])
        series.append(style)
        y = line.y if len(line.x) == len(t) and np.array_equal(line.x, t) else np.interp(t, line.x, line.y)
        data.append(np.ascontiguousarray(y, dtype=float))
    return series, data


def xy_series(panel: PanelData) -> tuple[list[dict], list[np.ndarray], tuple[float, float, float, float]]:
    """An x–y panel as one uPlot chart: its series' styles, its data (x, then one y per line) and the
    square (x0, x1, y0, y1) in mm that holds every path with a margin (equal scales: a circle stays one)."""
    lines = [line for line in panel.lines if line.role in ("case", "object", "marker")]
    xs, segments = [], []
    for line in lines:
        step = max(1, -(-len(line.x) // XY_POINTS))
        x, y = np.asarray(line.x, float)[::step], np.asarray(line.y, float)[::step]
        if step > 1 and len(line.x) > 1:  # (the path's last point kept: where the case ends)
            x, y = np.append(x, float(line.x[-1])), np.append(y, float(line.y[-1]))
        xs.append(x)
        segments.append(y)
    x_cases, y_all = np.concatenate(xs), np.concatenate(segments)
    lo, hi = np.array([x_cases.min(), y_all.min()]), np.array([x_cases.max(), y_all.max()])
    half = 0.55 * max(float(np.max(hi - lo)), 1.0)  # mm (the larger extent, and a margin)
    cx, cy = 0.5 * (lo + hi)
    # the x range's ends first and last: uPlot finds the points it draws by a search for the x range's
    # ends in the x array, which it takes to be sorted (then it draws the whole array, in order)
    x_all = np.concatenate([[cx - half], x_cases, [cx + half]])
    series, data = [{"label": panel.x_label}], [x_all]
    start = 1
    for line, x, y in zip(lines, xs, segments):
        column = np.full(len(x_all), np.nan)
        column[start : start + len(x)] = y
        start += len(x)
        colour = PALETTE[line.case % len(PALETTE)] if line.role == "case" else LED_HEX
        size = {"case": 3, "object": 2}.get(line.role, 12)  # px: a path's dots, or the fixed LED's one
        style = {"stroke": colour, "width": 0, "points": {"show": True, "size": size, "fill": colour, "width": 0}}
        series.append({"label": line.label, **style})
        data.append(column)
    return series, data, (cx - half, cx + half, cy - half, cy + half)


def _show_xy(plot: viser.GuiUplotHandle, run: FigureRun, panel: PanelData) -> None:
    series, data, (x0, x1, y0, y1) = xy_series(panel)
    plot.series = tuple(series)
    plot.scales = {"x": {"time": False, "range": (x0, x1)}, "y": {"range": (y0, y1)}}
    plot.axes = ({"label": panel.x_label}, {"label": panel.y_label})
    plot.aspect = 1.0  # equal scales
    plot.data = tuple(data)
    plot.title = f"{run.title}  {panel.title}"
    plot.visible = True


def show_figure(plots: list[viser.GuiUplotHandle], run: FigureRun, analytic: bool) -> None:
    """Fill ``plots`` with the run's panels (call inside one atomic batch); hide the rest."""
    panels = list(run.panels)[: len(plots)]
    for plot, panel in zip(plots, panels):
        if panel.xy:
            _show_xy(plot, run, panel)
            continue
        series, data = _series(panel, analytic)
        right = any(s.get("scale") == "obj" for s in series)
        t = data[0]
        plot.series = tuple(series)
        plot.scales = {"x": {"time": False, "range": (float(t[0]), float(t[-1]))}}  # the whole run, pinned
        plot.axes = ({"label": panel.x_label}, {"label": panel.y_label}) + (
            ({"scale": "obj", "side": 1, "label": panel.right_label, "grid": {"show": False}},) if right else ()
        )
        plot.data = tuple(data)
        plot.title = f"{run.title}  {panel.title}"
        plot.aspect = TIME_ASPECT
        plot.visible = True
    for plot in plots[len(panels) :]:
        plot.visible = False


def clear_figure(plots: list[viser.GuiUplotHandle]) -> None:
    for plot in plots:
        plot.visible = False


def progress_markdown(preset_title: str, labels: list[str], fraction: float) -> str:
    """The label under the progress bar: the case being run and how far the figure is, e.g.
    "Reproducing **Fig. 4**: case 2 of 4, *K_o = 100 N/m* · 37 %". The figure runs its cases in order,
    each an equal share of the fraction (``figure_data.run_figure``: (i + f) / n)."""
    n = max(1, len(labels))
    fraction = min(1.0, max(0.0, float(fraction)))
    i = min(n - 1, int(fraction * n))
    case = f": case {i + 1} of {n}, *{labels[i]}*" if labels else ""
    return f"Reproducing **{preset_title}**{case} · {round(100.0 * fraction)} %"


def legend_markdown(run: FigureRun | None, preset_title: str) -> str:
    """The figure's caption: whose figure it is, and the key of the paths drawn on the floor."""
    if run is None:
        return f"{EMPTY_TITLE}: *{preset_title}*"
    lines = [f"**{run.title}** ({len(run.labels)} case(s))"]
    if any(p.xy for p in run.panels):
        key = ", ".join(f"{label} ({PALETTE_NAMES[i % len(PALETTE_NAMES)]})" for i, label in enumerate(run.labels))
        lines.append(f"End-point paths (the x-y chart, and on the floor): {key}")
    return "  \n".join(lines)
