"""'Reproduce figure': run a preset's sweep cases off the live loop, overlay one curve per case.

``run_figure`` is pure apart from its progress callback: it returns the overlay
(common time base, the displacement along the axis the figure is about) and the
CSV bytes; ``show_figure`` puts it in a uPlot panel.
"""

from __future__ import annotations

import io
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import viser

from ..physics.robot import Robot
from ..run.analysis import predicted_step
from ..run.runner import RunResult, run_case, write_csv
from ..scenario.preset import PresetFile


@dataclass(frozen=True)
class FigureRun:
    """One curve per sweep case: ``curves[i]`` is the displacement X − X(0) along ``axis``, m.

    predictions: (case index, eq. 14's analytic step response) for the cases where it applies.
    """

    title: str
    labels: tuple[str, ...]
    t: np.ndarray
    axis: str
    curves: tuple[np.ndarray, ...]
    object_curve: np.ndarray | None  # None for a fixed object (it would only squash the scale)
    csv_bytes: bytes
    predictions: tuple[tuple[int, np.ndarray], ...] = ()
    y_label: str = ""  # what the curves are, when not the displacement along ``axis``


def run_figure(presets: PresetFile, progress: Callable[[float], None]) -> FigureRun:
    results: list[RunResult] = []
    robot = None
    n = len(presets.cases)
    for i, case in enumerate(presets.cases):
        robot = robot if robot is not None and robot.name == case.robot else Robot(case.robot)
        results.append(run_case(case, robot=robot, progress=lambda f, i=i: progress((i + f) / n)))
    progress(1.0)
    if any(case.params.whole_arm.enabled for case in presets.cases):
        return _whole_arm_figure(presets, results)
    axis = max(("x", "y"), key=lambda a: max(np.ptp(r.column(a)) for r in results))
    t = results[0].column("t")
    curves = tuple(np.interp(t, r.column("t"), r.column(axis) - r.column(axis)[0]) for r in results)
    obj = None
    if presets.base.obj.motion != "step":
        obj = results[0].column(axis + "o") - results[0].column(axis)[0]
    buffer = io.StringIO()
    write_csv(buffer, results)
    return FigureRun(
        presets.base.title,
        tuple(r.label for r in results),
        t,
        axis,
        curves,
        obj,
        buffer.getvalue().encode(),
        _predictions(presets, t, axis),
    )


def _whole_arm_figure(presets: PresetFile, results: list[RunResult]) -> FigureRun:
    """The link spheres' story: each case's clearance LED ↔ links and its end-point deviation |X − X_d|."""
    t = results[0].column("t")
    clearance = [np.interp(t, r.column("t"), r.column("clearance")) for r in results]
    deviation = []
    for r, case in zip(results, presets.cases):
        x_d = np.array([r.column("x")[0], r.column("y")[0]]) + case.params.endpoint.x_desired_offset
        deviation.append(np.interp(t, r.column("t"), np.hypot(r.column("x") - x_d[0], r.column("y") - x_d[1])))
    buffer = io.StringIO()
    write_csv(buffer, results)
    labels = tuple(f"clearance: {r.label}" for r in results) + tuple(f"|X - X_d|: {r.label}" for r in results)
    return FigureRun(
        presets.base.title,
        labels,
        t,
        "clearance",
        tuple(clearance + deviation),
        None,
        buffer.getvalue().encode(),
        y_label="clearance LED-links and end-point deviation |X - X_d|, m",
    )


def _predictions(presets: PresetFile, t: np.ndarray, axis: str) -> tuple[tuple[int, np.ndarray], ...]:
    out = []
    for i, case in enumerate(presets.cases):
        if case.obj.motion == "step":
            predicted = predicted_step(case.params, case.obj.position - case.params.endpoint.x_desired_offset, t)
            if predicted is not None and "xy"[predicted[0]] == axis:
                out.append((i, predicted[1] + case.params.endpoint.x_desired_offset[predicted[0]]))
    return tuple(out)


PALETTE = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b")


def show_figure(plot: viser.GuiUplotHandle, run: FigureRun) -> None:
    """One line per case, the object dashed, eq. 14's prediction dotted where it applies
    (call inside one atomic batch: series and data change together)."""
    series = [{"label": "t (s)"}] + [
        {"label": label, "stroke": PALETTE[i % len(PALETTE)], "width": 2} for i, label in enumerate(run.labels)
    ]
    if run.object_curve is not None:
        series.append({"label": f"{run.axis}_o", "stroke": "#888888", "width": 1, "dash": [4, 4]})
    series += [
        {"label": f"eq. 14: {run.labels[i]}", "stroke": PALETTE[i % len(PALETTE)], "width": 1, "dash": [2, 3]}
        for i, _ in run.predictions
    ]
    plot.series = tuple(series)
    obj = () if run.object_curve is None else (run.object_curve,)
    plot.data = (run.t, *run.curves, *obj, *(curve for _, curve in run.predictions))
    plot.title = f"{run.title}: {run.y_label or f'{run.axis} - {run.axis}(0), m'}"
    plot.visible = True
