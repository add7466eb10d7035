"""An imperfect sensor on the Panda's 3-D task: frames on the control clock, held, late and noisy on
all three axes (``vision``'s rules, checked against the true object's own samples), and each
``[sensor] kind`` still settling the hand at the one-object static balance of eq. 9."""

import math

import numpy as np
import pytest

from vbic_demo.scenario.estimators import DifferenceEstimator

DT = 0.001  # s: the Panda presets' control period
AXES = ("xo", "yo", "zo")


def test_a_3d_frame_is_exposed_on_the_control_clock_held_and_used_latency_late(simulate):
    # panda_z: the LED oscillates along z; 20 Hz frames (one per 50 steps), 30 ms (30 steps) late
    run = simulate("panda_z", {"sensor.rate": 20.0, "sensor.latency": 0.03}, duration=1.0)
    n = len(run.column("t"))
    for axis in AXES:
        true, seen = run.column(axis), run.column(f"{axis}_meas")
        for k in range(n):
            # the newest frame that has arrived at step k was exposed at step 50 j with 50 j + 30 ≤ k;
            # before the first arrives, the frame exposed before the run: the object as at t = 0
            exposed = 50 * ((k - 30) // 50) if k >= 30 else 0
            assert seen[k] == pytest.approx(true[exposed], abs=1e-12), (axis, k)
    assert np.ptp(run.column("zo")) > 0.1  # it did move along z (the test would see a wrong delay)


@pytest.mark.parametrize(
    "kind, bound",
    [
        ("camera", 0.003),  # ±3 mm
        ("magnetic", 0.0013),  # ±1.3 mm
        ("ultrasonic", 0.003 + 0.002 * 0.9),  # ±(3 mm + 2 mm per m): the LED ends 0.9 m from the sensor
    ],
)
def test_every_kind_settles_the_panda_at_the_static_balance_with_its_noise_on_every_axis(simulate, kind, bound):
    # panda_side: K_e = K_o = 100 N/m, r = 0.2 m, the LED stops 0.1 m along y at t = 2 s;
    # the sensor 1 m along y from X(0), its range to the resting LED 0.9 m
    run = simulate("panda_side", {"sensor.kind": kind, "sensor.camera": [0.0, 1.0, 0.0]}, duration=3.5)
    t = run.column("t")
    late = t > 3.0
    dy = run.column("y")[late] - run.column("y")[0]
    assert float(np.mean(dy)) == pytest.approx(100.0 * (0.1 - 0.2) / 200.0, abs=1.5e-3)  # K_o (d − r)/(K_e + K_o)
    resting = t > 2.2  # the LED at rest (its last frame, at most 62.5 ms + 2.6 ms of flight late, too)
    for axis in AXES:
        error = np.abs(run.column(f"{axis}_meas")[resting] - run.column(axis)[resting])
        assert error.max() <= bound + 1e-12 and error.max() > 0.5 * bound, (axis, error.max())


def test_the_difference_estimator_is_exact_on_a_3d_straight_line():
    est, velocity = DifferenceEstimator(), (0.1, -0.2, 0.3)  # m/s
    answers = [est.update(k * 0.05, tuple(v * k * 0.05 for v in velocity)) for k in range(4)]
    assert answers[0] == ((0.0,) * 3, (0.0,) * 3)  # the first frame: at rest before it
    for k, (v, a) in enumerate(answers[1:], start=1):
        assert v == pytest.approx(velocity, abs=1e-12)
        expected_a = tuple(c / 0.05 for c in velocity) if k == 1 else (0.0,) * 3  # v_1 comes with a_1 = v_1/h
        assert a == pytest.approx(expected_a, abs=1e-9)
    assert math.isclose(sum(a[0] * 0.05 for _, a in answers), velocity[0])  # Σ a h = v
