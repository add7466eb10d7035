"""The physical object: the ``[contact]`` preset table (docs/design.md §4), a ``registry.Section``.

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
from .keys import Checkbox, Slider, key, keys

RADIUS_MAX = 1.0  # m
STIFFNESS_MAX = 1.0e6  # N/m: the plant substeps to ω h ≤ 0.1 (5 substeps on planar4 at q0)
DAMPING_MAX = 1.0e4  # N s/m


def _positive(default: float, hi: float, slider: Slider, doc: str, zero: bool = False):
    """A float key in (0, hi] (``zero``: [0, hi]) with its slider."""
    return key("float", default, lo=0.0, hi=hi, lo_open=not zero, control=slider, doc=doc)


@dataclass(frozen=True, kw_only=True)
class ContactParams:
    """Penalty contact between the object and the end-effector (``physics.contact``).

    enabled:   False: no body, F_ext ≡ 0 (the paper's simulation)
    radius:    ρ, object + end-effector radii, m (> 0)
    stiffness: k_c, N/m (> 0), force k_c δ for a penetration δ = ρ − |X − X_o|
    damping:   c_c, N s/m (≥ 0), along the normal, never pulling
    """

    enabled: bool = key("bool", False, control=Checkbox("Contact on"), doc="the LED carries a ball that hits the arm")
    radius: float = _positive(
        0.05,
        RADIUS_MAX,
        Slider("rho (m)", 0.01, 0.3, 0.005),
        "object + end-effector radii, m: they touch at |X - X_o| = rho",
    )
    stiffness: float = _positive(
        2.0e4, STIFFNESS_MAX, Slider("k_c (N/m)", 100.0, 1.0e5, 100.0), "contact stiffness, N/m"
    )
    damping: float = _positive(
        50.0, DAMPING_MAX, Slider("c_c (N s/m)", 0.0, 500.0, 1.0), "contact damping along the normal, N s/m", zero=True
    )

    def __post_init__(self) -> None:
        """The keys' own ranges for values that do not come from a preset (the GUI, code)."""
        for name, spec in keys(type(self)).items():
            value = getattr(self, name)
            if spec.kind != "float" or (
                math.isfinite(value) and (value > spec.lo if spec.lo_open else value >= spec.lo) and value <= spec.hi
            ):
                continue
            bound = f"{'>' if spec.lo_open else '>='} {spec.lo:g} and <= {spec.hi:g}"
            raise ParameterError(f"contact.{name}", f"{value:g} out of range (must be {bound})")


CONTACT_OFF = ContactParams()
