"""Headless runs of a preset's cases, and the CSV of DESIGN §5.

Columns: case,t,x,y,xo,yo,xv,yv,fo_x,fo_y,mo_x,mo_y,bo_x,bo_y,ko_x,ko_y,inside,q1..qn,
then the extensions of DESIGN §6: xo_meas,yo_meas (what the controller saw), f_contact (N, |F_c|,
0 when [contact] is off), clearance (m, the LED to the nearest measured link of the arm,
``physics.whole_arm.clearance``; every run, whole_arm on or off)
(SI units, world frame; ``case`` counts sweep cases from 0). One row per step,
t = 0 to the duration; ``every`` keeps every N-th.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

import numpy as np

from ..mat2 import FrozenArrays
from ..physics.robot import Robot
from ..physics.whole_arm import clearance_series, measured_links
from ..scenario.preset import Preset
from ..scenario.whole_arm import check_robot
from .atomic_file import atomic_output
from .factory import build_simulation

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
EXTRA_COLUMNS = ("xo_meas", "yo_meas", "f_contact", "clearance")  # after q1..qn (DESIGN §6 extensions)


@dataclass(frozen=True)
class RunResult(FrozenArrays):
    """One case's time series: ``data[:, i]`` is column ``columns[i]`` (BASE_COLUMNS + q1..qn + EXTRA_COLUMNS).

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
) -> RunResult:
    """Simulate one case from t = 0 to ``duration`` (default: the preset's); DivergenceError on blow-up."""
    sim = build_simulation(case, robot)
    n_steps = int(round((duration if duration is not None else case.duration) / case.dt))
    nq = sim.robot.nq
    data = np.empty((n_steps + 1, len(BASE_COLUMNS) + nq + len(EXTRA_COLUMNS)))
    q_end = len(BASE_COLUMNS) + nq
    for k in range(n_steps + 1):
        s = sim.step()
        row = data[k]
        row[0] = s.t
        row[1:3], row[3:5], row[5:7], row[7:9] = s.x_ee_world, s.x_obj_world, s.x_ideal_world, s.f_virtual
        row[9:11], row[11:13], row[13:15] = s.mo_diag, s.bo_diag, s.ko_diag
        row[15] = s.inside
        row[16:q_end] = s.q
        row[q_end : q_end + 2] = s.x_obj_seen_world
        row[q_end + 2] = math.hypot(*s.f_contact)
        if progress is not None and k % 500 == 0:
            progress(k / n_steps if n_steps else 1.0)
    links = measured_links(nq, check_robot(case.robot, case.params.whole_arm))
    data[:, q_end + 3] = clearance_series(sim.robot, data[:, 16:q_end], data[:, 3:5], links)
    columns = BASE_COLUMNS + tuple(f"q{i + 1}" for i in range(nq)) + EXTRA_COLUMNS
    return RunResult(case.label, columns, data, sim.near_singular_steps)


def write_csv(target: Path | str | TextIO, results: Iterable[RunResult], every: int = 1) -> int:
    """Write the CSV contract to a path (atomically) or an open text stream; returns the number of data rows."""
    if not hasattr(target, "write"):
        with atomic_output(target) as f:
            return write_csv(f, results, every)
    results = list(results)
    n_q = max(len(r.columns) for r in results) - len(BASE_COLUMNS) - len(EXTRA_COLUMNS)
    writer = csv.writer(target)
    writer.writerow(("case",) + BASE_COLUMNS + tuple(f"q{i + 1}" for i in range(n_q)) + EXTRA_COLUMNS)
    inside_col = len(BASE_COLUMNS) - 1
    rows = 0
    for case_index, result in enumerate(results):
        for row in result.data[::every]:
            values = [f"{v:.9g}" for v in row]
            values[inside_col] = str(int(row[inside_col]))
            writer.writerow([case_index, *values])
            rows += 1
    return rows
