"""Headless runs of a preset's cases, and the CSV of docs/design.md §5.

Columns: case,label,t,x,y,xo,yo,xv,yv,fo_x,fo_y,mo_x,mo_y,bo_x,bo_y,ko_x,ko_y,inside,q1..qn,
then the extensions: xo_meas,yo_meas (what the controller saw), f_contact (N, |F_c|,
0 when [contact] is off), clearance (m, the LED to the nearest measured link of the arm,
``physics.whole_arm.clearance``; every run, whole_arm on or off). A 3-D robot's run
adds z, zo, zv, fo_z, mo_z, bo_z, ko_z and zo_meas, each after its x/y siblings. A run with
objects 1 … n (``[[objects]]``) or a camera (``[sensor] camera``) ends with ``seen`` (object 0), then
xo_k, yo_k (zo_k), inside_k, seen_k per object k (``object_columns``); fo_* is then the total force.
(SI units, world frame; ``case`` counts sweep cases from 0, ``label`` is that case's sweep label). One row per step,
t = 0 to the duration; ``every`` keeps every N-th.
"""

from __future__ import annotations

import csv
import io
import math
import warnings
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

import numpy as np

from ..mat2 import FrozenArrays
from ..physics import planar_kernel as pk
from ..physics.robot import Robot
from ..physics.whole_arm import clearance_series, measured_links
from ..scenario.preset import Preset
from ..scenario.whole_arm import check_robot, note
from . import compiled_run, csv_kernel
from .atomic_file import atomic_output
from .factory import build_simulation
from .simulation import StepSample

BASE_COLUMNS = (
    "t",
    "x",
    "y",
    "xo",
    "yo",
    "xv",
    "yv",
    "fo_x",
    "fo_y",
    "mo_x",
    "mo_y",
    "bo_x",
    "bo_y",
    "ko_x",
    "ko_y",
    "inside",
)
EXTRA_COLUMNS = ("xo_meas", "yo_meas", "f_contact", "clearance")  # after q1..qn (docs/design.md §5)
# The 3-D run's columns: each task-space group gains its z sibling (docs/design.md §5 names them).
_Z_AFTER = {"y": "z", "yo": "zo", "yv": "zv", "fo_y": "fo_z", "mo_y": "mo_z", "bo_y": "bo_z", "ko_y": "ko_z"}
_Z_AFTER["yo_meas"] = "zo_meas"


def object_columns(dim: int, n_objects: int, sight: bool = False) -> tuple[str, ...]:
    """The columns after EXTRA_COLUMNS of a run with objects 1 … n or a camera's line of sight
    (``sight``): none with one object seen through everything."""
    if n_objects == 0 and not sight:
        return ()
    axes = ("x", "y", "z")[:dim]
    per = lambda k: (*(f"{a}o_{k}" for a in axes), f"inside_{k}", f"seen_{k}")  # noqa: E731
    return ("seen",) + tuple(c for k in range(1, n_objects + 1) for c in per(k))


def columns_for(dim: int, base: tuple[str, ...]) -> tuple[str, ...]:
    """``base`` (BASE_COLUMNS or EXTRA_COLUMNS) for a task of dimension d: as it is for d = 2; for d = 3
    every y-column followed by its z sibling."""
    if dim == 2:
        return base
    return tuple(c for name in base for c in ((name, _Z_AFTER[name]) if name in _Z_AFTER else (name,)))


@dataclass(frozen=True)
class RunResult(FrozenArrays):
    """One case's time series: ``data[:, i]`` is column ``columns[i]`` (BASE_COLUMNS + q1..qn + EXTRA_COLUMNS,
    with the z columns for a 3-D robot: ``columns_for``).

    near_singular_steps: steps on which the damped inverse was used.
    """

    label: str
    columns: tuple[str, ...]
    data: np.ndarray
    near_singular_steps: int

    def column(self, name: str) -> np.ndarray:
        return self.data[:, self.columns.index(name)]


def run_case(
    case: Preset,
    duration: float | None = None,
    robot: Robot | None = None,
    progress: Callable[[float], None] | None = None,
    observe: Callable[[int, StepSample], None] | None = None,
    compiled: bool = True,
) -> RunResult:
    """Simulate one case from t = 0 to ``duration`` (default: the preset's); DivergenceError on blow-up.
    ``observe(k, sample)`` sees every step's sample as it is made (row k; the recorder's frames).
    The steps run in one compiled loop where the case allows it (``compiled_run``: not with ``observe``,
    nor with ``compiled`` False), else one ``Simulation.step`` each: the same numbers to rounding."""
    sim = build_simulation(case, robot)
    n_steps = int(round((duration if duration is not None else case.duration) / case.dt))
    nq, d = sim.robot.nq, sim.robot.task_dim
    base, extra = columns_for(d, BASE_COLUMNS), columns_for(d, EXTRA_COLUMNS)
    n_obj = len(sim.objects)
    per_object = object_columns(d, n_obj, sim.sight is not None)
    data = np.empty((n_steps + 1, len(base) + nq + len(extra) + len(per_object)))
    g = [1 + i * d for i in range(8)]  # where each task-space group of d columns starts
    inside, q_end = g[7], len(base) + nq
    start = 0
    if compiled and observe is None and compiled_run.why_not(sim) is None:
        start = compiled_run.advance(sim, data, n_steps + 1, progress)
    for k in range(start, n_steps + 1):
        s = sim.step()
        row = data[k]
        row[0] = s.t
        row[g[0] : g[1]], row[g[1] : g[2]], row[g[2] : g[3]] = s.x_ee_world, s.x_obj_world, s.x_ideal_world
        row[g[3] : g[4]], row[g[4] : g[5]], row[g[5] : g[6]], row[g[6] : g[7]] = (
            s.f_virtual,
            s.mo_diag,
            s.bo_diag,
            s.ko_diag,
        )
        row[inside] = s.inside
        row[inside + 1 : q_end] = s.q
        row[q_end : q_end + d] = s.x_obj_seen_world
        row[q_end + d] = math.hypot(*s.f_contact)
        if per_object:
            _object_cells(row, q_end + len(extra), s, d)
        if observe is not None:
            observe(k, s)
        if progress is not None and k % 500 == 0:
            progress(k / n_steps if n_steps else 1.0)
    links = measured_links(nq, check_robot(case.robot, case.params.whole_arm))
    data[:, q_end + d + 1] = clearance_series(sim.robot, data[:, inside + 1 : q_end], data[:, g[1] : g[2]], links)
    columns = base + tuple(f"q{i + 1}" for i in range(nq)) + extra + per_object
    return RunResult(case.label, columns, data, sim.near_singular_steps)


def _object_cells(row: np.ndarray, at: int, s: StepSample, d: int) -> None:
    """``seen``, then xo_k … seen_k of each object k ≥ 1, from column ``at`` on."""
    row[at] = s.seen
    at += 1
    for obj in s.objects:
        row[at : at + d] = obj.position
        row[at + d], row[at + d + 1] = obj.inside, obj.seen
        at += d + 2


def run_cases(cases: Iterable[Preset], say: Callable[[str], None] = lambda line: None) -> list[RunResult]:
    """Every case in order, as ``vbic-demo run`` and the Python API run them; ``say`` gets the
    one-line notes (``note: ...``, ``warning: ...``) a user should read. DivergenceError on blow-up."""
    cases = list(cases)
    for line in dict.fromkeys(note(case.robot, case.params.whole_arm) for case in cases):
        if line:
            say(f"note: {line}")
    results = []
    robot = None
    with warnings.catch_warnings():  # numpy's overflow notes on the way to a DivergenceError: its line says it
        warnings.simplefilter("ignore", RuntimeWarning)
        for case in cases:
            robot = robot if robot is not None and robot.name == case.robot else Robot(case.robot)
            result = run_case(case, robot=robot)
            if result.near_singular_steps:
                say(
                    f"warning: {case.label}: near a singular posture for {result.near_singular_steps} steps "
                    "(damped inverse used)"
                )
            results.append(result)
    return results


def csv_header(results: Iterable[RunResult]) -> tuple[str, ...]:
    """The CSV's columns for these runs, in the file's order (``case``, ``label``, BASE_COLUMNS, q1..qn,
    EXTRA_COLUMNS)."""
    results = list(results)
    dim = 3 if any("z" in r.columns for r in results) else 2
    base, extra = columns_for(dim, BASE_COLUMNS), columns_for(dim, EXTRA_COLUMNS)
    n_obj = max(sum(c.startswith("seen_") for c in r.columns) for r in results)
    per_object = object_columns(dim, n_obj, any("seen" in r.columns for r in results))
    n_q = max(sum(c[0] == "q" and c[1:].isdigit() for c in r.columns) for r in results)
    return ("case", "label") + base + tuple(f"q{i + 1}" for i in range(n_q)) + extra + per_object


def csv_cells(result: RunResult, case_number: int, name: str, every: int = 1) -> list[str]:
    """Column ``name`` of one case's rows as the CSV writes it: numbers to 9 significant digits,
    ``inside`` as 0/1, ``case`` the case's number in its preset, ``label`` its sweep label, '' where
    this run has no such column."""
    n = len(range(0, len(result.data), every))
    if name == "case":
        return [str(case_number)] * n
    if name == "label":
        return [result.label] * n
    if name not in result.columns:
        return [""] * n
    values = result.column(name)[::every].tolist()
    if name == "inside" or name.startswith(("inside_", "seen")):
        return [str(int(v)) for v in values]
    return [f"{v:.9g}" for v in values]


def write_csv(
    target: Path | str | TextIO,
    results: Iterable[RunResult],
    every: int = 1,
    case_numbers: Iterable[int] | None = None,
) -> int:
    """Write the CSV contract to a path (atomically) or an open text stream; returns the number of data rows.

    ``case_numbers``: each run's number in its preset (the ``case`` column); default 0, 1, 2, ...
    """
    if not hasattr(target, "write"):
        with atomic_output(target) as f:
            return write_csv(f, results, every, case_numbers)
    results = list(results)
    numbers = range(len(results)) if case_numbers is None else list(case_numbers)
    header = csv_header(results)
    writer = csv.writer(target)
    writer.writerow(header)
    rows = 0
    for number, result in zip(numbers, results):
        if pk.available():  # the same bytes, formatted in compiled code (``csv_kernel``)
            rows += _compiled_rows(target, result, number, header, every)
            continue
        cells = [csv_cells(result, number, name, every) for name in header]
        writer.writerows(zip(*cells))
        rows += len(cells[0])
    return rows


def _compiled_rows(target: TextIO, result: RunResult, number: int, header: tuple[str, ...], every: int) -> int:
    """One case's rows through ``csv_kernel``: ``case`` and ``label`` quoted by ``csv.writer`` once."""
    line = io.StringIO()
    csv.writer(line).writerow((str(number), result.label))
    prefix = line.getvalue()[:-2]  # (without its "\r\n")
    names = header[2:]
    source = [result.columns.index(name) if name in result.columns else -1 for name in names]
    kinds = [
        csv_kernel.EMPTY if at < 0 else csv_kernel.INT if name == "inside" or name.startswith(("inside_", "seen"))
        else csv_kernel.FLOAT
        for name, at in zip(names, source)
    ]  # fmt: skip

    def python_row(k: int) -> str:
        row = io.StringIO()
        one = RunResult(result.label, result.columns, result.data[k : k + 1], result.near_singular_steps)
        csv.writer(row).writerow([csv_cells(one, number, name)[0] for name in header])
        return row.getvalue()

    return csv_kernel.write_rows(target, result.data, every, source, kinds, prefix, python_row)
