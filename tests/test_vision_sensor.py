"""The vision sensor (``[sensor]``): noise, frame rate, latency, dropout, derivative estimators.

Driven with synthetic object states (no arm) on the control clock t = n·dt; every
expected number follows from the sensor's definition (uniform noise, hold, pure delay)
or from calculus (Taylor bounds of differences, the filter's transfer function).
"""

import math

import numpy as np
import pytest

from vbic_demo.scenario.objects import ObjectState
from vbic_demo.scenario.sensor import PerfectSensor, RelativeState
from vbic_demo.scenario.vision import SensorSpec, VisionSensor, build_sensor

A, W = 0.1, 2.0 * math.pi * 1.5  # the sine: X_o = A sin(W t) along x, 0.05 + 0.5 A cos(W t) along y


def sine(t: float) -> ObjectState:
    return ObjectState(
        (A * math.sin(W * t), 0.05 + 0.5 * A * math.cos(W * t)),
        (A * W * math.cos(W * t), -0.5 * A * W * math.sin(W * t)),
        (-A * W * W * math.sin(W * t), -0.5 * A * W * W * math.cos(W * t)),
    )


def run(spec: SensorSpec, dt: float, n: int, motion=sine) -> tuple[np.ndarray, list]:
    sensor = VisionSensor(spec, dt)
    ts = np.arange(n) * dt
    return ts, [sensor.measure(motion(t), t, (0.0, 0.0), (0.0, 0.0)) for t in ts]


def positions(seen) -> np.ndarray:
    return np.array([s.position for s in seen])


def test_default_table_is_the_perfect_sensor():
    assert isinstance(build_sensor(SensorSpec(), 0.001), PerfectSensor)
    assert isinstance(build_sensor(SensorSpec(noise=0.001), 0.001), VisionSensor)


def test_noise_is_uniform_within_half_width_and_reproducible_per_seed():
    noise, n = 0.003, 20000
    at_rest = lambda t: ObjectState((0.1, -0.2), (0.0, 0.0), (0.0, 0.0))
    _, seen = run(SensorSpec(noise=noise, seed=7), 0.001, n, at_rest)
    err = positions(seen) - np.array([0.1, -0.2])
    assert np.all(np.abs(err) <= noise)
    # Uniform on [−n, n]: sd = n/√3; the sample sd of 20000 draws is within 1 % (its SE is 0.3 %).
    np.testing.assert_allclose(err.std(axis=0), noise / math.sqrt(3.0), rtol=0.01)
    assert np.all(np.abs(err.mean(axis=0)) < 4 * noise / math.sqrt(3.0 * n))
    assert np.max(np.abs(err)) > 0.99 * noise  # it does use the full width
    assert abs(np.corrcoef(err[:, 0], err[:, 1])[0, 1]) < 0.03  # independent per axis
    again = positions(run(SensorSpec(noise=noise, seed=7), 0.001, 200, at_rest)[1])
    other = positions(run(SensorSpec(noise=noise, seed=8), 0.001, 200, at_rest)[1])
    np.testing.assert_array_equal(again, positions(seen[:200]))
    assert np.all(np.abs(other - again) > 0.0)


def test_frames_are_held_exactly_at_the_rate():
    dt, rate = 0.001, 40.0  # a frame every 25 control steps
    ts, seen = run(SensorSpec(rate=rate), dt, 1000)
    p = positions(seen)
    changes = np.flatnonzero(np.any(np.diff(p, axis=0) != 0.0, axis=1)) + 1
    np.testing.assert_array_equal(changes, np.arange(25, 1000, 25))
    for n in range(1000):
        exposure = (n // 25) * 25 * dt
        assert seen[n] == sine(exposure)  # position, velocity and acceleration at the exposure instant


def test_latency_is_a_pure_delay_of_position_velocity_and_acceleration():
    dt, latency = 0.001, 0.037
    ts, seen = run(SensorSpec(latency=latency), dt, 600)
    lag = round(latency / dt)
    for n in range(len(ts)):
        assert seen[n] == sine(max(0.0, (n - lag) * dt))  # before the first arrival: the frame of t = 0


def test_dropout_holds_the_last_frame():
    dt, p_loss, n = 0.001, 0.3, 4000
    ts, seen = run(SensorSpec(dropout=p_loss, seed=3), dt, n)
    p = positions(seen)
    fresh = np.array([np.allclose(p[k], sine(t).position, rtol=0, atol=0) for k, t in enumerate(ts)])
    # A lost frame leaves the previous one in place: every held value is the one before it.
    held = ~fresh
    np.testing.assert_array_equal(p[1:][held[1:]], p[:-1][held[1:]])
    # Binomial(n, 0.3): the lost fraction within 4 standard deviations.
    assert abs(held.mean() - p_loss) < 4 * math.sqrt(p_loss * (1 - p_loss) / n)
    assert fresh[0]  # the first frame is never lost


def test_difference_estimator_obeys_taylor_bounds():
    # v_k = (p_k − p_{k−1})/h is Ẋ(t_k − h/2) + O(h²): |error| ≤ A W³ h² / 24;
    # a_k = (v_k − v_{k−1})/h is Ẍ(t_k − h) + O(h²): |error| ≤ A W⁴ h² / 12.
    dt = 1.0 / 385.0
    ts, seen = run(SensorSpec(estimator="difference"), dt, 800)
    for t, s in list(zip(ts, seen))[2:]:
        assert s.velocity[0] == pytest.approx(sine(t - dt / 2).velocity[0], abs=A * W**3 * dt**2 / 24 * 1.01)
        assert s.acceleration[0] == pytest.approx(sine(t - dt).acceleration[0], abs=A * W**4 * dt**2 / 12 * 1.01)
    assert seen[0].velocity == (0.0, 0.0)  # nothing to difference yet


def test_difference_estimator_starts_from_rest_so_its_acceleration_integrates_to_its_velocity():
    # A fixed LED seen through ±3 mm of noise: before the first frame the object is at rest (v = 0), so
    # each a_k = (v_k − v_{k−1})/h, the first included, and Σ_{j ≤ k} a_j h = v_k at every frame: M_o Ẍ_o
    # gives the arm no momentum beyond M_o Ẋ_o's current value (no start-up kick).
    dt = 0.0026
    still = lambda t: ObjectState((0.0, 0.2), (0.0, 0.0), (0.0, 0.0))
    ts, seen = run(SensorSpec(estimator="difference", noise=0.003, seed=4), dt, 400, motion=still)
    v = np.array([s.velocity for s in seen])
    a = np.array([s.acceleration for s in seen])
    assert np.all(v[0] == 0.0) and np.all(a[0] == 0.0)  # one frame: nothing to difference
    assert np.max(np.abs(v)) > 0.5  # m/s: the noise over h (so the check below is not of zeros)
    np.testing.assert_allclose(np.cumsum(a, axis=0) * dt, v, rtol=0, atol=1e-9)


@pytest.mark.parametrize("cutoff", [10.0, 30.0])
def test_filter_estimator_is_its_transfer_function(cutoff):
    # p̂ = H(s) p, H = ω²/(s + ω)²: in steady state v̂ = Re[jW H(jW) A e^{jWt}], â = Re[−W² H(jW) A e^{jWt}]
    # (the input is interpolated linearly between frames: an O((W h)²) departure, 1e-5 here).
    dt, wc = 0.0005, 2.0 * math.pi * cutoff
    ts, seen = run(SensorSpec(estimator="filter", cutoff=cutoff), dt, 4000)
    h = wc**2 / (1j * W + wc) ** 2
    settled = ts > 20.0 / wc
    v = np.array([s.velocity[0] for s in seen])[settled]
    acc = np.array([s.acceleration[0] for s in seen])[settled]
    phasor = A * np.exp(1j * W * ts[settled]) / 1j  # A sin(Wt) = Re[−j A e^{jWt}]
    v_expected = (1j * W * h * phasor).real
    a_expected = (-(W**2) * h * phasor).real
    assert np.max(np.abs(v - v_expected)) < 0.01 * A * W
    assert np.max(np.abs(acc - a_expected)) < 0.01 * A * W**2
    # …and the lag is real: the estimate is not the true derivative (|1 − H(jW)| A W apart at the peak).
    v_true = A * W * np.cos(W * ts[settled])
    assert np.max(np.abs(v - v_true)) > 0.5 * abs(1 - h) * A * W


def test_relative_camera_sees_x_r_delayed():
    dt, lag = 0.001, 20
    sensor = VisionSensor(SensorSpec(latency=lag * dt, measures="relative"), dt)
    arm = lambda t: ((0.02 * t, -0.01 * t), (0.02, -0.01))  # the end-point moves at constant velocity
    seen = []
    for n in range(200):
        x, xdot = arm(n * dt)
        seen.append(sensor.measure(sine(n * dt), n * dt, x, xdot))
    for n in range(lag + 1, 200):
        te = (n - lag) * dt
        obj, (x, xdot) = sine(te), arm(te)
        assert isinstance(seen[n], RelativeState)
        assert seen[n].x_r == pytest.approx((obj.position[0] - x[0], obj.position[1] - x[1]), abs=1e-15)
        assert seen[n].xdot_r == pytest.approx((obj.velocity[0] - xdot[0], obj.velocity[1] - xdot[1]), abs=1e-15)
        # Ẍ_r = Ẍ_o − Ẍ: the arm's acceleration is zero here
        assert seen[n].xddot_r == pytest.approx(obj.acceleration, abs=1e-9)


def test_frames_exposed_before_the_run_show_the_arm_at_rest():
    # A relative camera 20 steps late: until its first frame (exposed at t = 0) arrives, the controller
    # sees frames exposed before the run, of the state at rest: X_r = X_o − X(0), Ẋ_r = Ẋ_o, Ẍ_r = Ẍ_o,
    # not the arm's own first-step acceleration (here c, as the arm leaves rest at t = 0).
    dt, lag, c = 0.001, 20, (3.0, -2.0)
    sensor = VisionSensor(SensorSpec(latency=lag * dt, measures="relative"), dt)
    arm = lambda t: ((0.5 * c[0] * t * t, 0.5 * c[1] * t * t), (c[0] * t, c[1] * t))
    seen = [sensor.measure(sine(n * dt), n * dt, *arm(n * dt)) for n in range(lag + 1)]
    obj = sine(0.0)
    for frame in seen[:lag]:
        assert frame.x_r == obj.position and frame.xdot_r == obj.velocity and frame.xddot_r == obj.acceleration
    # the first frame itself, once it arrives: Ẍ_r = Ẍ_o − Ẍ(0), Ẍ(0) the arm's mean over the step after
    assert seen[lag].xddot_r == pytest.approx((obj.acceleration[0] - c[0], obj.acceleration[1] - c[1]), rel=1e-9)


def test_the_arm_answers_the_measured_object_its_path_shifts_by_the_latency(simulate):
    # Fig. 4 (K_o = 50): the object starts outside the sphere, the arm at rest at X_d. Eq. 9 is
    # time-invariant, so a camera late by τ moves the end-point's whole path by τ: X_τ(t) = X_0(t − τ).
    lag = 50
    base = simulate("fig4", case=1, duration=3.0)
    late = simulate("fig4", {"sensor.latency": lag * 0.001}, case=1, duration=3.0)
    x0, xl = base.column("x"), late.column("x")
    peak = np.max(np.abs(x0 - x0[0]))
    assert peak > 0.03
    assert np.max(np.abs(xl[lag:] - x0[:-lag])) < 0.005 * peak
    assert np.max(np.abs(xl - x0)) > 0.2 * peak  # and the shift is not negligible
    # the CSV's measured object is the true one, 50 steps late
    np.testing.assert_allclose(late.column("xo_meas")[lag:], late.column("xo")[:-lag], atol=1e-12)
    np.testing.assert_array_equal(base.column("xo_meas"), base.column("xo"))


def test_panel_values_carry_the_readings_of_eqs_8_and_10():
    from vbic_demo.scenario import preset
    from vbic_demo.web.panel.controls import params_from_values, values_from_params

    base = preset.load("fig5_exact").cases[1].params  # exact
    values = values_from_params(base)
    assert (values["kinematics"], values["injection"]) == ("exact", "eq9")
    values["injection"] = "literal"
    again = params_from_values(values, base)
    assert (again.virtual.kinematics, again.virtual.injection) == ("exact", "literal")
    assert not again.plain and base.plain is False


def test_rate_slider_zero_means_every_control_step():
    from vbic_demo.scenario import keys

    assert keys.gui_values(SensorSpec())["rate"] == 0.0
    assert keys.with_gui_values(SensorSpec(rate=385.0), {"rate": 0.0}).rate is None
    assert keys.with_gui_values(SensorSpec(), {"rate": 100.0}).rate == 100.0


def test_the_seed_has_a_gui_control_that_gives_that_seeds_noise():
    """The Vision sensor folder's seed slider (a float in the browser) sets the whole-number seed: the noise
    it gives is seed 7's, draw for draw."""
    from vbic_demo.scenario import keys

    at_rest = lambda t: ObjectState((0.1, -0.2), (0.0, 0.0), (0.0, 0.0))
    from_gui = keys.with_gui_values(SensorSpec(noise=0.003), {"seed": 7.0})
    assert "seed" in keys.controls(SensorSpec) and from_gui.seed == 7 and isinstance(from_gui.seed, int)
    direct = positions(run(SensorSpec(noise=0.003, seed=7), 0.001, 100, at_rest)[1])
    np.testing.assert_array_equal(positions(run(from_gui, 0.001, 100, at_rest)[1]), direct)
