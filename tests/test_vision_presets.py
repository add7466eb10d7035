"""The vision presets tell their story with numbers that follow from the equations.

camera_latency: a relative camera late by τ turns eq. 9 into the delay equation
M_e s² + B_e s + K_e + (M_o s² + B_o s + K_o) e^{−sτ} = 0 (fixed object, a constant);
its rightmost root, found here by Newton's method, is the simulated oscillation's decay
and frequency. fig9_camera: backward differences amplify the ±3 mm noise by 1/h, 1/h²,
a 20 Hz filter does not.
"""

import cmath
import math
import re

import numpy as np
import pytest

from docs_text import preset_row, slashed
from reference import sampled_loop

ME, BE, KE, MO, BO, KO = 1.0, 20.0, 100.0, 0.5, 10.0, 500.0  # camera_latency.toml
D, R, DT = (0.2, 0.0), 0.3, 0.001  # the LED from X(0), the sphere's radius, the control period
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


def delayed_relative_camera(lag: int):
    """What a camera that sees X_r, ``lag`` control periods late, gives at step k: the frame exposed at
    k − lag; one exposed before the run shows the state at rest (X = X(0), Ẋ = Ẍ = 0); at lag 0 the
    frame is of now, Ẍ_r = Ẍ_o − Ẍ closes the loop."""

    def seen(k, xs, vs, accs):
        j = k - lag
        if lag == 0:
            return np.subtract(D, xs[k]), -vs[k], (0.0, 0.0), True
        if j < 0:
            return D, (0.0, 0.0), (0.0, 0.0), False
        return np.subtract(D, xs[j]), -vs[j], -accs[j], False

    return seen


@pytest.mark.parametrize("case,latency", [(0, 0.0), (1, 0.02), (2, 0.05), (3, 0.1)])
def test_latency_cases_are_the_sampled_delay_loop_from_rest(simulate, case, latency):
    r = simulate("camera_latency", case=case)
    lag = round(latency / DT)
    x = np.column_stack([r.column("x") - r.column("x")[0], r.column("y") - r.column("y")[0]])
    ref, f_ref = sampled_loop(len(x) - 1, DT, delayed_relative_camera(lag), ME, BE, KE, R, MO, BO, KO)
    if lag:  # before the first frame arrives: frames of the state at rest, F_o = K_o (d − r)
        assert np.allclose(r.column("fo_x")[:lag], KO * (D[0] - R), rtol=0, atol=1e-9)
    else:  # the loop closes at once: F_o = K_o (d − r) M_e / (M_e + M_o)
        assert r.column("fo_x")[0] == pytest.approx(KO * (D[0] - R) * ME / (ME + MO), rel=1e-9)
    assert np.max(np.abs(x - ref)) < (1e-4 if latency < 0.1 else 1e-3)  # m: the unstable case grows apart
    assert np.min(x[:, 0]) == pytest.approx(np.min(ref[:, 0]), abs=2e-4)  # the peak, within 0.2 mm


FIG9 = dict(m_e=25.0, b_e=200.0, k_e=400.0, r=0.3, m_o=4.0, b_o=20.0, k_o=400.0)  # fig9_camera.toml
H = 0.0026  # s: its control period, one frame each


def backward_differences_from_rest(m: np.ndarray):
    """v_k = (m_k − m_{k−1})/h, a_k = (v_k − v_{k−1})/h with the object at rest before the first
    frame (m_{−1} = m_0, v_{−1} = 0): the estimates a camera's frames allow, consistent (Σ a h = v)."""
    v = (m - np.vstack([m[:1], m[:-1]])) / H
    return v, (v - np.vstack([np.zeros((1, 2)), v[:-1]])) / H


@pytest.mark.parametrize("seed", range(6))
def test_difference_estimator_starts_without_a_kick(simulate, seed):
    # The frames the controller received (xo_meas, yo_meas), differenced from rest, drive the sampled
    # loop of eq. 9 (the object camera: Ẍ_r = Ẍ_o − Ẍ closes it; the plant in 3 substeps of 0.87 ms).
    # Over the first 50 ms (20 frames, F_o swinging by kN) the arm follows it to 0.1 mm, for every seed;
    # an acceleration estimate started a frame after the velocity's would kick it by M_o v_1/(M_e + M_o).
    r = simulate("fig9_camera", {"sensor.seed": seed}, case=1)
    x0 = np.array([r.column("x")[0], r.column("y")[0]])
    x = np.column_stack([r.column("x"), r.column("y")]) - x0
    m = np.column_stack([r.column("xo_meas"), r.column("yo_meas")]) - x0
    v, a = backward_differences_from_rest(m)
    early = round(0.05 / H)
    ref, _ = sampled_loop(
        early, H, lambda k, xs, vs, accs: (m[k] - xs[k], v[k] - vs[k], a[k], True), substeps=3, **FIG9
    )
    assert np.max(np.abs(np.diff(r.column("fo_y")[:early]))) > 1000.0  # (the noise, differenced twice, is violent)
    assert np.max(np.abs(x[: early + 1] - ref)) < 1e-4


def test_docs_latency_peaks_are_the_sampled_delay_loops():
    # docs/presets.md, camera_latency: "latency 0 / 20 / 50 / 100 ms: peak −96.7 / −104.9 / −127.6 / −201.6 mm"
    peaks = []
    for lag in (0, 20, 50, 100):
        ref, _ = sampled_loop(3000, DT, delayed_relative_camera(lag), ME, BE, KE, R, MO, BO, KO)
        peaks.append(round(1e3 * ref[:, 0].min(), 1))
    assert slashed(preset_row("camera_latency"), "ms: peak") == pytest.approx(peaks, abs=0.11)  # (0.1 mm apart)


def test_docs_fig9_camera_over_seeds(simulate):
    # docs/presets.md, fig9_camera: seed 0's max |e_y| per estimator, and the median (range) over seeds 0-5;
    # started consistently, the difference estimator's error hardly depends on the seed (no kick).
    row = preset_row("fig9_camera")
    error = lambda seed, case: np.max(
        np.abs(
            simulate("fig9_camera", {"sensor.seed": seed}, case).column("y")
            - simulate("fig9_camera", {"sensor.seed": seed}, case).column("yv")
        )
    )
    e_y = np.array([[error(seed, case) for seed in range(6)] for case in range(3)])  # m, per estimator, per seed
    assert slashed(row, "seed 0: max \\|e_y\\|") == np.round(1e3 * e_y[:, 0], 2).tolist()
    stated = re.findall(r"(\d+\.\d+) \((\d+\.\d+)-(\d+\.\d+)\)", row.split("over seeds 0-5")[1])[:3]
    measured = [[round(1e3 * f(e), 2) for f in (np.median, np.min, np.max)] for e in e_y]
    assert [[float(n) for n in case] for case in stated] == measured  # median (range) per estimator
    difference = e_y[1]
    assert difference.max() < 1.2 * difference.min()
