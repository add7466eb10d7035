"""The PNG of a ``FigureRun`` in the paper's layout (matplotlib, headless Agg).

One panel per ``[[panel]]`` entry, stacked (two columns from four panels on), lettered (a), (b)
when there are several; time plots in mm with the moving object on its own right-hand axis;
x–y paths with equal scales; eq. 14's analytic curves dashed and thinner in the case's colour,
one legend entry for all of them. Used by ``vbic-demo figure`` and the app's *Download PNG*.
"""

from __future__ import annotations

import io
import math

import numpy as np

from .figure_data import OBJECT_COLOUR, PALETTE, FigureRun, PanelData

DPI = 150


def render_png(run: FigureRun, analytic: bool = True) -> bytes:
    """The figure as PNG bytes (``analytic``: draw eq. 14's curves where the run has them)."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    fig = draw(run, analytic)
    buffer = io.BytesIO()
    # "tight": an equal-scale x–y panel is shorter than its slot; crop the blank band it leaves
    fig.savefig(buffer, format="png", bbox_inches="tight", pad_inches=0.08)
    return buffer.getvalue()


def draw(run: FigureRun, analytic: bool = True):
    """The figure as a ``matplotlib.figure.Figure`` (no pyplot: no global state, thread-safe; what the
    PNG and the Python API's ``figure`` show)."""
    from matplotlib.figure import Figure

    n = len(run.panels)
    cols = 2 if n >= 4 else 1
    rows = math.ceil(n / cols)
    size = _path_size(run.panels[0]) if n == 1 and run.panels[0].xy else (6.4 * cols, 3.4 * rows + 0.6)
    fig = Figure(figsize=size, dpi=DPI, layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False).ravel()
    for ax, panel in zip(axes, run.panels):
        _draw(ax, panel, analytic)
    for ax in axes[n:]:
        ax.set_visible(False)
    fig.suptitle(run.title, fontsize=11)
    return fig


def _path_size(panel: PanelData, width: float = 5.2) -> tuple[float, float]:
    """Figure size (in) for one x–y panel with equal scales: the axes box takes the data's aspect
    (clipped to 0.2-1.7), plus room for the titles above and the labels and legend below."""
    xs = np.concatenate([line.x for line in panel.lines])
    ys = np.concatenate([line.y for line in panel.lines])
    span_x, span_y = float(np.ptp(xs)), float(np.ptp(ys))
    aspect = min(max(span_y / span_x, 0.2), 1.7) if span_x > 0 and span_y > 0 else 1.0
    return width, (width - 0.9) * aspect + 1.3


def _draw(ax, panel: PanelData, analytic: bool) -> None:
    right = ax.twinx() if any(line.right for line in panel.lines) else None
    handles = []
    for line in panel.lines:
        colour = PALETTE[line.case % len(PALETTE)] if line.case >= 0 else OBJECT_COLOUR
        target = right if line.right else ax
        if line.role == "case":
            handles += target.plot(line.x, line.y, color=colour, lw=1.6, label=line.label)
        elif line.role == "analytic" and analytic:  # on top, in black: it lies on its case's curve
            target.plot(line.x, line.y, color="black", lw=0.8, ls=(0, (3, 3)), zorder=4, label="_")
        elif line.role == "object":
            handles += target.plot(line.x, line.y, color=colour, lw=1.0, ls=(0, (2, 2)), label=line.label)
        elif line.role == "marker":
            handles += target.plot(line.x, line.y, "o", color="#d62728", ms=6, label=line.label)
    if analytic and any(line.role == "analytic" for line in panel.lines):
        handles += ax.plot([], [], color="black", lw=0.8, ls=(0, (3, 3)), label="eq. 14 (analytic)")
    ax.set_title(panel.title, fontsize=10, loc="left")
    ax.set_xlabel(panel.x_label)
    ax.set_ylabel(panel.y_label)
    ax.grid(True, lw=0.4, alpha=0.5)
    if panel.xy:
        ax.set_aspect("equal", adjustable="box")
    if right is not None:
        right.set_ylabel(panel.right_label, color=OBJECT_COLOUR)
        right.tick_params(axis="y", colors=OBJECT_COLOUR)
    from matplotlib.transforms import offset_copy

    # below the panel, so no curve is hidden under it
    ax.legend(
        handles=handles,
        fontsize=7,
        loc="upper center",
        bbox_to_anchor=(0.5, 0.0),  # a fixed 30 pt under the axes (below the x label), whatever their height
        bbox_transform=offset_copy(ax.transAxes, fig=ax.figure, y=-30, units="points"),
        ncol=min(len(handles), 4),
        frameon=False,
    )
