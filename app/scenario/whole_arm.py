"""Whole-arm non-contact impedance (the paper's ref. [15]): the ``[whole_arm]`` parameters.

Virtual spheres of radius r on chosen points of the arm; each point k feels the
object exactly as the end-point does in eqs. 6-8 (B, K; no M):

    X_r,k = X_o − P_k,  a_k = X_r,k / |X_r,k|,  dX_o,k = X_r,k − r a_k
    F_k   = B (Ẋ_o − Ṗ_k) + K dX_o,k      if |X_r,k| < r, else 0

and τ_k = J_kᵀ F_k (``physics.whole_arm``). A point is named by the robot's
URDF: ``"joint3"`` (that joint's origin) or ``"link2:0.5"`` (half-way along
link 2, from its joint to the next joint, or to the tip for the last link).
Both normalize to ``ArmPoint(link, fraction)``; ``joint3`` = link 3 at 0.

This module reads the URDF's joint and link names with the standard library
(no Pinocchio), so a preset is validated on load.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cache
from typing import NamedTuple

import numpy as np

from ..exceptions import ParameterError
from ..mat2 import FrozenArrays, Mat2, flat
from . import keys, resources

PRIORITIES = ("nullspace", "sum")
TASK_DIM = 2  # the end-point task is planar (l = 2)


class ArmPoint(NamedTuple):
    """A point of the arm: ``fraction`` of the way along link ``link`` (1-based), from its joint."""

    link: int
    fraction: float


class Chain(NamedTuple):
    """The serial chain of a robot's URDF, base to tip: movable joint names and their child links."""

    joints: tuple[str, ...]
    links: tuple[str, ...]


@dataclass(frozen=True, kw_only=True)
class WholeArm(FrozenArrays):
    """Link spheres and how their torques reach the joints: the ``[whole_arm]`` table.

    enabled:  off by default (the paper's arm: the links feel nothing)
    points:   the sphere-carrying points, as written (``"joint3"``, ``"link2:0.5"``); empty: the
              robot's every joint but the base (``default_points``, filled in by the preset)
    r:        sphere radius, m (one for all points)
    B, K:     virtual damping N s/m and stiffness N/m (2, 2), world frame
    priority: "nullspace": Σ τ_k projected by (I − Jᵀ J̄ᵀ), the end-point keeps eq. 9 exactly;
              "sum": Σ τ_k added as it is, the end-point is pushed too
    No ``M``: eq. 8's virtual inertia would need Ẍ of each point, an algebraic loop through θ̈
    that is not closed here (a preset's ``M`` is refused as an unknown key).
    """

    enabled: bool = keys.key("bool", False, control=keys.Checkbox("Link spheres on"), doc="link spheres act")
    points: tuple[str, ...] = keys.key("names", (), doc='"jointN" or "LINK:FRACTION"; [] = every joint but the base')
    r: float = keys.key(
        "float", 0.15, lo=0.0, hi=5.0, lo_open=True, control=keys.Slider("Link r (m)", 0.02, 0.5, 0.01), doc="m"
    )
    B: np.ndarray = keys.key(
        "matrix", [10.0, 10.0], length=2, control=keys.DiagonalSlider("Link B (N s/m)", 0.0, 200.0, 1.0)
    )
    K: np.ndarray = keys.key(
        "matrix", [150.0, 150.0], length=2, control=keys.DiagonalSlider("Link K (N/m)", 0.0, 1500.0, 5.0)
    )
    priority: str = keys.key(
        "str", "nullspace", choices=PRIORITIES, control=keys.Dropdown("Priority"), doc="nullspace | sum"
    )
    # Cached for the loop: B, K as row-major float tuples.
    b: Mat2 = field(init=False, repr=False, compare=False)
    k: Mat2 = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        super().__post_init__()
        if not (math.isfinite(self.r) and self.r > 0.0):
            raise ParameterError("whole_arm.r", f"radius must be > 0 m, got {self.r}")
        for key, value in (("whole_arm.B", self.B), ("whole_arm.K", self.K)):
            if np.shape(value) != (2, 2) or not np.all(np.isfinite(value)):
                raise ParameterError(key, "must be a finite 2x2 matrix")
        if self.priority not in PRIORITIES:
            raise ParameterError("whole_arm.priority", f"'{self.priority}' is not one of {', '.join(PRIORITIES)}")
        object.__setattr__(self, "b", flat(self.B))
        object.__setattr__(self, "k", flat(self.K))


@cache
def chain(robot: str) -> Chain:
    """Movable joints of ``robots/<robot>.urdf`` in file order, with child links (``resources.robot``)."""
    meta = resources.robot(robot)
    return Chain(meta.joints, meta.links)


def redundancy(robot: str) -> int:
    """Degrees of freedom left over by the 2-D end-point task: n − 2 (the null space's dimension)."""
    return len(chain(robot).joints) - TASK_DIM


def parse_point(robot: str, spec: str) -> ArmPoint:
    """``"jointN"`` or ``"LINK:FRACTION"`` → ArmPoint; ParameterError naming the point otherwise."""
    joints, links = chain(robot)
    name, sep, frac_text = spec.partition(":")
    if not sep and name in joints:
        point = ArmPoint(joints.index(name) + 1, 0.0)
    elif sep and name in links:
        try:
            fraction = float(frac_text)
        except ValueError:
            fraction = math.nan
        if not 0.0 <= fraction <= 1.0:
            raise ParameterError("whole_arm.points", f"'{spec}': the fraction along {name} must be in [0, 1]")
        point = ArmPoint(links.index(name) + 1, fraction)
    else:
        raise ParameterError(
            "whole_arm.points",
            f"unknown point '{spec}' on {robot} (have joints "
            f"{', '.join(joints)}, or LINK:FRACTION with LINK one of {', '.join(links)})",
        )
    if point == ArmPoint(1, 0.0):
        raise ParameterError("whole_arm.points", f"'{spec}' is the base joint's origin: it never moves")
    return point


def default_points(robot: str) -> tuple[str, ...]:
    """Every joint but the base one: the elbows and the wrist."""
    return chain(robot).joints[1:]


def check_robot(robot: str, whole_arm: WholeArm) -> tuple[ArmPoint, ...]:
    """Validate ``whole_arm`` for ``robot`` (points known, room for "nullspace"); the parsed points."""
    points = tuple(parse_point(robot, spec) for spec in whole_arm.points)
    if whole_arm.enabled and not points:
        raise ParameterError("whole_arm.points", 'no points: name at least one (e.g. "joint2")')
    if whole_arm.enabled and whole_arm.priority == "nullspace" and redundancy(robot) <= 0:
        raise ParameterError(
            "whole_arm.priority",
            f"'nullspace' has no room on {robot}: {len(chain(robot).joints)} "
            f'joints for a 2-D end-point task leave no null space (use "sum")',
        )
    return points


def note(robot: str, whole_arm: WholeArm) -> str:
    """One line for the user when the null space is narrower than the points' pushes ('' when nothing to say)."""
    if not (whole_arm.enabled and whole_arm.priority == "nullspace"):
        return ""
    room = redundancy(robot)
    if room >= TASK_DIM:
        return ""
    return (
        f"whole_arm: {robot} has {room + TASK_DIM} joints for a 2-D end-point task: {room} dof of null space, "
        f"so the link spheres can move the arm along one self-motion only (the rest of their push is dropped)"
    )
