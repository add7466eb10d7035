"""A preset's figure as numbers: every sweep case simulated, then each ``[[panel]]`` of its layout.

``run_figure`` is a pure function of the preset (apart from its progress callback) returning a
frozen ``FigureRun``: the panels as lines (what to draw, in display units), the end-point's path
per case (for the scene's floor) and the CSV bytes of the runs (``vbic-demo run`` format). The
app's uPlot panels and the PNG export (``figure.py``) only draw a ``FigureRun``. Each panel kind
of ``scenario/figure_layout.LAYOUTS`` has one function in ``PANEL_DATA`` here.
"""

from __future__ import annotations

import io
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from ..colours import PALETTE
from ..physics.robot import Robot
from ..scenario.figure_layout import LAYOUTS, QUANTITY_LABELS, PanelSpec
from ..scenario.preset import PresetFile
from ..scenario.preset import check_case_count as _check_cases
from .analysis import predicted_step
from .runner import RunResult, run_case, write_csv

MAX_CASES = len(PALETTE)  # a figure draws at most this many cases: one colour each, a legend that fits
PATH_POINTS = 400  # points per case kept for the floor drawing


@dataclass(frozen=True)
class Line:
    """One curve: ``role`` "case" (solid, ``case``'s colour), "analytic" (eq. 14: dashed, thinner,
    the case's colour), "object" (grey, dashed), "level" (a constant marked, grey dash-dotted) or
    "marker" (a point, the fixed object);
    ``right``: on the panel's right-hand axis."""

    label: str
    x: np.ndarray
    y: np.ndarray
    role: str
    case: int = -1
    right: bool = False


@dataclass(frozen=True)
class PanelData:
    kind: str
    title: str
    x_label: str
    y_label: str
    lines: tuple[Line, ...]
    xy: bool = False  # an x–y plot (equal scales) rather than over t
    right_label: str = ""


@dataclass(frozen=True)
class FigureRun:
    """The figure of preset ``preset``: ``panels`` in the layout's order, one case per ``labels`` entry.

    paths[i]: the end-point's (N, 2) world path in case i (floor drawing); csv_bytes: every case's run.
    """

    preset: str
    title: str
    labels: tuple[str, ...]
    panels: tuple[PanelData, ...]
    paths: tuple[np.ndarray, ...]
    csv_bytes: bytes
    png_bytes: bytes = b""  # filled in by whoever renders it (the app's pool, figure.render_png)

    @property
    def has_analytic(self) -> bool:
        return any(line.role == "analytic" for p in self.panels for line in p.lines)


def run_figure(presets: PresetFile, progress: Callable[[float], None] = lambda f: None) -> FigureRun:
    """Simulate every case of ``presets`` and lay out its panels (DivergenceError if a case blows up;
    PresetError, before anything runs, for more than ``MAX_CASES`` cases)."""
    check_case_count(presets)
    results: list[RunResult] = []
    robot = None
    n = len(presets.cases)
    for i, case in enumerate(presets.cases):
        robot = robot if robot is not None and robot.name == case.robot else Robot(case.robot)
        results.append(run_case(case, robot=robot, progress=lambda f, i=i: progress((i + f) / n)))
    progress(1.0)
    return figure_from_runs(presets, results)


def figure_from_runs(presets: PresetFile, results: list[RunResult]) -> FigureRun:
    """The layout of ``presets`` applied to its cases' runs (one per case, in order; a preset without
    a sweep names its one curve "end-point"; PresetError for more than ``MAX_CASES`` cases)."""
    check_case_count(presets)
    if len(results) == 1 and presets.cases[0].label == presets.cases[0].title:
        results = [replace(results[0], label="end-point")]
    letters = len(presets.panels) > 1
    panels = tuple(
        _titled(PANEL_DATA[spec.kind](presets, results, spec), spec, f"({chr(97 + k)}) " if letters else "")
        for k, spec in enumerate(presets.panels)
    )
    buffer = io.StringIO()
    write_csv(buffer, results)
    paths = tuple(_decimate(np.column_stack([r.column("x"), r.column("y")])) for r in results)
    return FigureRun(
        presets.name, presets.base.title, tuple(r.label for r in results), panels, paths, buffer.getvalue().encode()
    )


def check_case_count(presets: PresetFile) -> None:
    """PresetError naming the file if it has more cases than a figure draws (``MAX_CASES``)."""
    _check_cases(presets.source, len(presets.cases), MAX_CASES)


def _titled(panel: PanelData, spec: PanelSpec, prefix: str) -> PanelData:
    title = spec.get("title") or panel.title
    return PanelData(panel.kind, prefix + title, panel.x_label, panel.y_label, panel.lines, panel.xy, panel.right_label)


def _decimate(points: np.ndarray) -> np.ndarray:
    step = max(1, len(points) // PATH_POINTS)
    return np.ascontiguousarray(points[::step])


def _axis(spec: PanelSpec, results: list[RunResult]) -> str:
    axis = spec.get("axis")
    if axis == "auto":
        axis = max(_axes(results[0]), key=lambda a: max(np.ptp(r.column(a)) for r in results))
    return axis


def _axes(r: RunResult) -> str:
    """The task's axes: "xy", or "xyz" for a 3-D robot's run."""
    return "xyz" if "z" in r.columns else "xy"


def _x_d(presets: PresetFile, i: int, r: RunResult) -> np.ndarray:
    """X_d of case i: X(0) (the run's first row) + the preset's offset, m."""
    x0 = np.array([r.column(a)[0] for a in _axes(r)])
    return x0 + presets.cases[i].params.endpoint.x_desired_offset


def _object_moves(presets: PresetFile) -> bool:
    return presets.base.obj.motion != "step"


def _time(presets: PresetFile, results: list[RunResult], spec: PanelSpec) -> PanelData:
    """dX along the axis in mm per case; the moving object (m) on the right; eq. 14 dashed."""
    axis = _axis(spec, results)
    a = "xyz".index(axis)
    lines = []
    for i, r in enumerate(results):
        x_d = _x_d(presets, i, r)
        t = r.column("t")
        lines.append(Line(r.label, t, 1e3 * (r.column(axis) - x_d[a]), "case", i))
    if _object_moves(presets):
        r = results[0]
        lines.append(
            Line(
                f"object {axis}_o - {axis}_d (m)",
                r.column("t"),
                r.column(axis + "o") - _x_d(presets, 0, r)[a],
                "object",
                right=True,
            )
        )
    if spec.get("analytic"):
        for i, (case, r) in enumerate(zip(presets.cases, results)):
            predicted = _analytic(case, r, a)
            if predicted is not None:
                lines.append(Line(f"eq. 14: {r.label}", r.column("t"), predicted, "analytic", i))
    right = f"object {axis}_o - {axis}_d (m)" if _object_moves(presets) else ""
    return PanelData(
        "time", f"d{axis}(t)", "t (s)", LAYOUTS["time"].y_label.format(axis=axis), tuple(lines), right_label=right
    )


def _analytic(case, r: RunResult, a: int) -> np.ndarray | None:
    """Eq. 14's step response dX_a(t) in mm, for a fixed object where it applies (else None)."""
    if case.obj.motion != "step" or case.sensor != type(case.sensor)():
        return None
    offset = case.params.endpoint.x_desired_offset
    predicted = predicted_step(case.params, case.obj.position - offset, r.column("t"))
    if predicted is None or predicted[0] != a:
        return None
    return 1e3 * predicted[1]


def _error(presets: PresetFile, results: list[RunResult], spec: PanelSpec) -> PanelData:
    axis = _axis(spec, results)
    lines = tuple(
        Line(r.label, r.column("t"), 1e3 * (r.column(axis) - r.column(axis + "v")), "case", i)
        for i, r in enumerate(results)
    )
    return PanelData(
        "error", f"e_{axis}(t) = {axis} - {axis}_v", "t (s)", LAYOUTS["error"].y_label.format(axis=axis), lines
    )


def _path(presets: PresetFile, results: list[RunResult], spec: PanelSpec) -> PanelData:
    """The end-point's path dX, dY in mm per case; the object's path (or place) in the same frame."""
    lines = []
    for i, r in enumerate(results):
        x_d = _x_d(presets, i, r)
        lines.append(Line(r.label, 1e3 * (r.column("x") - x_d[0]), 1e3 * (r.column("y") - x_d[1]), "case", i))
    r = results[0]
    x_d = _x_d(presets, 0, r)
    xo, yo = 1e3 * (r.column("xo") - x_d[0]), 1e3 * (r.column("yo") - x_d[1])
    if _object_moves(presets):
        lines.append(Line("object", xo, yo, "object"))
    else:
        lines.append(Line("object (fixed)", xo[:1], yo[:1], "marker"))
    return PanelData("path", "x-y path of the end-point", "dx (mm)", LAYOUTS["path"].y_label, tuple(lines), xy=True)


def _impedance(presets: PresetFile, results: list[RunResult], spec: PanelSpec) -> PanelData:
    q, axis = spec.get("quantity"), spec.get("axis")
    lines = tuple(Line(r.label, r.column("t"), r.column(f"{q}_{axis}"), "case", i) for i, r in enumerate(results))
    label = QUANTITY_LABELS[q]
    return PanelData("impedance", f"{label.split()[0]}(t) along {axis}", "t (s)", label, lines)


def _clearance(presets: PresetFile, results: list[RunResult], spec: PanelSpec) -> PanelData:
    lines = tuple(Line(r.label, r.column("t"), 1e3 * r.column("clearance"), "case", i) for i, r in enumerate(results))
    return PanelData("clearance", "clearance LED - links", "t (s)", LAYOUTS["clearance"].y_label, lines)


def _deviation(presets: PresetFile, results: list[RunResult], spec: PanelSpec) -> PanelData:
    lines = []
    for i, r in enumerate(results):
        x_d = _x_d(presets, i, r)
        gap = np.column_stack([r.column(a) - x_d[k] for k, a in enumerate(_axes(r))])
        lines.append(Line(r.label, r.column("t"), 1e3 * np.linalg.norm(gap, axis=1), "case", i))
    return PanelData("deviation", "end-point deviation |X - X_d|", "t (s)", LAYOUTS["deviation"].y_label, tuple(lines))


def _contact(presets: PresetFile, results: list[RunResult], spec: PanelSpec) -> PanelData:
    lines = tuple(Line(r.label, r.column("t"), r.column("f_contact"), "case", i) for i, r in enumerate(results))
    return PanelData("contact", "contact force |F_c|", "t (s)", LAYOUTS["contact"].y_label, lines)


def _distance(presets: PresetFile, results: list[RunResult], spec: PanelSpec) -> PanelData:
    """|X − X_o| in mm per case, and the radii of the cases' laws as levels: r (vbic), ρ₀ (apf), r_min (cbf)."""
    lines = []
    for i, r in enumerate(results):
        gap = np.column_stack([r.column(a) - r.column(a + "o") for a in _axes(r)])
        lines.append(Line(r.label, r.column("t"), 1e3 * np.linalg.norm(gap, axis=1), "case", i))
    t = results[0].column("t")
    for label, radius in _radii(presets):
        lines.append(Line(f"{label} = {radius:g} m", t[[0, -1]], np.full(2, 1e3 * radius), "level"))
    return PanelData("distance", "distance to the object |X - X_o|", "t (s)", LAYOUTS["distance"].y_label, tuple(lines))


def _radii(presets: PresetFile) -> list[tuple[str, float]]:
    """(name, m) of every distinct radius the cases' laws act at, in case order."""
    radii: dict[float, list[str]] = {}  # one level per radius, its names joined ("r = rho0 = 0.3 m")
    for case in presets.cases:
        law = case.params.law
        name, radius = {"vbic": ("r", case.params.virtual.r), "apf": ("rho0", law.rho0)}.get(
            law.kind, ("r_min", law.r_min)
        )
        names = radii.setdefault(radius, [])
        if name not in names:
            names.append(name)
    return [(" = ".join(names), radius) for radius, names in radii.items()]


def _force(presets: PresetFile, results: list[RunResult], spec: PanelSpec) -> PanelData:
    lines = []
    for i, r in enumerate(results):
        f = np.column_stack([r.column(f"fo_{a}") for a in _axes(r)])
        lines.append(Line(r.label, r.column("t"), np.linalg.norm(f, axis=1), "case", i))
    return PanelData("force", "the law's force |F| on the end-point", "t (s)", LAYOUTS["force"].y_label, tuple(lines))


PANEL_DATA: dict[str, Callable[[PresetFile, list[RunResult], PanelSpec], PanelData]] = {
    "time": _time,
    "error": _error,
    "path": _path,
    "impedance": _impedance,
    "clearance": _clearance,
    "deviation": _deviation,
    "distance": _distance,
    "force": _force,
    "contact": _contact,
}
assert set(PANEL_DATA) == set(LAYOUTS), "every figure layout kind needs its PANEL_DATA function"
