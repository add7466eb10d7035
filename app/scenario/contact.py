"""The physical object of issue 10: the ``[contact]`` preset table (DESIGN §6).

The LED can carry a body that touches the end-effector; ``radius`` is the sum
of both balls' radii, so they touch when |X − X_o| = radius. Off by default:
older presets run unchanged and the CSV's ``f_contact`` is 0.

    [contact]
    enabled = true
    radius = 0.05        # m, object + end-effector radii
    stiffness = 2.0e4    # N/m
    damping = 50.0       # N s/m
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..exceptions import ParameterError
from .schema import Table

RADIUS_MAX = 1.0  # m
STIFFNESS_MAX = 1.0e6  # N/m: the plant substeps to ω h_sub ≤ 0.1 (about 25 substeps on planar4 here)
DAMPING_MAX = 1.0e4  # N s/m


@dataclass(frozen=True)
class ContactParams:
    """Penalty contact between the object and the end-effector (``physics.contact``).

    enabled:   False: no body, F_ext ≡ 0 (the paper's simulation)
    radius:    ρ, object + end-effector radii, m (> 0)
    stiffness: k_c, N/m (> 0), force k_c δ for a penetration δ = ρ − |X − X_o|
    damping:   c_c, N s/m (≥ 0), along the normal, never pulling
    """

    enabled: bool = False
    radius: float = 0.05
    stiffness: float = 2.0e4
    damping: float = 50.0

    def __post_init__(self) -> None:
        for key, value, lo, hi, open_lo in (
            ("contact.radius", self.radius, 0.0, RADIUS_MAX, True),
            ("contact.stiffness", self.stiffness, 0.0, STIFFNESS_MAX, True),
            ("contact.damping", self.damping, 0.0, DAMPING_MAX, False),
        ):
            if not (math.isfinite(value) and (value > lo if open_lo else value >= lo) and value <= hi):
                bound = f"{'>' if open_lo else '>='} {lo:g} and <= {hi:g}"
                raise ParameterError(key, f"{value:g} out of range (must be {bound})")


CONTACT_OFF = ContactParams()


def read_contact(table: Table | None) -> ContactParams:
    """The ``[contact]`` table (absent: contact off), every key checked."""
    if table is None:
        return CONTACT_OFF
    d = CONTACT_OFF
    params = ContactParams(
        table.take_bool("enabled", True),
        table.take_float("radius", d.radius, lo=0.0, hi=RADIUS_MAX, lo_open=True),
        table.take_float("stiffness", d.stiffness, lo=0.0, hi=STIFFNESS_MAX, lo_open=True),
        table.take_float("damping", d.damping, lo=0.0, hi=DAMPING_MAX),
    )
    table.finish()
    return params
