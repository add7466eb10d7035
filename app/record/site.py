"""``vbic-demo site``: a static course site, one page per preset, that opens with no server.

``build_site(out, names)`` writes into the folder ``out``:

    index.html              every preset: title, one-line story, thumbnail, link
    NAME.html               its page (``site_html.page_html``)
    NAME-replay.html        the opening case recorded (``recorder``), viser's player with it inside
    NAME.png, NAME-thumb.png    the reproduced figure (``vbic-demo figure``'s PNG) and a small copy
    NAME.csv                every case, the columns of ``vbic-demo run``, thinned to ≥ 100 rows per s

Each preset is simulated once: the opening case through the recorder's capture (its run is the
figure's and the CSV's too), the other cases by ``run.runner.run_case``. Pages are built in ``jobs``
worker processes (default 2, the machine's cores), one preset each, and a progress line is printed
as each page is done.
"""

from __future__ import annotations

import concurrent.futures
import multiprocessing
import os
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..exceptions import OutputError
from ..physics.robot import Robot
from ..run.analysis import readout, static_displacement
from ..run.figure import draw, render_png
from ..run.figure_data import figure_from_runs
from ..run.runner import run_case, write_csv
from ..scenario import preset as preset_io
from ..scenario.preset import Preset, PresetFile
from ..scenario.resources import preset_names
from ..web.viser_ext.player_page import player_html
from .capture import capture
from .recorder import draw_capture
from .site_html import CaseReadout, PageText, index_html, page_html, parameter_rows

__all__ = ["BuiltPage", "build_page", "build_site", "case_readout", "csv_every", "site_folder"]

CSV_ROWS_PER_SECOND = 100.0  # the site's CSV keeps at least this many rows per simulated second
THUMB_DPI = 40  # the index's thumbnails: the figure at 40 dpi (~260 px wide)


@dataclass(frozen=True)
class BuiltPage:
    """One preset's page written: its text, the bytes of each of its files, and the seconds it took."""

    text: PageText
    sizes: dict[str, int]
    seconds: float


def csv_every(dt: float) -> int:
    """Every k-th control step, k = ⌊1 / (100 Hz · dt)⌋ ≥ 1: at least 100 rows per simulated second."""
    return max(1, int(1.0 / (CSV_ROWS_PER_SECOND * dt) + 1e-9))


def case_readout(case: Preset) -> CaseReadout:
    """Eq. 14 of ``case`` as the Python API's ``analysis`` reads it: a fixed object (``step``) gives the
    static balance, and an adaptive impedance is read at that equilibrium's depth |dX_o| (0 for a moving
    object: eqs. 21-23 then give ζ and ω_n exactly)."""
    params = case.params
    static, depth = None, 0.0
    if case.obj.motion == "step":
        relative = np.asarray(case.obj.position, dtype=float) - params.endpoint.x_desired_offset
        static = static_displacement(params, relative)
        distance = float(np.linalg.norm(relative - static))
        depth = max(params.virtual.r - distance, 0.0) if distance > 0.0 else 0.0
    note = ""
    if params.virtual.kinematics == "exact":
        note = "Eq. 8 exact (a's derivatives kept): eq. 14 assumes a constant, so these are the constant-a values."
    elif params.virtual.injection == "literal":
        note = "Eq. 10 literal (τ_o = Jᵀ F_o): eq. 9, and so eq. 14, hold only approximately."
    return CaseReadout(case.label, readout(params, case.dt, depth), static, note)


def build_page(name: str, out: Path) -> BuiltPage:
    """Simulate preset ``name``, write its five files into ``out``; a DivergenceError propagates."""
    start = time.perf_counter()
    presets = preset_io.load(name)
    opening = presets.opening.case_index
    with warnings.catch_warnings():  # (numpy's overflow notes on the way to a DivergenceError)
        warnings.simplefilter("ignore", RuntimeWarning)
        frames = capture(presets, opening)
        runs, robot = [], frames.robot
        for i, case in enumerate(presets.cases):
            robot = robot if robot.name == case.robot else Robot(case.robot)
            runs.append(frames.run if i == opening else run_case(case, robot=robot))
        replay = player_html(draw_capture(frames), f"{presets.base.title}: {frames.case.label}")
    figure = figure_from_runs(presets, runs)
    every = csv_every(presets.base.dt)
    with warnings.catch_warnings():  # (matplotlib's note when a tall layout leaves constrained_layout)
        warnings.simplefilter("ignore", UserWarning)
        files = {
            f"{name}-replay.html": replay.encode(),
            f"{name}.png": render_png(figure),
            f"{name}-thumb.png": _thumbnail(figure),
        }
    text = _text(presets, name, every)
    files[f"{name}.html"] = page_html(text).encode()
    for file_name, data in files.items():
        (out / file_name).write_bytes(data)
    write_csv(out / f"{name}.csv", runs, every)
    files[f"{name}.csv"] = b""
    sizes = {f: (out / f).stat().st_size for f in files}
    return BuiltPage(text, sizes, time.perf_counter() - start)


def _thumbnail(figure) -> bytes:
    import io

    fig = draw(figure)
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=THUMB_DPI)
    return buffer.getvalue()


def _text(presets: PresetFile, name: str, every: int) -> PageText:
    base = presets.base
    return PageText(
        name,
        base.title,
        " ".join(base.description.split()),
        presets.opening.try_this,
        presets.cases[presets.opening.case_index].label,
        every,
        base.dt,
        parameter_rows(presets.cases),
        tuple(case_readout(c) for c in presets.cases),
    )


def site_folder(out: Path | str) -> Path:
    """``out``, made if missing; OutputError when it is a file or cannot be written."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise OutputError(str(out)[:60], "is a file, not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise OutputError(str(out)[:60], f"cannot be made ({err.strerror})") from None
    if not os.access(out, os.W_OK):
        raise OutputError(str(out)[:60], "cannot be written (permission denied)")
    return out


def build_site(
    out: Path | str,
    names: Sequence[str] = (),
    jobs: int = 2,
    say: Callable[[str], None] = print,
) -> list[BuiltPage]:
    """Build the site of ``names`` (default: every preset, in ``vbic-demo presets``' order) into ``out``
    (made if missing), ``jobs`` pages at a time; ``say`` gets one line per page as it is done."""
    names = list(dict.fromkeys(names)) or preset_names()
    for name in names:  # every name checked before anything runs (a PresetError names the bad one)
        preset_io.load(name)
    out = site_folder(out)
    start = time.perf_counter()
    built: dict[str, BuiltPage] = {}
    context = multiprocessing.get_context("spawn")  # (a clean interpreter: no threads forked)
    with concurrent.futures.ProcessPoolExecutor(max_workers=max(1, jobs), mp_context=context) as pool:
        futures = {pool.submit(build_page, name, out): name for name in names}
        try:
            for future in concurrent.futures.as_completed(futures):
                page = future.result()
                built[futures[future]] = page
                size = sum(page.sizes.values()) / 1e6
                say(
                    f"[{len(built)}/{len(names)}] {page.text.name}.html: {len(page.text.parameters)} case(s), "
                    f"{size:.2f} MB, {page.seconds:.1f} s (at {time.perf_counter() - start:.0f} s)"
                )
        except BaseException:
            for future in futures:
                future.cancel()
            raise
    pages = [built[name] for name in names]
    (out / "index.html").write_text(index_html([p.text for p in pages]), encoding="utf-8")
    return pages
