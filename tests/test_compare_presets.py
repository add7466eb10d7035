"""compare-fig9 and compare-fig4: the three ``[law]`` kinds on Fig. 9's step and Fig. 4's oscillating LED.

compare-fig9 (kobelco3, LED fixed at d = 0.2 m along y, M_e 25, B_e 200, K_e 400; r = 0.3 m):
- vbic: eq. 14's static balance K_o (d − r)/(K_e + K_o) = −50 mm, overshoot exp(−πζ/√(1−ζ²)),
  and F_o(0) = K_o (r − d) − M_o Ẍ(0) with (M_e + M_o) Ẍ(0) = K_o (r − d) (eqs. 8-9 at rest);
- apf: K_e dX = F, solved independently (``reference.apf_static_balance``); F(0) = η (1/d − 1/ρ₀)/d²;
- cbf: rests on the barrier, |dX| = r_min − d; at t = 0 (at rest, h < 0) the filter's Ẍ is
  −α₁α₂ h / |2p|² · 2p, so F(0) = M_e α₁α₂ |h| / (2 d).
The docs/presets.md rows state these numbers; the tests read them back.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from vbic_demo.scenario import preset

import reference as ref
from docs_text import preset_row, slashed

M_E, B_E, K_E, M_O, B_O, K_O = 25.0, 200.0, 400.0, 4.0, 20.0, 400.0
D, R, ETA, R_MIN, ALPHA = 0.2, 0.3, 1.875, 0.25, 10.0


def _dy(result) -> np.ndarray:
    y = result.column("y")
    return y - y[0]


def _force(result) -> np.ndarray:
    return np.hypot(result.column("fo_x"), result.column("fo_y"))


def _expected_fig9():
    vbic = K_O * (D - R) / (K_E + K_O)
    apf = ref.apf_static_balance(np.diag([K_E, K_E]), ETA, R, [0.0, D])[1]
    cbf = -(R_MIN - D)
    zeta, _ = ref.zeta_omega(M_E + M_O, B_E + B_O, K_E + K_O)
    overshoot = math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2))
    f0 = [
        K_O * (R - D) * (1.0 - M_O / (M_E + M_O)),
        ETA * (1.0 / D - 1.0 / R) / D**2,
        M_E * ALPHA * ALPHA * (R_MIN**2 - D**2) / (2.0 * D),
    ]
    return [vbic, apf, cbf], overshoot, f0


def test_compare_fig9_sweeps_the_three_laws_on_one_impedance():
    cases = preset.load("compare-fig9").cases
    assert [c.params.law.kind for c in cases] == ["vbic", "apf", "cbf"]
    for name in ("M", "B", "K"):
        assert all(
            np.array_equal(getattr(c.params.endpoint, name), getattr(cases[0].params.endpoint, name)) for c in cases
        )
    assert cases[1].params.law.rho0 == cases[0].params.virtual.r == R


def test_compare_fig9_statics_overshoot_and_first_push(simulate):
    statics, overshoot, f0 = _expected_fig9()
    assert statics[1] == pytest.approx(statics[0], abs=1e-4)  # η was chosen for the same rest point
    for case in range(3):
        result = simulate("compare-fig9", case=case)
        dy = _dy(result)
        assert dy[-1] == pytest.approx(statics[case], abs=3e-4)
        assert _force(result)[0] == pytest.approx(f0[case], rel=0.01)
        if case == 0:
            assert np.min(dy) / statics[0] - 1.0 == pytest.approx(overshoot, abs=0.01)
        if case == 2:  # the barrier holds the end-point on r_min without overshoot
            assert np.min(dy) >= statics[2] - 2e-4


def test_docs_compare_fig9_row_is_the_physics(simulate):
    row = preset_row("compare-fig9")
    statics, overshoot, f0 = _expected_fig9()
    assert slashed(row, "static") == pytest.approx([round(1e3 * s, 1) for s in statics], abs=0.05)
    assert slashed(row, "t = 0") == pytest.approx(f0, abs=0.1)
    peaks = slashed(row, "peak")
    assert peaks[0] == pytest.approx(1e3 * statics[0] * (1 + overshoot), abs=0.15)
    for case, peak in enumerate(peaks):
        assert peak == pytest.approx(1e3 * np.min(_dy(simulate("compare-fig9", case=case))), abs=0.05)


def _distance(result) -> np.ndarray:
    return np.hypot(result.column("x") - result.column("xo"), result.column("y") - result.column("yo"))


def test_compare_fig4_only_the_barrier_bounds_the_distance(simulate):
    closest = [np.min(_distance(simulate("compare-fig4", case=case))) for case in range(3)]
    r_min = preset.load("compare-fig4").cases[2].params.law.r_min
    assert closest[2] >= r_min  # the guarantee h ≥ 0
    assert closest[1] < r_min  # the potential field lets the LED nearer than the barrier would
    row = preset_row("compare-fig4")
    assert slashed(row, "closest approach") == pytest.approx([round(1e3 * c, 1) for c in closest], abs=0.05)


def test_compare_fig4_vbic_force_jumps_at_the_edge_apf_does_not(simulate):
    for case, jumps in ((0, True), (1, False)):
        result = simulate("compare-fig4", case=case, duration=2.0)
        inside = result.column("inside").astype(bool)
        edge = np.flatnonzero(np.diff(inside.astype(int)))
        force = _force(result)
        steps = [abs(force[k + 1] - force[k]) for k in edge]
        assert len(edge) == 2  # in once, out once in the first period
        # vbic: F_o of eq. 8 at the surface is B_o dẊ_o + M_o dẌ_o, not 0; apf's F is 0 at ρ₀
        assert all(s > 1.0 for s in steps) if jumps else all(s < 0.05 for s in steps)
