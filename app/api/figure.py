"""``figure()``: a preset's figure in the paper's layout, what ``vbic-demo figure`` draws."""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

from ..exceptions import UsageError
from .arguments import flag
from .inline import inline
from .presets import Preset, load
from .runs import Run, Runs

__all__ = ["figure"]


def figure(
    preset: str | os.PathLike | Preset | Runs | Run, *, set: Mapping[str, Any] | None = None, analytic: bool = True
):
    """The figure of a preset as a ``matplotlib.figure.Figure``: the one ``vbic-demo figure`` saves.

    One panel per ``[[panel]]`` of the preset (dX(t) in mm per case, the error e = X − X_v to the
    ideal trajectory of eq. 9, the x–y path, ...), one curve per sweep case; with ``analytic``,
    eq. 14's step response dashed where it applies (a fixed object on a principal axis, constant
    impedance): ``M dẍ + B dẋ + K dx = K_o (d − r)`` with M = M_e + M_o, B = B_e + B_o, K = K_e + K_o.

    preset: a name, a ``.toml`` path or a ``Preset`` (simulated here, every case, as the CLI does),
    or the ``Runs`` (or one ``Run``) of ``simulate`` (drawn from those runs, nothing simulated again).
    In Jupyter the figure shows inline; ``fig.savefig("f.png")`` saves it.
    """
    from ..run.figure import draw
    from ..run.figure_data import run_figure

    analytic = flag(analytic, "analytic")
    if isinstance(preset, Run):
        preset = Runs(preset.preset, (preset,), preset.file)
    if isinstance(preset, Runs):
        if set is not None:
            raise UsageError("figure: set= applies to a preset, not to runs already simulated")
        return preset.figure(analytic=analytic)
    return inline(draw(run_figure(load(preset, set).file), analytic))
