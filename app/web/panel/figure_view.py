"""A larger view of the reproduced figure, and a text-size control, for a projector or a small screen.

*Large figure view* opens a window over the scene (viser panels floated over the canvas, beside the
docked main panel) that holds the whole figure at once: a caption (the figure's title and the key of
its colours, for every chart), then its charts (``layout``: one column, or two side by side for three
or four charts on a landscape canvas), each as high as lets the charts, their titles and the caption
fit the canvas's height without scrolling; *Close the large view* (the same button, relabelled) puts
it away. On a page under ``SHEET_PX`` wide (a phone upright) viser draws no floating panel: the
button then says to turn the phone.

*Text size* scales every text of the page: the panel's (viser's root font size, 92.5 % of the
browser's, times the factor: Mantine sizes its text in rem), the charts' titles and legends (em) and
the charts' axes, which uPlot draws on a canvas in px (``axis_font``: tick and label fonts and the
room kept for them grow by the same factor).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import viser

from . import events as ev
from .events import Post

__all__ = [
    "AXIS_PX",
    "TEXT_PX",
    "MARGIN_PX",
    "SHEET_PX",
    "TURN_PHONE",
    "TEXT_SIZES",
    "FigureView",
    "Layout",
    "axis_font",
    "build_figure_view",
    "caption_lines",
    "layout",
    "scale_of",
    "style_sheet",
    "x_room",
]

TEXT_SIZES = ("100 %", "125 %", "150 %")
ROOT_PERCENT = 92.5  # viser's own root font size (of the browser's 16 px): Mantine's rem
TEXT_PX = 12.95  # px: the panel's text (viser's markdown) at 100 %
AXIS_PX = 12  # px: uPlot's axis font at 100 %
MARGIN_PX = 8  # px between the large view and the canvas's edges
# px: viser lays a page narrower than this (Mantine's xs breakpoint) out as a phone's, its panel a bottom
# sheet and no floating panel drawn: there the large view cannot show, and says so (turn the phone)
SHEET_PX = 576
TURN_PHONE = "The large figure view needs a wider screen: turn the phone sideways (or widen the window)."
# The large view's height that is not a chart's plot area, px at 100 % text (each times the text-size factor;
# measured in Chromium): the window's bar and tab row; the caption's margins and each of its lines; each
# chart's title and frame and the gap to the next; the panel's padding under the last chart.
HEADER_PX, CAPTION_GAP_PX, LINE_PX, PER_CHART_PX, BOTTOM_PX = 52.0, 24.0, 20.0, 41.0, 14.0
CHAR_EM = 0.55  # a caption character's mean width, in em (sans-serif; bold is wider)
SAFETY_PX = 6.0  # px kept free (rounding, a scroll bar's border)
MIN_CHART_PX = 40  # px: a chart's plot area never lower


@dataclass
class FigureView:
    """The large view, two floating panels (the left or only column, the right one), each a caption and
    charts, and its two controls in the main panel."""

    open_button: viser.GuiButtonHandle
    text_size: viser.GuiDropdownHandle
    style: viser.GuiHtmlHandle
    panels: tuple[viser.PanelHandle, viser.PanelHandle]
    captions: tuple[viser.GuiMarkdownHandle, viser.GuiMarkdownHandle]
    plots: tuple[list[viser.GuiUplotHandle], list[viser.GuiUplotHandle]]

    @property
    def scale(self) -> float:
        """The text size chosen, as a factor (1.0 at 100 %)."""
        return scale_of(self.text_size.value)


@dataclass(frozen=True)
class Layout:
    """Where the large view puts a figure's n charts: ``columns`` panels of ``size`` (width, height) px,
    chart i in column ``cells[i][0]`` (its ``cells[i][1]``-th), ``heights[i]`` px high, drawing its x axis
    when ``axes[i]``; each column's caption ``lines`` lines high, of which its text takes ``own[c]`` (the
    rest blank: the columns' first charts line up)."""

    columns: int
    size: tuple[int, int]
    cells: tuple[tuple[int, int], ...]
    heights: tuple[int, ...]
    axes: tuple[bool, ...]
    lines: int
    own: tuple[int, ...]

    def column(self, c: int) -> list[int]:
        """The charts of column ``c``, top to bottom."""
        return [i for i, cell in enumerate(self.cells) if cell[0] == c]

    def x(self, c: int) -> int:
        """Column ``c``'s left edge, px from the canvas's."""
        return MARGIN_PX + c * (self.size[0] + MARGIN_PX)


def scale_of(choice: str) -> float:
    """A TEXT_SIZES entry as a factor: "125 %" → 1.25."""
    return float(choice.split()[0]) / 100.0


def build_figure_view(gui: viser.GuiApi, post: Post, n_plots: int) -> FigureView:
    """The button and the text-size dropdown (in the current folder), and the large view, hidden."""
    open_button = gui.add_button(
        "Large figure view", icon=viser.Icon.ARROWS_MAXIMIZE, disabled=True, hint="The whole figure over the scene"
    )
    text_size = gui.add_dropdown("Text size", TEXT_SIZES, initial_value=TEXT_SIZES[0], hint="Every text and chart")
    style = gui.add_html(style_sheet(1.0))
    panels, captions, plots = [], [], []
    for column, count in enumerate((n_plots, (n_plots + 1) // 2)):
        panels.append(gui.add_panel(visible=False))
        with panels[-1].add_tab("Figure" if column == 0 else "Figure, right"):
            captions.append(gui.add_markdown(""))
            plots.append(
                [
                    gui.add_uplot(
                        (np.zeros(2), np.zeros(2)), ({"label": "t"}, {"label": "-"}), height=200, visible=False
                    )
                    for _ in range(count)
                ]
            )
    open_button.on_click(lambda e: post(ev.FigureViewEdited(e.client, True)))
    text_size.on_update(lambda e: post(ev.FigureViewEdited(e.client, None)))
    return FigureView(open_button, text_size, style, tuple(panels), tuple(captions), tuple(plots))


def style_sheet(scale: float) -> str:
    """The page's root font size at ``scale`` times viser's (every rem and em of the panel follows)."""
    return f"<style>html {{font-size: {ROOT_PERCENT * scale:.2f}% !important;}}</style>"


def axis_font(scale: float, side: str) -> dict:
    """uPlot options of an ``side`` ("x": under the chart, "y": beside it) axis for text at ``scale``: its
    tick and label fonts and the room kept for them (px): across an x axis a tick, a line of text and its
    label; beside a y axis a tick label's ~6 characters."""
    px = round(AXIS_PX * scale)
    size = 16 + 1.8 * px if side == "x" else 14 + 3.3 * px
    return {"font": f"{px}px sans-serif", "labelFont": f"bold {px}px sans-serif", "size": round(size),
            "labelSize": round(8 + 1.5 * px)}  # fmt: skip


def x_room(scale: float) -> int:
    """px of a chart's height that its x axis takes (``axis_font``'s size and label size)."""
    a = axis_font(scale, "x")
    return a["size"] + a["labelSize"]


def caption_lines(texts: tuple[str, ...], width: float, scale: float) -> int:
    """Lines the caption's ``texts`` (each its own line, plain) wrap to in ``width`` px at ``scale``."""
    per_line = max(1.0, (width - 40.0 * scale) / (CHAR_EM * TEXT_PX * scale))
    return sum(max(1, math.ceil(len(t) / per_line)) for t in texts)


def layout(canvas: tuple[int, int], xy: tuple[bool, ...], scale: float, title: str, key: str) -> Layout:
    """The large view over a ``canvas`` (width, height px) for charts of which ``xy[i]`` are x-y ones, at
    text ``scale``, its caption the figure's ``title`` and ``key`` (plain text).

    Up to two charts stack in one column as wide as the canvas; three or four go in two columns side by
    side on a landscape canvas (a 2 × 2 grid: stacked, four charts at 1280×720 leave a 150 % text's plots
    40 px high), the title over the left, the key over the right; on a portrait one (a phone) they stack.
    A time chart above another time chart hides its t axis (the one below reads for both). The plot
    areas are equal, p = (H − fixed − Σ x axes) / k − per chart for the k charts of the fuller column,
    so the charts, titles and caption fill the height H."""
    n = max(1, len(xy))
    columns = 2 if n > 2 and canvas[0] >= canvas[1] else 1
    width = (int(canvas[0]) - (columns + 1) * MARGIN_PX) // columns
    height = int(canvas[1]) - 2 * MARGIN_PX
    cells = tuple((i % columns, i // columns) for i in range(n))
    below = {cells[i]: i for i in range(n)}
    axes = tuple(
        xy[i] or (cells[i][0], cells[i][1] + 1) not in below or xy[below[(cells[i][0], cells[i][1] + 1)]]
        for i in range(n)
    )
    texts = ((title, key),) if columns == 1 else ((title,), (key,))
    own = tuple(caption_lines(t, width, scale) for t in texts)
    lines = max(own)
    fixed = scale * (HEADER_PX + CAPTION_GAP_PX + LINE_PX * lines + BOTTOM_PX) + SAFETY_PX
    plot = height
    for c in range(columns):
        mine = [i for i in range(n) if cells[i][0] == c]
        free = height - fixed - sum(axes[i] for i in mine) * x_room(scale) - len(mine) * PER_CHART_PX * scale
        plot = min(plot, math.floor(free / len(mine)))
    plot = max(MIN_CHART_PX, plot)
    heights = tuple(plot + (x_room(scale) if shown else 0) for shown in axes)
    return Layout(columns, (width, height), cells, heights, axes, lines, own)
