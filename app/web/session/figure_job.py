"""A session's *Reproduce figure*: one run at a time in the pool process, its progress, the figure shown.

The run is ``live/figure_pool.py``'s (a pure function of the preset file, in another process); this
job submits it, moves the panel's progress bar and its label (the case being run, the percentage)
while it runs (polled each tick), and shows the result:
the time panels in uPlot, the x-y panels on the scene's floor, the CSV and PNG downloads. A figure
belongs to its preset: choosing another clears it and cancels a run for it.
"""

from __future__ import annotations

from concurrent.futures import Future

from ...colours import NOTICE_WARNING
from ...exceptions import VbicError
from ...scenario.preset import PresetFile
from ..live.figure_pool import POOL
from ..panel.figure_view import MARGIN_PX, SHEET_PX, TURN_PHONE, layout, style_sheet
from ..panel.gui import GuiHandles
from ..panel.reproduce import (
    FigureRun,
    clear_figure,
    key_entries,
    key_line,
    key_markdown,
    legend_markdown,
    progress_markdown,
    show_figure,
)
from ..scene.scene import show_paths
from ..scene.view import View

__all__ = ["FigureJob"]


class FigureJob:
    """The figure of one session's view and panel."""

    def __init__(self, view: View, gui: GuiHandles) -> None:
        self.view, self.gui = view, gui
        self.figure: FigureRun | None = None  # the shown figure (always of the shown preset)
        self.scene_paths: list = []  # the figure's paths on the floor
        self._job: tuple[int, Future] | None = None  # (token, future) of a run in the pool
        self._large: tuple[int, int] | None = None  # the canvas the open large view covers, px (None: closed)
        self._running: tuple[str, list[str]] = ("", [])  # the running figure's title and case labels

    @property
    def large_open(self) -> bool:
        """The large figure view is open."""
        return self._large is not None

    @property
    def running(self) -> bool:
        return self._job is not None

    def start(self, presets: PresetFile) -> None:
        """Run ``presets``' figure in the pool process (one per session at a time)."""
        if self._job is not None:
            self.view.notify("Reproduce figure", "already running for this tab", color=NOTICE_WARNING)
            return
        self._job = POOL.submit(presets)
        g = self.gui
        self._running = (presets.base.title, [c.label for c in presets.cases])
        with self.view.atomic():
            g.reproduce.disabled = g.figure.reproduce_mine.disabled = True
            g.progress.value = 0.0
            g.progress.visible = True
            g.figure.caption.content = progress_markdown(*self._running, 0.0)

    def poll(self, preset_name: str) -> None:
        """The run's progress; the figure shown when done, if it is still of ``preset_name`` (each tick)."""
        if self._job is None:
            return
        token, future = self._job
        g = self.gui
        if not future.done():
            fraction = POOL.progress(token)
            value = round(100.0 * fraction)
            if value != g.progress.value:  # the bar and, under it, the case being run (one batch: one state)
                with self.view.atomic():
                    g.progress.value = value
                    g.figure.caption.content = progress_markdown(*self._running, fraction)
            return
        self._job = None
        POOL.forget(token)
        g.reproduce.disabled = g.figure.reproduce_mine.disabled = False
        g.progress.visible = False
        try:
            run = future.result()
            if run.preset == preset_name:  # (a figure of a preset left meanwhile is dropped)
                self.show(run)
        except VbicError as err:
            self.view.notify("Reproduce figure failed", str(err))
        except Exception as err:  # the pool process died, or a bug in the figure: say so, keep serving
            self.view.notify("Reproduce figure failed", f"{type(err).__name__}: {err}")

    def cancel(self) -> None:
        if self._job is not None:
            POOL.cancel(*self._job)  # queued: never runs; running: stops at its next progress report
            self._job = None

    def show(self, run: FigureRun) -> None:
        self.figure = run
        g = self.gui.figure
        with self.view.atomic():
            self.redraw()
            g.caption.content = legend_markdown(run, run.title)
            g.view.open_button.disabled = False
            g.analytic.visible = run.has_analytic
            self.gui.download.disabled = g.download_png.disabled = False
            paths = run.paths if any(p.xy for p in run.panels) else ()
            self.scene_paths = show_paths(self.view.scene, self.scene_paths, paths)

    def clear(self) -> None:
        """No figure (and no run for one)."""
        self.cancel()
        self.figure = None
        g = self.gui
        g.reproduce.disabled = g.figure.reproduce_mine.disabled = False
        g.progress.visible = False
        clear_figure(g.figure.plots)
        self.view_edited(None, False)  # (the large view closes with its figure)
        g.figure.view.open_button.disabled = True
        g.download.disabled = g.figure.download_png.disabled = True
        self.scene_paths = show_paths(self.view.scene, self.scene_paths, ())

    def redraw(self) -> None:
        """The shown figure in the panel's charts and, when open, the large view's, at the text size."""
        g, run = self.gui.figure, self.figure
        if run is None:
            return
        scale, v = g.view.scale, g.view
        show_figure(g.plots, run, g.analytic.value, scale)
        if self._large is None:
            return
        panels = run.panels[: len(v.plots[0])]
        key = key_entries(run, g.analytic.value)
        plan = layout(self._large, tuple(p.xy for p in panels), scale, run.title, "   ".join(t for _, t in key))
        one = plan.columns == 1
        texts = (key_markdown(run, g.analytic.value), "") if one else (f"**{run.title}**", key_line(key))
        for c, (panel, caption, plots) in enumerate(zip(v.panels, v.captions, v.plots)):
            if c >= plan.columns:
                panel.visible = False
                continue
            which = plan.column(c)
            boxes = [(plan.size[0], plan.heights[i], plan.axes[i]) for i in which]
            show_figure(plots, run, g.analytic.value, scale, boxes, which)
            text = texts[c]  # (each column's caption as many lines high: the rows line up)
            caption.content = text + "  \n&nbsp;" * (plan.lines - plan.own[c])
            panel.float(x=plan.x(c), y=MARGIN_PX, width=plan.size[0], height=plan.size[1])
            panel.visible = True

    def view_edited(self, client, opened: bool | None) -> None:
        """The large view opened over ``client``'s canvas (True; the button again: closed), closed
        (False), or the text size changed (None): the page's style sheet, the live charts' axes and the
        figure's charts again (``panel/figure_view.py``)."""
        v = self.gui.figure.view
        if opened and self._large is not None:  # (the main panel's button again: it closes the view)
            opened = False
        with self.view.atomic():
            if opened is None:
                v.style.content = style_sheet(v.scale)
                self.gui.plots.set_text_scale(v.scale)
            elif opened and self.figure is not None:
                cam = client.camera if client is not None else None
                self._large = (cam.image_width, cam.image_height) if cam is not None and cam.image_width else (900, 700)
                if self._large[0] <= SHEET_PX:  # (a phone upright: viser draws no floating panel there)
                    self._large = None
                    client.add_notification("Large figure view", TURN_PHONE, auto_close_seconds=8, color=NOTICE_WARNING)
                    return
                v.open_button.label = "Close the large view"
            elif not opened or self.figure is None:
                self._large = None
                for panel in v.panels:
                    panel.visible = False
                v.open_button.label = "Large figure view"
            self.redraw()
