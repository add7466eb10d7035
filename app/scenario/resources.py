"""Where the robot models and presets live, installed or in a checkout.

``pip install .`` puts ``robots/`` and ``presets/`` inside the package as
``vbic_demo/robots`` and ``vbic_demo/presets``; an editable install or a plain checkout
keeps them beside ``app/``.
"""

from __future__ import annotations

import re
from functools import cache
from pathlib import Path

import numpy as np

from ..exceptions import RobotError
from . import robot_file


def _data_dir(name: str) -> Path:
    here = Path(__file__).resolve().parent.parent  # the package root (app/, installed as vbic_demo/)
    for candidate in (here / name, here.parent / name):
        if candidate.is_dir():
            return candidate
    raise RobotError(f"data folder '{name}/' not found beside {here}")


def robots_dir() -> Path:
    return _data_dir("robots")


def presets_dir() -> Path:
    return _data_dir("presets")


def robot_names() -> list[str]:
    """Every ``robots/<name>.toml`` (its URDF beside it, or in a package: ``robot_file``)."""
    return sorted(p.stem for p in robots_dir().glob("*.toml"))


def preset_names() -> list[str]:
    """Preset names, the paper's figures first in figure order (fig4, fig5, fig5_exact, ..., fig10), then the rest."""
    return sorted((p.stem for p in presets_dir().glob("*.toml")), key=_natural)


def _natural(name: str) -> tuple:
    parts = tuple(int(part) if part.isdigit() else part for part in re.split(r"(\d+)", name))
    return (not name.startswith("fig"), parts)


def robot(name: str) -> robot_file.RobotFile:
    """The one entry per robot: ``robots/<name>.urdf`` and ``.toml`` read and validated once (no Pinocchio)."""
    return _robot(robots_dir(), name)


@cache
def _robot(folder: Path, name: str) -> robot_file.RobotFile:
    return robot_file.read(folder, name)


def task_dim(name: str) -> int:
    """d, the robot's end-point task dimension: 2 (planar) or 3 (in space), from ``robots/<name>.toml``."""
    return robot(name).task_dim


def default_posture(name: str) -> np.ndarray:
    """The paper's initial posture θ(0) for a robot, from ``robots/<name>.toml``, rad."""
    return robot(name).q0
