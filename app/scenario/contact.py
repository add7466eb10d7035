"""The physical object of issue 10: the ``[contact]`` preset table (DESIGN §6), a ``registry.Section``.

The LED can carry a body that touches the end-effector; ``radius`` is the sum
of both balls' radii, so they touch when |X − X_o| = radius. Off by default
(and unless ``enabled = true``): older presets run unchanged and the CSV's
``f_contact`` is 0.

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
from .keys import Checkbox, Slider, key

RADIUS_MAX = 1.0  # m
STIFFNESS_MAX = 1.0e6  # N/m: the plant substeps to ω h ≤ 0.1 (5 substeps on planar4 at q0)
DAMPING_MAX = 1.0e4  # N s/m


@dataclass(frozen=True, kw_only=True)
class ContactParams:
    """Penalty contact between the object and the end-effector (``physics.contact``).

    enabled:   False: no body, F_ext ≡ 0 (the paper's simulation)
    radius:    ρ, object + end-effector radii, m (> 0)
    stiffness: k_c, N/m (> 0), force k_c δ for a penetration δ = ρ − |X − X_o|
    damping:   c_c, N s/m (≥ 0), along the normal, never pulling
    """

    enabled: bool = key("bool", False, control=Checkbox("Contact on"), doc="the LED carries a ball that hits the arm")
    radius: float = key(
        "float",
        0.05,
        lo=0.0,
        hi=RADIUS_MAX,
        lo_open=True,
        control=Slider("rho (m)", 0.01, 0.3, 0.005),
        doc="object + end-effector radii, m: they touch at |X - X_o| = rho",
    )
    stiffness: float = key(
        "float",
        2.0e4,
        lo=0.0,
        hi=STIFFNESS_MAX,
        lo_open=True,
        control=Slider("k_c (N/m)", 100.0, 1.0e5, 100.0),
        doc="contact stiffness, N/m",
    )
    damping: float = key(
        "float",
        50.0,
        lo=0.0,
        hi=DAMPING_MAX,
        control=Slider("c_c (N s/m)", 0.0, 500.0, 1.0),
        doc="contact damping along the normal, N s/m",
    )

    def __post_init__(self) -> None:
        """The same ranges for values that do not come from a preset (the GUI, code)."""
        for name, lo, hi, open_lo in (
            ("radius", 0.0, RADIUS_MAX, True),
            ("stiffness", 0.0, STIFFNESS_MAX, True),
            ("damping", 0.0, DAMPING_MAX, False),
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and (value > lo if open_lo else value >= lo) and value <= hi):
                bound = f"{'>' if open_lo else '>='} {lo:g} and <= {hi:g}"
                raise ParameterError(f"contact.{name}", f"{value:g} out of range (must be {bound})")


CONTACT_OFF = ContactParams()
