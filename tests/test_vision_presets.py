"""The vision presets tell their story with numbers that follow from the equations.

camera_latency: a relative camera late by τ turns eq. 9 into the delay equation
M_e s² + B_e s + K_e + (M_o s² + B_o s + K_o) e^{−sτ} = 0 (fixed object, a constant);
its rightmost root, found here by Newton's method, is the simulated oscillation's decay
and frequency. fig9_camera: backward differences amplify the ±3 mm noise by 1/h, 1/h²,
a 20 Hz filter does not.
"""

import cmath
import math

import numpy as np
import pytest

ME, BE, KE, MO, BO, KO = 1.0, 20.0, 100.0, 0.5, 10.0, 500.0  # camera_latency.toml
STATIC = KO * (0.2 - 0.3) / (KE + KO)  # dX = K_o (d − r)/(K_e + K_o), the object at d = 0.2 m


def rightmost_root(tau: float) -> complex:
    f = lambda s: ME * s * s + BE * s + KE + (MO * s * s + BO * s + KO) * cmath.exp(-s * tau)
    df = lambda s: 2 * ME * s + BE + (2 * MO * s + BO - tau * (MO * s * s + BO * s + KO)) * cmath.exp(-s * tau)
    roots = []
    for s in (complex(a, b) for a in (-20.0, -5.0, 0.0, 5.0) for b in (5.0, 15.0, 25.0, 40.0)):
        for _ in range(100):
            s -= f(s) / df(s)
        if abs(f(s)) < 1e-9 and s.imag > 0:
            roots.append(s)
    return max(roots, key=lambda s: s.real)


def peaks(result, after: float):
    t, e = result.column("t"), result.column("x") - result.column("x")[0] - STATIC
    i = np.flatnonzero((np.abs(e[1:-1]) > np.abs(e[:-2])) & (np.abs(e[1:-1]) >= np.abs(e[2:]))) + 1
    i = i[(t[i] > after) & (np.abs(e[i]) > 1e-5)]
    return t[i], np.abs(e[i])


def test_latency_case_decays_and_rings_as_the_delay_equation_predicts(simulate):
    s = rightmost_root(0.05)
    assert s.real < 0
    tp, amp = peaks(simulate("camera_latency", case=2), after=0.3)  # 50 ms
    sigma = np.polyfit(tp, np.log(amp), 1)[0]
    omega = math.pi / np.mean(np.diff(tp))
    assert sigma == pytest.approx(s.real, rel=0.05)
    assert omega == pytest.approx(s.imag, rel=0.02)


def test_latency_beyond_the_critical_delay_does_not_settle(simulate):
    assert rightmost_root(0.1).real > 0  # eq. 9 with the delay: unstable at 100 ms
    r = simulate("camera_latency", case=3)
    t, x = r.column("t"), r.column("x") - r.column("x")[0]
    late = np.max(np.abs(x[t > 2.0] - STATIC))
    assert late > 0.02  # still swinging by centimetres after 2 s (the sphere's edge bounds it)
    settled = simulate("camera_latency", case=0)
    assert np.max(np.abs(settled.column("x")[t > 2.0] - settled.column("x")[0] - STATIC)) < 1e-4
    # τ = 0 is eq. 14: overshoot exp(−πζ/√(1−ζ²)), ζ = (B_e + B_o)/(2√((K_e + K_o)(M_e + M_o))) = 0.5
    zeta = (BE + BO) / (2 * math.sqrt((KE + KO) * (ME + MO)))
    overshoot = (np.min(settled.column("x") - settled.column("x")[0]) - STATIC) / STATIC
    assert overshoot == pytest.approx(math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2)), abs=0.005)


def test_psd_camera_difference_estimator_amplifies_the_noise(simulate):
    # Backward differences turn ±3 mm (sd 1.7 mm) into sd √2·1.7 mm / h ≈ 0.9 m/s in Ẋ_o and √6·1.7 mm / h² ≈ 630 m/s²
    # in Ẍ_o at h = 2.6 ms; M_o Ẍ_o / (M_e + M_o) alone is then ~87 m/s², i.e. ~0.6 mm per sample.
    err = lambda case: np.max(
        np.abs(simulate("fig9_camera", case=case).column("y") - simulate("fig9_camera", case=case).column("yv"))
    )
    true_rates, difference, filtered = err(0), err(1), err(2)
    sd = 0.003 / math.sqrt(3.0)
    assert difference > 4 * 4.0 / 29.0 * math.sqrt(6.0) * sd  # at least a few samples' worth of that kick
    assert filtered < difference / 5
    assert true_rates < filtered
    # the controller saw the true LED one frame late, within ±3 mm
    r = simulate("fig9_camera", case=1)
    seen = r.column("yo_meas")[1:] - r.column("yo")[:-1]
    assert np.all(np.abs(seen) <= 0.003) and np.std(seen) == pytest.approx(sd, rel=0.1)
