"""One case simulated headless, kept as the frames a recording draws (simulated time, decimated).

``capture`` runs the case once (``run.runner.run_case``: the CSV's every step) and keeps, through its
``observe`` hook, the step samples at the frame times t_f = f · Δ, Δ = k dt with k = round(1 / (F dt))
(F the frames per simulated second). A recording of S s then holds ⌊S / Δ⌋ + 1 frames and plays
them Δ apart, so it plays in simulated time. The trails are those of the app (the last
``TRAIL_SECONDS`` at ``TRAIL_HZ`` samples, redrawn at ``TRAIL_REDRAW_HZ``), read from the run's rows.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..exceptions import ParameterError
from ..physics.robot import Robot
from ..run.figure_data import PanelData, figure_from_runs
from ..run.runner import RunResult, run_case
from ..run.simulation import StepSample
from ..scenario.preset import Preset, PresetFile

TRAIL_SECONDS = 3.0  # s of trail behind the end-point and the LED (the app's)
TRAIL_HZ = 25.0  # trail samples per simulated second (the app's history rate)
TRAIL_REDRAW_HZ = 10.0  # trail redraws per simulated second (the app's, at most)
MAX_SECONDS = 600.0  # s: the longest recording
MAX_FPS = 120.0


@dataclass(frozen=True)
class Capture:
    """A case's frames: ``samples[f]`` is the step sample at ``times[f]`` (s), ``rows[f]`` its row in
    ``run``; ``period`` (s) the simulated time between frames; ``panel`` the preset's first figure panel
    for this case alone (``run.figure_data``), ``colour`` the case's colour in the full figure."""

    presets: PresetFile
    case_index: int
    robot: Robot
    run: RunResult
    rows: np.ndarray
    samples: tuple[StepSample, ...]
    period: float
    panel: PanelData
    colour_index: int

    @property
    def case(self) -> Preset:
        return self.presets.cases[self.case_index]

    @property
    def times(self) -> np.ndarray:
        return self.run.column("t")[self.rows]

    @property
    def dim(self) -> int:
        return self.robot.task_dim

    def x_desired(self) -> tuple[float, ...]:
        """X_d = X(0) + the preset's offset, m."""
        x0 = self.robot.tip_position(self.case.q0)
        return tuple(float(x) + float(o) for x, o in zip(x0, self.case.params.endpoint.x_desired_offset))

    def trail_rows(self, frame: int) -> np.ndarray | None:
        """The run's rows of the trails shown at ``frame``, or None where the last frame's still show."""
        dt = self.case.dt
        redraw = max(1, round(1.0 / (TRAIL_REDRAW_HZ * self.period)))
        if frame % redraw and frame != len(self.rows) - 1:
            return None
        every = max(1, round(1.0 / (TRAIL_HZ * dt)))
        end = int(self.rows[frame])
        start = max(0, end - round(TRAIL_SECONDS / dt))
        return np.arange(start - start % every, end + 1, every)[-round(TRAIL_SECONDS * TRAIL_HZ) - 1 :]


def frame_period(fps: float, dt: float) -> float:
    """Δ = k dt, k = round(1 / (F dt)) ≥ 1: the frames fall on control steps."""
    return max(1, round(1.0 / (fps * dt))) * dt


def check_timing(seconds: float | None, fps: float) -> None:
    """ParameterError naming ``seconds`` or ``fps`` when not a finite number in range."""
    number = lambda v: isinstance(v, int | float) and not isinstance(v, bool)  # noqa: E731
    if seconds is not None and not (number(seconds) and 0.0 < seconds <= MAX_SECONDS):
        raise ParameterError("seconds", f"expected a number of seconds in (0, {MAX_SECONDS:g}], got {seconds!r}")
    if not (number(fps) and 0.0 < fps <= MAX_FPS and math.isfinite(fps)):
        raise ParameterError("fps", f"expected frames per second in (0, {MAX_FPS:g}], got {fps!r}")


def capture(presets: PresetFile, case_index: int, seconds: float | None = None, fps: float = 30.0) -> Capture:
    """Simulate case ``case_index`` for ``seconds`` (default: its duration) and keep its frames."""
    check_timing(seconds, fps)
    case = presets.cases[case_index]
    duration = case.duration if seconds is None else float(seconds)
    period = frame_period(fps, case.dt)
    step = round(period / case.dt)
    n_steps = int(round(duration / case.dt))
    wanted = set(range(0, n_steps + 1, step))
    kept: dict[int, StepSample] = {}
    robot = Robot(case.robot)
    run = run_case(case, duration, robot=robot, observe=lambda k, s: kept.__setitem__(k, s) if k in wanted else None)
    rows = np.array(sorted(kept))
    single = replace(presets, cases=(case,))
    labelled = replace(run, label="end-point") if len(presets.cases) == 1 and case.label == case.title else run
    panel = figure_from_runs(single, [labelled]).panels[0]
    return Capture(presets, case_index, robot, run, rows, tuple(kept[k] for k in rows), period, panel, case_index)
