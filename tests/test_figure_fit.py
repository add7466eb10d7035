"""Every figure's panels take the width they are given (a legend never squeezes them), at the CLI's
default size and at 1280×800; no library warning; a figure draws at most ``MAX_CASES`` cases.

Positions are read from the drawn Figure (``Axes.get_position``, figure fractions) after layout."""

from __future__ import annotations

import dataclasses
import io
import subprocess
import sys
import warnings

import numpy as np
import pytest
from matplotlib.image import imread
from test_cli import vbic

from vbic_demo.run.figure import draw, render_png
from vbic_demo.run.figure_data import MAX_CASES, FigureRun, Line, PanelData, run_figure
from vbic_demo.scenario import preset
from vbic_demo.scenario.resources import preset_names, presets_dir

SIZES = (None, (1280, 800))  # the CLI's default (the layout's own shape) and a projector's PNG


def panel_boxes(run: FigureRun, size) -> tuple[list, int]:
    """The panels' boxes after layout (a twin right-hand axis shares its panel's box);
    any warning raised while drawing fails the test."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fig = draw(run, True, size)
        fig.canvas.draw()
    boxes = {tuple(np.round(ax.get_position().bounds, 6)) for ax in fig.axes if ax.get_visible()}
    return sorted(boxes)


def assert_panels_are_wide(run: FigureRun, size) -> None:
    boxes = panel_boxes(run, size)
    assert len(boxes) == len(run.panels), boxes
    for x, y, w, h in boxes:
        assert w >= 0.5, (run.preset, size, w)  # every panel at least half the image's width
        # and a tenth of its height (80 px at 800: four stacked time plots share one time axis)
        assert h >= 0.1 and 0.0 <= x and x + w <= 1.0 and 0.0 <= y and y + h <= 1.0, (run.preset, size, h)
    for i, a in enumerate(boxes):  # no two panels overlap
        for b in boxes[i + 1 :]:
            apart = a[0] + a[2] <= b[0] or b[0] + b[2] <= a[0] or a[1] + a[3] <= b[1] or b[1] + b[3] <= a[1]
            assert apart, (a, b)


@pytest.fixture(scope="module")
def shipped_figures():
    # The layout depends on the panels, the labels and the curves' ranges, not on the run's length:
    # half a second of each case keeps 13 presets' figures cheap.
    return {name: run_figure(preset.load(name, {"duration": 0.5})) for name in preset_names()}


@pytest.mark.parametrize("size", SIZES, ids=["default", "1280x800"])
def test_every_shipped_figure_has_wide_panels_and_no_warning(shipped_figures, size):
    for run in shipped_figures.values():
        assert_panels_are_wide(run, size)


def test_the_contact_figure_at_full_length_is_not_squeezed_by_its_legend():
    """Its legend entries are ~50 characters each: they used to sit on one row wider than the
    panel, and constrained layout shrank the panels to a sixth of the width."""
    run = run_figure(preset.load("contact"))
    for size in SIZES:
        assert_panels_are_wide(run, size)
        boxes = panel_boxes(run, size)
        assert min(w for _, _, w, _ in boxes) >= 0.75


def _many_cases(n: int, label_words: int) -> FigureRun:
    t = np.linspace(0.0, 1.0, 200)
    label = lambda i: f"case {i}: " + " ".join(["a long label"] * label_words)  # noqa: E731
    lines = tuple(Line(label(i), t, -50.0 * (1 - np.exp(-(i + 1) * t)), "case", i) for i in range(n))
    panels = tuple(PanelData("time", f"panel {k}", "t (s)", "dx (mm)", lines) for k in range(2))
    return FigureRun("many", "a figure with many long labels " * 3, tuple(li.label for li in lines), panels, (), b"")


@pytest.mark.parametrize("size", SIZES, ids=["default", "1280x800"])
def test_the_most_cases_with_long_labels_still_leave_wide_panels(size):
    assert_panels_are_wide(_many_cases(MAX_CASES, 6), size)


def test_a_png_at_a_given_size_has_that_size():
    png = render_png(_many_cases(3, 1), size=(1280, 800))
    assert imread(io.BytesIO(png)).shape[:2] == (800, 1280)


def _sweep_preset(tmp_path, n: int):
    text = (presets_dir() / "fig9.toml").read_text()
    text = text[: text.index("[[sweep]]")].replace("duration = 3.0", "duration = 0.05")
    text += "".join(f'\n[[sweep]]\nlabel = "K_o = {i} N/m"\n"virtual.K" = [{i}.0, {i}.0]\n' for i in range(n))
    (tmp_path / f"sweep{n}.toml").write_text(text)
    return f"sweep{n}.toml"


def _figure(tmp_path, *args):
    """The figure command in a process of its own: a library's warning reaches its stderr."""
    return subprocess.run(
        [sys.executable, "-m", "vbic_demo", "figure", *args], cwd=tmp_path, capture_output=True, text=True, timeout=300
    )


@pytest.mark.parametrize("n", [100, 10_000])
def test_figure_refuses_more_cases_than_it_draws_in_one_line(tmp_path, n):
    """10,000 cases: a legal preset file (~0.5 MB), as the hostile client sent; refused before any
    case is read or run (it used to run past 120 s and 883 MB). The CLI in this process (``cli.main``)."""
    name = _sweep_preset(tmp_path, n)
    done = vbic(tmp_path, "figure", name, "--out", "F.png")
    assert done.returncode == 2
    assert done.stderr.splitlines() == [
        f"vbic-demo: error: {name}: sweep: {n} cases; a figure draws at most {MAX_CASES} "
        "(vbic-demo run writes every case's CSV)"
    ]
    assert sorted(p.name for p in tmp_path.iterdir()) == [name]


def test_the_apps_figure_pool_refuses_too_many_cases_in_one_line_and_keeps_serving():
    """The app's Reproduce (and *with my settings*, one case more) runs in the pool process: the
    refusal crosses back as the same one-line PresetError (not a pickling failure that breaks the
    pool), and the next figure still runs."""
    from vbic_demo.exceptions import PresetError
    from vbic_demo.web.live.figure_pool import POOL

    fig4 = preset.load("fig4", {"duration": 0.05})
    many = dataclasses.replace(fig4, cases=fig4.cases * 4)  # 12 cases
    _, future = POOL.submit(many)
    err = future.exception(timeout=120.0)
    assert isinstance(err, PresetError) and err.key == "sweep"
    assert str(err) == (
        f"fig4.toml: sweep: 12 cases; a figure draws at most {MAX_CASES} (vbic-demo run writes every case's CSV)"
    )
    _, fine = POOL.submit(fig4)
    assert len(fine.result(timeout=120.0).labels) == 3


def test_figure_with_the_most_cases_prints_no_warning(tmp_path):
    name = _sweep_preset(tmp_path, MAX_CASES)
    done = _figure(tmp_path, name, "--out", "F.png", "--size", "1280x800")
    assert done.returncode == 0, done.stderr
    assert done.stderr == ""
    assert imread(tmp_path / "F.png").shape[:2] == (800, 1280)
