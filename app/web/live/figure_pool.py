"""'Reproduce figure' runs in a process pool, never on the live loop's interpreter.

A figure is every sweep case of a preset simulated headless: seconds of CPU. On a
thread beside the live tabs it took their GIL (other tabs fell to RTF 0.69 while it
ran); here it runs in one pool process at a lower priority (``nice``), so the live
simulations come first and a busy machine makes the figure slower, not the class.
One figure runs at a time; further ones queue. The pool process is forked from a
small fork server (not from the threaded viser process) and lives as long as the app.

It never outlives the app, even one killed with SIGKILL: the fork server stays while any process
it forked holds its "alive" pipe, and the resource tracker while any holds its pipe, so the pool
process is the one to go. Each pool process blocks, on a thread of its own, on a pipe whose only
writer is the viser process; the pipe's end-of-file (the writer's death, however it died) makes
it exit at once, and then the fork server and the resource tracker see theirs and exit too.

``run_figure`` (what the pool process runs) is ``run/figure_data.run_figure`` plus the PNG
(``run/figure.py``), so the app's *Download PNG* is the same picture as ``vbic-demo figure``:
a pure function returning a frozen ``FigureRun``; its progress reaches the session through a
queue drained by ``progress(token)``.
"""

from __future__ import annotations

import multiprocessing
import os
import queue
import signal
import threading
from collections.abc import Callable
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import replace

from ...scenario.preset import PresetFile

__all__ = ["CANCEL_SLOTS", "FigureCancelled", "FigurePool", "NICE", "POOL", "run_figure"]

NICE = 10  # the pool process's niceness added to the server's (lower priority than the live tabs)
CANCEL_SLOTS = 4096  # cancel flags shared with the pool, one per token modulo this
_progress_to = None  # in the pool process: where progress goes
_cancelled = None  # in the pool process: the shared cancel flags


class FigureCancelled(Exception):
    """The tab that asked for a figure closed (or left it): the pool stops the run at its next progress report."""


def _init(progress_to, cancelled, nice: int, server_alive=None) -> None:
    """The pool process's set-up. It ignores a terminal's Ctrl-C: the server shuts the pool down;
    ``server_alive``: the reading end of the pipe only the server writes to (see the module's text)."""
    global _progress_to, _cancelled
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _progress_to, _cancelled = progress_to, cancelled
    if server_alive is not None:
        threading.Thread(target=_exit_with_server, args=(server_alive,), name="vbic-pool-watch", daemon=True).start()
    try:
        os.nice(nice)
    except OSError:
        pass


def _exit_with_server(server_alive) -> None:
    """Block until the server's end of the pipe closes (it never writes), then end this process."""
    try:
        server_alive.recv_bytes()
    except (EOFError, OSError):
        pass
    os._exit(0)


def run_figure(presets: PresetFile, progress: Callable[[float], None]):
    """The figure with its PNG (runs in the pool process; matplotlib is imported there only)."""
    from ...run.figure import render_png
    from ...run.figure_data import run_figure as compute_figure

    run = compute_figure(presets, progress)
    return replace(run, png_bytes=render_png(run))


def _run(presets: PresetFile, token: int):

    def progress(fraction: float) -> None:
        if _cancelled[token % CANCEL_SLOTS]:
            raise FigureCancelled(f"figure {token} cancelled")
        _progress_to.put((token, fraction))

    return run_figure(presets, progress)


class FigurePool:
    """One lazily started pool process for every session's Reproduce figure."""

    def __init__(self, workers: int = 1) -> None:
        self.workers = workers
        self._lock = threading.Lock()
        self._executor: ProcessPoolExecutor | None = None
        self._reports = None
        self._cancelled = None
        self._alive = None  # (reader, writer): the pool processes read, only this process writes (never does)
        self._progress: dict[int, float] = {}
        self._tokens = 0

    def _start(self) -> ProcessPoolExecutor:
        if self._executor is None:
            context = multiprocessing.get_context("forkserver" if os.name == "posix" else "spawn")
            self._reports = context.Queue()
            self._cancelled = context.RawArray("b", CANCEL_SLOTS)
            if self._alive is None:
                self._alive = context.Pipe(duplex=False)
            self._executor = ProcessPoolExecutor(
                self.workers,
                mp_context=context,
                initializer=_init,
                initargs=(self._reports, self._cancelled, NICE, self._alive[0]),
            )
        return self._executor

    def submit(self, presets: PresetFile) -> tuple[int, Future]:
        """Start (or queue) a figure; (token for ``progress``, future of its FigureRun)."""
        with self._lock:
            self._tokens += 1
            token = self._tokens
            self._progress[token] = 0.0
            executor = self._start()
            self._cancelled[token % CANCEL_SLOTS] = 0
            return token, executor.submit(_run, presets, token)

    def call(self, fn: Callable, *args) -> Future:
        """Run ``fn(*args)`` (a module-level function, its arguments picklable) in the pool process, after
        the figures queued before it; e.g. a tab's *Record* page (``session/tab_recording.py``)."""
        with self._lock:
            return self._start().submit(fn, *args)

    def cancel(self, token: int, future: Future) -> None:
        """Stop figure ``token``: a queued one never runs, a running one stops at its next progress report
        (every 500 control steps), so a closed tab's figure does not keep the pool busy."""
        future.cancel()
        with self._lock:
            if self._cancelled is not None:
                self._cancelled[token % CANCEL_SLOTS] = 1
            self._progress.pop(token, None)

    def progress(self, token: int) -> float:
        """Fraction done of figure ``token`` (0 while queued)."""
        with self._lock:
            while self._reports is not None:
                try:
                    t, fraction = self._reports.get_nowait()
                except queue.Empty:
                    break
                if t in self._progress:
                    self._progress[t] = fraction
            return self._progress.get(token, 1.0)

    def forget(self, token: int) -> None:
        with self._lock:
            self._progress.pop(token, None)

    def pids(self) -> list[int]:
        """Process ids of the pool's processes (none before the first figure)."""
        with self._lock:
            return [] if self._executor is None else list(self._executor._processes)

    def close(self) -> None:
        with self._lock:
            if self._executor is not None:
                self._executor.shutdown(wait=False, cancel_futures=True)
                self._executor = None


POOL = FigurePool()  # the process's one pool (every server's sessions share it)
