"""Ẍ* of the law ``[law] kind`` names, other than the paper's: the one place the controllers and X_v ask.

``"vbic"`` (the paper's eqs. 6-9) stays in ``task_law`` / ``task_law_nd`` on its lean path; the laws
beside it (``apf``, ``cbf``) are written in scalars for d = 2 and in numpy for any d (equal to
round-off, ``tests/test_laws.py``) for the pure Python step; their compiled form (``avoid_kernel``)
runs in the planar compiled step (``run/compiled_step.py``) and in a headless run's loop
(``run/compiled_run.py``). A 3-D tab under them takes the Python path.

A relative camera (``RelativeState``: X_r, Ẋ_r, Ẍ_r) is read as X_o = X + X_r, Ẋ_o = Ẋ + Ẋ_r and
Ẍ_o ≈ Ẍ_r (the arm's own Ẍ at this instant is what is being computed); presets refuse that
combination, the app may still choose it.
"""

from __future__ import annotations

from ..scenario.objects import ObjectState
from ..scenario.params import ControlParams
from ..scenario.sensor import RelativeState
from .apf import apf_acceleration
from .cbf import cbf_acceleration
from .task_law import TaskAcceleration

__all__ = ["LAWS", "other_law"]

LAWS = {"apf": apf_acceleration, "cbf": cbf_acceleration}


def other_law(x, xdot, x_desired, obj, params: ControlParams, f_ext=None) -> TaskAcceleration:
    """Ẍ*, F and the contact of ``params.law.kind`` ("apf" or "cbf") for the end-point state and the object."""
    if obj.__class__ is RelativeState:
        position = tuple(a + b for a, b in zip(x, obj.x_r))
        velocity = tuple(a + b for a, b in zip(xdot, obj.xdot_r))
        obj = ObjectState(position, velocity, tuple(obj.xddot_r))
    return LAWS[params.law.kind](x, xdot, x_desired, obj, params, f_ext)
