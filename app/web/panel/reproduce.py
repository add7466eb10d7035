"""'Reproduce figure' in the app: the figure's panels in uPlot, its paths on the scene's floor.

``show_figure`` fills the panel's uPlot handles from a ``FigureRun``: time panels one line per
case, the moving object on a right-hand axis, eq. 14's curves dashed and thinner (when
``analytic``); x–y panels are drawn on the floor instead (``scene.show_paths``) and listed with
their colours in ``legend_markdown``.
"""

from __future__ import annotations

import numpy as np
import viser

from ...colours import ANALYTIC_LINE, OBJECT_LINE, PALETTE, PALETTE_NAMES
from ...run.figure_data import FigureRun, PanelData

MAX_PANELS = 4  # uPlot handles kept for a figure's time panels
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


def show_figure(plots: list[viser.GuiUplotHandle], run: FigureRun, analytic: bool) -> None:
    """Fill ``plots`` with the run's time panels (call inside one atomic batch); hide the rest."""
    panels = [p for p in run.panels if not p.xy][: len(plots)]
    for plot, panel in zip(plots, panels):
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
        plot.visible = True
    for plot in plots[len(panels) :]:
        plot.visible = False


def clear_figure(plots: list[viser.GuiUplotHandle]) -> None:
    for plot in plots:
        plot.visible = False


def legend_markdown(run: FigureRun | None, preset_title: str, running: bool = False) -> str:
    """The figure's caption: whose figure it is, and the key of the paths drawn on the floor."""
    if running:
        return f"Reproducing **{preset_title}** ..."
    if run is None:
        return f"{EMPTY_TITLE}: *{preset_title}*"
    lines = [f"**{run.title}** ({len(run.labels)} case(s))"]
    if any(p.xy for p in run.panels):
        key = ", ".join(f"{label} ({PALETTE_NAMES[i % len(PALETTE_NAMES)]})" for i, label in enumerate(run.labels))
        lines.append(f"End-point paths drawn on the floor: {key}")
    return "  \n".join(lines)
