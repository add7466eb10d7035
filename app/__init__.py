"""vbic-demo: an interactive demo of vision-based impedance control, and a library for notebooks.

Tsuji, Akamatsu, Hatagi, Kaneko, "Vision-Based Impedance Control for Robot Manipulators".
Equation numbers in docstrings refer to that paper; docs/design.md restates the law as
implemented, with the paper's equation numbers.

    import vbic_demo as vb
    runs = vb.simulate("fig9")            # one Run per sweep case, the CSV's columns as arrays
    runs[0].label, runs[0]["fo_y"]
    vb.analysis("fig9").zeta              # eq. 14: zeta per axis
    vb.figure("fig9")                     # the paper's figure (matplotlib)

The names below load what they need on first use: ``import vbic_demo`` itself reads no numpy,
Pinocchio, numba or viser (docs/api.md is the reference).
"""

import importlib

from .exceptions import (
    CaseError,
    ColumnError,
    DivergenceError,
    OutputError,
    ParameterError,
    PresetError,
    RobotError,
    SingularInertiaError,
    UsageError,
    VbicError,
)

__version__ = "0.1.0"

# name -> the module of app/api/ that defines it (imported on first use)
_LAZY = {
    "presets": "presets",
    "load": "presets",
    "Preset": "presets",
    "simulate": "runs",
    "Run": "runs",
    "Runs": "runs",
    "figure": "figure",
    "analysis": "analysis",
    "Analysis": "analysis",
    "serve": "serve",
    "Server": "serve",
}

__all__ = [
    "presets",
    "load",
    "simulate",
    "figure",
    "analysis",
    "serve",
    "Preset",
    "Run",
    "Runs",
    "Analysis",
    "Server",
    "VbicError",
    "PresetError",
    "CaseError",
    "ColumnError",
    "ParameterError",
    "RobotError",
    "DivergenceError",
    "SingularInertiaError",
    "UsageError",
    "OutputError",
]


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'vbic_demo' has no attribute '{name}'")
    value = getattr(importlib.import_module(f".api.{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
