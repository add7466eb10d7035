"""Which law avoids the object: the ``[law]`` preset table (docs/design.md §4), part of ``ControlParams``.

    [law]
    kind = "vbic"     # the paper's non-contact impedance, eqs. 6-9 (default)
         | "apf"      # Khatib's artificial potential field, injected as F_o (``physics.apf``)
         | "cbf"      # a second-order control-barrier filter on Ẍ (``physics.cbf``)
    eta = 1.0         # apf: η of U = ½ η (1/ρ − 1/ρ₀)², N m³ (U in J with ρ in m)
    rho0 = 0.3        # apf: ρ₀, the potential's range, m; absent: [virtual] r
    r_min = 0.15      # cbf: h = |X − X_o|² − r_min², m
    alpha1 = 10.0     # cbf: ḧ + (α₁ + α₂) ḣ + α₁ α₂ h ≥ 0, 1/s
    alpha2 = 10.0

Every law keeps the same end-point impedance M_e, B_e, K_e (eq. 2); only how the object enters
differs. The keys of the laws not chosen are read and kept (a sweep may switch ``kind`` alone).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..exceptions import ParameterError
from .keys import Dropdown, Slider, key, keys

__all__ = ["KINDS", "Law", "VBIC", "check_law"]

KINDS = ("vbic", "apf", "cbf")
ETA_MAX = 1.0e6  # N m³
RANGE_MAX = 5.0  # m, as [virtual] r
ALPHA_MAX = 1.0e4  # 1/s: α dt must stay well below 1 at dt ≥ 1e-5 s


def _positive(default, hi: float, slider: Slider, doc: str):
    return key("float", default, lo=0.0, hi=hi, lo_open=True, control=slider, doc=doc)


@dataclass(frozen=True, kw_only=True)
class Law:
    """The avoidance law and its parameters (module docstring).

    kind:   "vbic" | "apf" | "cbf"
    eta:    η, N m³ (apf)
    rho0:   ρ₀, m (apf); None until ``ControlParams`` fills in [virtual] r
    r_min:  the barrier's radius, m (cbf)
    alpha1, alpha2: the barrier's rates, 1/s (cbf; the roots of s² + (α₁+α₂) s + α₁α₂)
    """

    kind: str = key(
        "str", "vbic", choices=KINDS, control=Dropdown("Law"), doc="vbic (eqs. 6-9) | apf (Khatib) | cbf (barrier)"
    )
    eta: float = _positive(1.0, ETA_MAX, Slider("eta (N m^3)", 0.01, 20.0, 0.01), "apf: eta of U, N m^3")
    rho0: float | None = _positive(
        None, RANGE_MAX, Slider("rho0 (m)", 0.02, 0.8, 0.01), "apf: range rho0 of U, m; absent: [virtual] r"
    )
    r_min: float = _positive(0.15, RANGE_MAX, Slider("r_min (m)", 0.01, 0.8, 0.01), "cbf: the barrier radius, m")
    alpha1: float = _positive(10.0, ALPHA_MAX, Slider("alpha1 (1/s)", 0.5, 100.0, 0.5), "cbf: alpha1, 1/s")
    alpha2: float = _positive(10.0, ALPHA_MAX, Slider("alpha2 (1/s)", 0.5, 100.0, 0.5), "cbf: alpha2, 1/s")

    def __post_init__(self) -> None:
        check_law(self)

    def radius(self, sphere_r: float) -> float:
        """The radius the law acts at, m (what the scene draws): r (vbic), ρ₀ (apf), r_min (cbf)."""
        if self.kind == "apf":
            return sphere_r if self.rho0 is None else self.rho0
        return self.r_min if self.kind == "cbf" else sphere_r


def check_law(law: Law) -> None:
    """The keys' own ranges for values that do not come from a preset (the GUI, code): ParameterError
    naming ``law.KEY``."""
    if law.kind not in KINDS:
        raise ParameterError("law.kind", f"'{law.kind}' is not one of {', '.join(KINDS)}")
    for name, spec in keys(Law).items():
        value = getattr(law, name)
        if spec.kind != "float" or value is None:
            continue
        if not (isinstance(value, (int, float)) and math.isfinite(value) and spec.lo < value <= spec.hi):
            raise ParameterError(f"law.{name}", f"{value!r} out of range (must be > 0 and <= {spec.hi:g})")


VBIC = Law()
