"""``StepSample``: what one control step saw and did, the record both step paths return
(``Simulation.step``'s pure path and ``compiled_step``'s kernel path)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..mat2 import ZERO2, Vec2
from ..physics.whole_arm import LinkSpheres

__all__ = ["ObjectSample", "StepSample"]


class ObjectSample(NamedTuple):
    """Object k ≥ 1 (``[[objects]]``) at one step: X_o,k true and as seen (m), inside the sphere,
    seen by the sensor (not occluded), and its virtual force F_o,k (N)."""

    position: Vec2
    seen_position: Vec2
    inside: bool
    seen: bool
    force: Vec2


class StepSample(NamedTuple):
    """What one control step saw and did, at time t (before the step's integration).

    Task-space vectors have d floats (the robot's ``task_dim``: 2 planar, 3 in space).
    x_ee_world, x_obj_world, x_ideal_world: X, X_o (true), X_v, m
    f_virtual: F_o, N; inside: object in the sphere; q: θ, rad (n,)
    mo_diag, bo_diag, ko_diag: diagonal of the virtual impedance in force (0 outside)
    near_singular: the damped inverse was used
    x_obj_seen_world: X_o as the controller saw it (the sensor's measurement), m
    f_contact: F_c = F_ext, the contact force the (ideal) force sensor measured, N (0 when off)
    links: the link spheres (``whole_arm``), None when off
    objects: objects 1 … n (``ObjectSample``), () with one object; f_virtual is then the total F_o
    seen: object 0 was seen by the sensor (not occluded)
    """

    t: float
    x_ee_world: Vec2
    x_obj_world: Vec2
    x_ideal_world: Vec2
    f_virtual: Vec2
    inside: bool
    q: np.ndarray
    mo_diag: Vec2
    bo_diag: Vec2
    ko_diag: Vec2
    near_singular: bool
    x_obj_seen_world: Vec2
    f_contact: Vec2 = ZERO2
    links: LinkSpheres | None = None
    objects: tuple = ()
    seen: bool = True
