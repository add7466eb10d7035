"""``simulate()``: a preset's sweep cases run headless, as ``vbic-demo run`` runs them, as ``Runs``.

Each ``Run`` is one case's time series, one row per control step (t = 0, dt, ..., the duration),
with the CSV's columns in the CSV's order (docs/design.md "Headless runs"): ``case, label, t, x, y,
xo, yo, xv, yv, fo_x, fo_y, mo_x, ..., inside, q1..qn, ...`` in SI units, world frame. The numbers
are the CSV's: each value as the file writes it (9 significant digits), so a notebook and a reader
of the CSV see the same numbers, and ``to_csv`` writes that file byte for byte.
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import math
import numbers
import os
import warnings
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..exceptions import CaseError, ColumnError, UsageError
from .presets import Preset, load

if TYPE_CHECKING:
    from ..run.runner import RunResult
    from ..scenario.preset import PresetFile

__all__ = ["Run", "Runs", "simulate"]


def simulate(
    preset: str | os.PathLike | Preset,
    *,
    set: Mapping[str, Any] | None = None,
    duration: float | None = None,
    case: str | int | None = None,
) -> Runs:
    """Simulate a preset's sweep cases from t = 0, as ``vbic-demo run`` does; one ``Run`` per case, in order.

    The arm (eq. 1) under the impedance controller (eq. 10), whose closed loop is eq. 9,
    ``M_e dẌ + B_e dẊ + K_e dX = F_ext + F_o``, with the virtual impedance's force (eq. 8)
    ``F_o = M_o dẌ_o + B_o dẊ_o + K_o dX_o`` while the object is inside the sphere of radius r.

    preset: a name from ``presets()``, a ``.toml`` path or a ``Preset``; ``set``: overrides as in
    ``load``; ``duration``: simulated seconds per case (default: the preset's); ``case``: only
    that case, by its label or its number (0-based). Errors: ``PresetError`` (a key, the duration),
    ``CaseError`` (no such case), ``DivergenceError`` (the run left every physical range).
    Notes and warnings the CLI prints (a singular posture met, a narrow null space) come as
    Python warnings.
    """
    from ..run import runner
    from ..scenario import preset as preset_io
    from ..scenario.cases import case_index

    chosen = load(preset, set)
    file = chosen.file
    if duration is not None:
        if isinstance(duration, bool) or not isinstance(duration, numbers.Real):
            raise UsageError(f"duration: expected a number of seconds, got a {type(duration).__name__}")
        try:
            seconds = float(duration)
        except OverflowError:
            seconds = math.inf  # (an int past float's range: the preset's own check names the duration)
        file = preset_io.load(chosen.source, {**chosen.set, "duration": seconds})
    indices = list(range(len(file.cases))) if case is None else [case_index(file, case)]
    results = runner.run_cases([file.cases[i] for i in indices], lambda line: warnings.warn(line, stacklevel=4))
    header = runner.csv_header(results)
    runs = tuple(
        Run(chosen, i, r.label, float(file.cases[i].duration), header, r, file) for i, r in zip(indices, results)
    )
    return Runs(chosen, runs, file)


@dataclass(frozen=True, eq=False)
class Run:
    """One sweep case's run: ``run["fo_x"]`` (or ``run.fo_x``) is a column as a numpy array.

    label: the case's label; case: its number in the preset (the CSV's ``case``); preset: the
    ``Preset`` it came from; duration: simulated seconds; columns: the CSV's, in its order (a list).
    Each column comes as a new array (yours to change; the run keeps its own).
    Units: m (x, y, xo, yo, xv, yv: end-point X, object X_o, ideal X_v of eq. 9 alone), N (fo_*:
    F_o), kg, N s/m, N/m (mo_*, bo_*, ko_*: the diagonal of M_o, B_o, K_o in force, 0 outside),
    rad (q1..qn), s (t); ``inside`` is 0/1.
    """

    preset: Preset
    case: int
    label: str
    duration: float
    header: tuple[str, ...] = field(repr=False)  # the CSV writer's header (``columns`` lists it)
    result: RunResult = field(repr=False)
    file: PresetFile = field(repr=False)  # the preset file as run (with the duration asked for)
    _cache: dict = field(default_factory=dict, repr=False)

    @property
    def columns(self) -> list[str]:
        """The CSV's columns, in its order: ``case``, ``label``, ``t``, ``x``, ... (``vbic-demo run``'s header)."""
        return list(self.header)

    def __getitem__(self, name: str) -> np.ndarray:
        """Column ``name`` as the CSV holds it: floats; ``case`` ints; text columns (``label``) strings."""
        if not isinstance(name, str) or name not in self.header:
            from .arguments import shown

            asked = f"{name!r:.60}" if isinstance(name, str) else shown(name)
            raise ColumnError(f"run {self.label!r} has no column {asked} (columns: {', '.join(self.header)})")
        if name not in self._cache:
            from ..run.runner import csv_cells

            cells = csv_cells(self.result, self.case, name)
            if name == "case":
                values = np.full(len(cells), self.case)
            elif name in self.result.columns:
                values = np.array(cells, dtype=float)
            else:
                values = np.array(cells, dtype=str)
            self._cache[name] = values
        return self._cache[name].copy()

    def __getattr__(self, name: str) -> np.ndarray:
        if name.startswith("_") or name not in self.__dict__.get("header", ()):
            raise AttributeError(f"'Run' object has no attribute {name!r}")
        return self[name]

    def __dir__(self) -> list[str]:
        return sorted(set(super().__dir__()) | {c for c in self.header if c.isidentifier()})

    def __len__(self) -> int:
        """Rows: one per control step, t = 0 to the duration."""
        return len(self.result.data)

    def __repr__(self) -> str:
        return f"Run({self.preset.name!r}, case {self.case}: {self.label!r}, {len(self)} rows x {len(self.header)})"

    def to_csv(self, path: str | os.PathLike) -> int:
        """Write this case's CSV: the file ``vbic-demo run PRESET --case N`` writes (same header, same
        bytes), replaced whole. Returns the number of data rows; ``OutputError`` if it cannot be written."""
        from ..run.runner import write_csv

        return write_csv(_path(path), [self.result], case_numbers=[self.case])

    def to_pandas(self):
        """A ``pandas.DataFrame`` of the columns (pandas is optional: ``pip install pandas``)."""
        pandas = _pandas()
        return pandas.DataFrame({name: self[name] for name in self.header})

    def show(self, seconds: float | None = None, fps: float = 30.0):
        """The run's 3-D scene as the app draws it (arm, sphere orange while inside, LED, F_o, trails),
        a self-contained player: shown inline in Jupyter, ``.html()`` the page (no server, no network).

        seconds: how much of the run to replay, from t = 0 (default: all of it, at most its duration);
        fps: frames per simulated second. The case is recorded as ``vbic-demo record`` records it
        (the same preset file, overrides and duration as this run); the ``Replay`` returned has
        ``html()`` (the page), ``viser_bytes()`` (the recording), ``seconds`` and ``frames``.
        """
        from .arguments import positive_seconds

        seconds = self.duration if seconds is None else positive_seconds(seconds, "seconds", hi=self.duration)
        fps = positive_seconds(fps, "fps", "frames per second")  # (its upper bound: the recorder's)
        from ..record import record  # (viser: loaded only for a replay)
        from ..record.capture import frame_period

        dt = self.file.cases[self.case].dt
        if round(seconds / dt) < round(frame_period(fps, dt) / dt):  # a replay plays from one frame to the next
            raise UsageError(f"seconds: {seconds:g} s is less than two frames at fps = {fps:g}")
        from .replay import Replay

        with _quiet_viser():
            return Replay.of(record(self.file, self.case, seconds=seconds, fps=fps))


@dataclass(frozen=True, eq=False)
class Runs(Sequence):
    """The runs of one ``simulate`` call, in case order: ``runs[0]``, ``runs["K_o = 50 N/m"]``, ``len(runs)``.

    ``runs[i]`` is the i-th run here (``runs[i].case`` its number in the preset); ``preset``: the
    ``Preset``; ``labels``: each run's label.
    """

    preset: Preset
    runs: tuple[Run, ...]
    file: PresetFile = field(repr=False)  # as run (with the duration asked for)

    def __getitem__(self, key):
        if isinstance(key, slice):
            return Runs(self.preset, self.runs[key], self.file)
        if isinstance(key, str):
            for run in self.runs:
                if run.label == key:
                    return run
            have = ", ".join(f"'{label}'" for label in self.labels)
            raise CaseError(self.file.source, f"'{key[:60]}' is not a label of these runs (have: {have})")
        try:
            return self.runs[key]
        except IndexError:
            raise CaseError(self.file.source, f"run {key} is out of range ({len(self.runs)} run(s))") from None
        except TypeError:
            raise UsageError(f"runs[...]: expected a number, a label or a slice, got {type(key).__name__}") from None

    def __len__(self) -> int:
        return len(self.runs)

    def __iter__(self) -> Iterator[Run]:
        return iter(self.runs)

    @property
    def labels(self) -> list[str]:
        """Each run's label, in order."""
        return [run.label for run in self.runs]

    @property
    def columns(self) -> list[str]:
        """The CSV's columns (every run's), in its order."""
        return self.runs[0].columns if self.runs else []

    def __repr__(self) -> str:
        return f"Runs({self.preset.name!r}: {', '.join(repr(label) for label in self.labels)})"

    def to_csv(self, path: str | os.PathLike) -> int:
        """Write every run to one CSV: the file ``vbic-demo run PRESET`` writes for the same preset, set
        and duration, byte for byte (one case: as with ``--case``). Returns the number of data rows."""
        from ..run.runner import write_csv

        return write_csv(_path(path), [r.result for r in self.runs], case_numbers=[r.case for r in self.runs])

    def to_pandas(self):
        """One ``pandas.DataFrame`` of every run's rows, in order (``case`` and ``label`` tell them apart)."""
        pandas = _pandas()
        return pandas.concat([run.to_pandas() for run in self.runs], ignore_index=True)

    def figure(self, analytic: bool = True):
        """The preset's figure drawn from these runs, nothing simulated again (``vb.figure(runs)``)."""
        from ..run.figure import draw
        from ..run.figure_data import figure_from_runs
        from .arguments import flag
        from .inline import inline

        analytic = flag(analytic, "analytic")
        if not self.runs:
            raise UsageError("figure: no runs to draw")
        file = dataclasses.replace(self.file, cases=tuple(self.file.cases[r.case] for r in self.runs))
        return inline(draw(figure_from_runs(file, [r.result for r in self.runs]), analytic))


@contextlib.contextmanager
def _quiet_viser():
    """The recorder's viser server prints its banner and "Server stopped" through rich, which in
    Jupyter displays them as cell outputs: while recording, rich's console writes to nowhere."""
    import rich

    console = rich.get_console()
    file, jupyter = console.file, console.is_jupyter
    console.file, console.is_jupyter = io.StringIO(), False
    try:
        yield
    finally:
        console.file, console.is_jupyter = file, jupyter


def _path(path: object) -> str:
    from .arguments import output_path

    return output_path(path, "to_csv")


def _pandas():
    try:
        import pandas
    except ImportError:
        raise UsageError("to_pandas needs pandas: pip install pandas") from None
    return pandas
