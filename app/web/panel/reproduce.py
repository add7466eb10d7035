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
from .figure_view import axis_font, x_room

__all__ = [
    "EMPTY_TITLE",
    "LED_HEX",
    "MAX_PANELS",
    "TIME_ASPECT",
    "XY_POINTS",
    "FigureRun",
    "clear_figure",
    "key_entries",
    "key_line",
    "key_markdown",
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


def _show_xy(plot: viser.GuiUplotHandle, run: FigureRun, panel: PanelData, scale: float, box) -> None:
    """An x-y panel; in a ``box`` (width, height px) the x range widened to keep equal scales."""
    series, data, (x0, x1, y0, y1) = xy_series(panel)
    x_axis, y_axis = axis_font(scale, "x"), axis_font(scale, "y")
    if box is not None:  # (the large view: as wide as the view, as high as its share; 1 mm as long on x as on y)
        width = box[0] - y_axis["size"] - y_axis["labelSize"] - 60 * scale  # px: the plot area, about
        height = box[1] - x_room(scale)
        wider = 0.5 * (x1 - x0) * (max(1.0, width / max(1.0, height)) - 1.0)
        x0, x1 = x0 - wider, x1 + wider
    plot.series = tuple(series)
    plot.scales = {"x": {"time": False, "range": (x0, x1)}, "y": {"range": (y0, y1)}}
    plot.axes = ({"label": panel.x_label, **x_axis}, {"label": panel.y_label, **y_axis})
    plot.aspect = 1.0  # equal scales
    _frame(plot, run, panel, box)
    plot.data = tuple(data)
    plot.visible = True


def _frame(plot: viser.GuiUplotHandle, run: FigureRun, panel: PanelData, box) -> None:
    """The chart's title, height and legend: in the panel, the figure's title and the panel's, at the
    panel's aspect, uPlot's legend under it; in the large view (``box``), the panel's title alone, ``box``'s
    height and no legend (the view's caption holds the figure's title and key: ``key_markdown``)."""
    plot.title = f"{run.title}  {panel.title}" if box is None else panel.title
    plot.height = None if box is None else int(box[1])
    plot.legend = None if box is None else {"show": False}


def show_figure(
    plots: list[viser.GuiUplotHandle],
    run: FigureRun,
    analytic: bool,
    scale: float = 1.0,
    boxes: list[tuple[int, int, bool]] | None = None,
    which: list[int] | None = None,
) -> None:
    """Fill ``plots`` with the run's panels (call inside one atomic batch); hide the rest. ``scale``: the
    text size (the axes' fonts, ``figure_view.axis_font``); ``boxes``: each chart's (width, height px,
    x axis drawn) in the large view (None: the panel's width, at the panel's aspect, every axis); ``which``:
    the run's panels to show, by index (None: the first ``len(plots)``)."""
    panels = list(run.panels)[: len(plots)] if which is None else [run.panels[i] for i in which]
    for i, (plot, panel) in enumerate(zip(plots, panels)):
        box = None if boxes is None else boxes[i][:2]
        if panel.xy:
            _show_xy(plot, run, panel, scale, box)
            continue
        series, data = _series(panel, analytic)
        right = any(s.get("scale") == "obj" for s in series)
        t = data[0]
        x_axis, y_axis = axis_font(scale, "x"), axis_font(scale, "y")
        if boxes is not None and not boxes[i][2]:  # (a time chart above another: the t axis below serves both)
            x_axis = {**x_axis, "show": False}
        plot.series = tuple(series)
        plot.scales = {"x": {"time": False, "range": (float(t[0]), float(t[-1]))}}  # the whole run, pinned
        plot.axes = ({"label": panel.x_label, **x_axis}, {"label": panel.y_label, **y_axis}) + (
            ({"scale": "obj", "side": 1, "label": panel.right_label, "grid": {"show": False}, **y_axis},)
            if right
            else ()
        )
        plot.data = tuple(data)
        plot.aspect = TIME_ASPECT
        _frame(plot, run, panel, box)
        plot.visible = True
    for plot in plots[len(panels) :]:
        plot.visible = False


def clear_figure(plots: list[viser.GuiUplotHandle]) -> None:
    for plot in plots:
        plot.visible = False


def key_entries(run: FigureRun, analytic: bool) -> list[tuple[str, str]]:
    """The figure's key, (colour, text) per entry: each case's label in its colour, and the dashed eq. 14
    and the object's line or the LED's dot where the figure draws them."""
    roles = {line.role for panel in run.panels for line in panel.lines}
    key = [(PALETTE[i % len(PALETTE)], f"\u25ac {label}") for i, label in enumerate(run.labels)]
    if analytic and "analytic" in roles:
        key.append((ANALYTIC_LINE, "- - eq. 14"))
    if "object" in roles:
        key.append((OBJECT_LINE, "- - the object"))
    if "marker" in roles:
        key.append((LED_HEX, "\u25cf the LED"))
    return key


def key_line(key: list[tuple[str, str]]) -> str:
    """``key_entries`` as one line of markdown, each entry in its colour."""
    return " &nbsp; ".join(f'<span style="color:{c}">{text}</span>' for c, text in key)


def key_markdown(run: FigureRun, analytic: bool) -> str:
    """The large view's caption: the figure's title, then one key for all its charts (``key_entries``)."""
    return f"**{run.title}**  \n{key_line(key_entries(run, analytic))}"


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
