"""The PNG of a ``FigureRun`` in the paper's layout (matplotlib, headless Agg).

One panel per ``[[panel]]`` entry, stacked in one column (each panel as wide as the image: a projected
figure is read across the room), lettered (a), (b)
when there are several; time plots in mm with the moving object on its own right-hand axis;
x–y paths with equal scales; eq. 14's analytic curves dashed and thinner in the case's colour,
one legend entry for all of them; several panels share one key of the cases below them.
Used by ``vbic-demo figure`` and the app's *Download PNG*.
"""

from __future__ import annotations

import io
import textwrap

import numpy as np

from ..colours import ANALYTIC_LINE, OBJECT_LINE, PALETTE, RED
from .figure_data import FigureRun, PanelData

DPI = 150


def render_png(run: FigureRun, analytic: bool = True, size: tuple[int, int] | None = None) -> bytes:
    """The figure as PNG bytes (``analytic``: draw eq. 14's curves where the run has them; ``size``:
    exactly that many pixels, width × height, e.g. (1280, 800); default: the figure's own shape)."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    fig = draw(run, analytic, size)
    buffer = io.BytesIO()
    # "tight": an equal-scale x–y panel is shorter than its slot; crop the blank band it leaves
    fig.savefig(buffer, format="png", **({} if size else {"bbox_inches": "tight", "pad_inches": 0.08}))
    return buffer.getvalue()


def draw(run: FigureRun, analytic: bool = True, size: tuple[int, int] | None = None):
    """The figure as a ``matplotlib.figure.Figure`` (no pyplot: no global state, thread-safe; what the
    PNG and the Python API's ``figure`` show). ``size``: in pixels at ``DPI`` (default: the layout's).

    Several panels share one key of the cases, below them all; each panel keeps its own entries (the
    object, eq. 14) under it. Each legend gets as many columns (at most four) as fit its width, its
    entries wrapped if one alone is wider: a legend wider than its panel would squeeze the panel."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    n = len(run.panels)
    cols, rows = 1, n  # two columns would leave each panel under half the image's width
    if size is not None:
        inches = (size[0] / DPI, size[1] / DPI)
    else:
        inches = _path_size(run.panels[0]) if n == 1 and run.panels[0].xy else (6.4 * cols, 3.4 * rows + 0.6)
    fig = Figure(figsize=inches, dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)  # a renderer to measure the legends and the title with
    axes = fig.subplots(rows, cols, squeeze=False).ravel()
    slot = 0.8 * fig.bbox.width / cols  # pixels a legend may take under its panel
    renderer = fig.canvas.get_renderer()
    cases: dict[int, object] = {}  # one legend entry per case, whichever panel drew it first
    for ax, panel in zip(axes, run.panels):
        drawn, others = _draw(ax, panel, analytic)
        for case, handle in drawn.items():
            cases.setdefault(case, handle)
        own = others if n > 1 else [*drawn.values(), *others]  # several panels: the cases' key is shared
        if own:
            _fitted_legend(_under(ax), own, slot, renderer)  # below the panel, so no curve is hidden under it
    if n > 1 and cases:
        _fitted_legend(_at_the_bottom(fig), [cases[k] for k in sorted(cases)], 0.95 * fig.bbox.width, renderer)
    if n > 1 and not any(panel.xy for panel in run.panels):  # stacked time plots: one time axis, at the bottom
        for ax in axes[: n - 1]:
            ax.set_xlabel("")
            ax.tick_params(labelbottom=False)
    title = fig.suptitle(run.title, fontsize=11)
    _wrap_to(title, 0.95 * fig.bbox.width, renderer)
    return fig


def _wrap_to(text, width: float, renderer) -> None:
    """Wrap a matplotlib ``Text`` at word boundaries until it is at most ``width`` pixels wide."""
    words = text.get_text()
    chars = len(words)
    while text.get_window_extent(renderer).width > width and chars > 12:
        chars = int(chars * 0.85)
        text.set_text("\n".join(textwrap.wrap(words, chars)))


def _fitted_legend(make, handles: list, slot: float, renderer) -> None:
    """``make(handles, labels, ncol)`` → a legend, in the most columns (≤ 4) that fit in ``slot``
    pixels, its entries wrapped to fit when a single column is still too wide."""
    labels = [h.get_label() for h in handles]
    chars = max(map(len, labels), default=1)
    ncol = min(len(handles), 4)
    while True:
        legend = make(handles, ["\n".join(textwrap.wrap(label, chars)) or label for label in labels], ncol)
        if legend.get_window_extent(renderer).width <= slot or (ncol == 1 and chars <= 16):
            return
        legend.remove()
        if ncol > 1:
            ncol -= 1
        else:
            chars = max(16, int(chars * 0.8))


def _under(ax):
    """A legend maker: the legend centred under ``ax``, 30 pt below it (under the x label)."""
    from matplotlib.transforms import offset_copy

    def make(handles, labels, ncol):
        return ax.legend(
            handles=handles,
            labels=labels,
            fontsize=7,
            loc="upper center",
            bbox_to_anchor=(0.5, 0.0),  # a fixed 30 pt under the axes (below the x label), whatever their height
            bbox_transform=offset_copy(ax.transAxes, fig=ax.figure, y=-30, units="points"),
            ncol=ncol,
            frameon=False,
        )

    return make


def _at_the_bottom(fig):
    """A legend maker: one legend for the whole figure, below every panel."""

    def make(handles, labels, ncol):
        return fig.legend(
            handles=handles, labels=labels, fontsize=8, loc="outside lower center", ncol=ncol, frameon=False
        )

    return make


def _path_size(panel: PanelData, width: float = 5.2) -> tuple[float, float]:
    """Figure size (in) for one x–y panel with equal scales: the axes box takes the data's aspect
    (clipped to 0.2-1.7), plus room for the titles above and the labels and legend below."""
    xs = np.concatenate([line.x for line in panel.lines])
    ys = np.concatenate([line.y for line in panel.lines])
    span_x, span_y = float(np.ptp(xs)), float(np.ptp(ys))
    aspect = min(max(span_y / span_x, 0.2), 1.7) if span_x > 0 and span_y > 0 else 1.0
    return width, (width - 0.9) * aspect + 1.3


def _draw(ax, panel: PanelData, analytic: bool) -> tuple[dict[int, object], list]:
    """Draw ``panel`` on ``ax``; its legend entries: {case: line} and the rest (object, eq. 14, marker)."""
    right = ax.twinx() if any(line.right for line in panel.lines) else None
    cases, handles = {}, []
    for line in panel.lines:
        colour = PALETTE[line.case % len(PALETTE)] if line.case >= 0 else OBJECT_LINE
        target = right if line.right else ax
        if line.role == "case":
            cases.setdefault(line.case, target.plot(line.x, line.y, color=colour, lw=1.6, label=line.label)[0])
        elif line.role == "analytic" and analytic:  # on top, in black: it lies on its case's curve
            target.plot(line.x, line.y, color=ANALYTIC_LINE, lw=0.8, ls=(0, (3, 3)), zorder=4, label="_")
        elif line.role == "object":
            handles += target.plot(line.x, line.y, color=colour, lw=1.0, ls=(0, (2, 2)), label=line.label)
        elif line.role == "level":
            handles += target.plot(line.x, line.y, color=colour, lw=1.0, ls="-.", label=line.label)
        elif line.role == "marker":
            handles += target.plot(line.x, line.y, "o", color=RED, ms=6, label=line.label)
    if analytic and any(line.role == "analytic" for line in panel.lines):
        handles += ax.plot([], [], color=ANALYTIC_LINE, lw=0.8, ls=(0, (3, 3)), label="eq. 14 (analytic)")
    ax.set_title(panel.title, fontsize=10, loc="left")
    ax.set_xlabel(panel.x_label)
    ax.set_ylabel(panel.y_label)
    ax.grid(True, lw=0.4, alpha=0.5)
    if panel.xy:
        ax.set_aspect("equal", adjustable="datalim")  # equal scales; the box fills its slot
    if right is not None:
        right.set_ylabel(panel.right_label, color=OBJECT_LINE)
        right.tick_params(axis="y", colors=OBJECT_LINE)
    return cases, handles
