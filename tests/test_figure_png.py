"""The exported PNG is shaped like the paper's figure: no empty band around the plot.

An x–y path with equal scales (Fig. 5: dx over ~200 mm, dy over ~150 mm) used to leave a fifth of
the image blank between the title and the axes; a figure on a slide should be the plot, its title and legend.
"""

from __future__ import annotations

import io

import numpy as np
from matplotlib.image import imread

from vbic_demo.run.figure import DPI, render_png
from vbic_demo.run.figure_data import FigureRun, Line, PanelData


def _longest_blank_band(png: bytes) -> float:
    """The tallest run of all-white pixel rows, in inches of the printed figure."""
    image = imread(io.BytesIO(png))[..., :3]
    ink = (image < 0.95).any(axis=2).any(axis=1)
    longest = run = 0
    for row_has_ink in ink:
        run = 0 if row_has_ink else run + 1
        longest = max(longest, run)
    return longest / DPI


def _path_figure(width_mm: float, height_mm: float) -> FigureRun:
    s = np.linspace(0.0, 1.0, 50)
    lines = tuple(
        Line(f"phi = {phi} deg", width_mm * (s - 0.5), 0.5 * height_mm * np.sin(np.pi * s) * sign, "case", i)
        for i, (phi, sign) in enumerate(((-90, 1), (90, -1)))
    )
    panel = PanelData("path", "x-y path of the end-point", "dx (mm)", "dy (mm)", lines, xy=True)
    return FigureRun("fig5", "Fig. 5: rotated virtual impedance", ("a", "b"), (panel,), (), b"")


def test_an_equal_scale_path_fills_the_image():
    # wider than tall, very wide, taller than wide: the image takes the path's shape, and the
    # legend sits under the x label whatever the axes' height (it used to float 20 % below them)
    for width, height in ((200.0, 150.0), (300.0, 80.0), (100.0, 160.0), (240.0, 440.0)):
        band = _longest_blank_band(render_png(_path_figure(width, height)))
        assert band < 0.35, (width, height, band)  # inches; the old Fig. 5 had 0.73 in above its axes
