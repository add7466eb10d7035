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
from ..panel.gui import GuiHandles
from ..panel.reproduce import FigureRun, clear_figure, legend_markdown, progress_markdown, show_figure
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
        self._running: tuple[str, list[str]] = ("", [])  # the running figure's title and case labels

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
        g.reproduce.disabled = g.figure.reproduce_mine.disabled = True
        g.progress.value = 0.0
        g.progress.visible = True
        self._running = (presets.base.title, [c.label for c in presets.cases])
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
            if value != g.progress.value:  # the bar and, under it, the case being run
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
            show_figure(g.plots, run, g.analytic.value)
            g.caption.content = legend_markdown(run, run.title)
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
        g.download.disabled = g.figure.download_png.disabled = True
        self.scene_paths = show_paths(self.view.scene, self.scene_paths, ())
