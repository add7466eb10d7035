"""What a frame shows that the status line also says, from one snapshot.

The scene (the sphere's colour, the spring, the contact arrow) and the status line ("inside",
"touching", the peaks) are drawn from the same ``Claims``; the session sends the status again in
the very frame whose claims differ from those it last stated, so the text never contradicts the
picture beside it (it had refreshed every 0.25-2.5 s, the scene every frame).

The sphere turns orange, and the spring-damper dX_o is drawn, only while the virtual impedance
acts: the LED inside (|X_r| < r) and M_o, B_o, K_o not all zero (or adaptive, eqs. 21-23). With
M_o = B_o = K_o = 0, F_o = R(φ)(M_o dẌ_o + B_o dẊ_o + K_o dX_o) = 0 (eq. 7) wherever the LED is:
plain impedance control, nothing to draw.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...scenario.params import VirtualImpedance

__all__ = ["Claims", "claims_of", "impedance_acts"]


def impedance_acts(virtual: VirtualImpedance) -> bool:
    """The virtual impedance can push: adaptive (eqs. 21-23), or some of M_o, B_o, K_o non-zero."""
    if virtual.adaptive is not None:
        return True
    return any(bool(np.any(np.asarray(m) != 0.0)) for m in (virtual.M, virtual.B, virtual.K))


@dataclass(frozen=True)
class Claims:
    """inside: the LED within r of X; engaged: inside and the virtual impedance acts (orange sphere,
    spring); touching: the contact force is non-zero; f_contact: |F_c| now, N; peak: the largest
    |F_c| of the current or last touch, run_peak: of the whole run, N."""

    inside: bool = False
    engaged: bool = False
    touching: bool = False
    f_contact: float = 0.0
    peak: float = 0.0
    run_peak: float = 0.0

    def stated(self) -> tuple:
        """The part of the claims the status line states in words: a change sends the status now."""
        return (self.inside, self.engaged, self.touching, round(self.peak, 1), round(self.run_peak, 1))


def claims_of(inside: bool, virtual: VirtualImpedance, f_contact=(0.0, 0.0), peak=0.0, run_peak=0.0) -> Claims:
    """The claims of one snapshot: its last sample's ``inside`` and F_c, the contact peaks it carries."""
    magnitude = math.hypot(*(float(f) for f in f_contact))
    return Claims(
        bool(inside),
        bool(inside) and impedance_acts(virtual),
        magnitude > 0.0,
        magnitude,
        float(peak),
        max(float(run_peak), float(peak)),
    )
