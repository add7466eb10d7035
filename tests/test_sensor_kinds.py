"""``[sensor] kind``: the camera, magnetic and ultrasonic profiles, each key overridable; the
ultrasonic range-dependent noise and time-of-flight latency; the magnetic tracker's missing line of sight."""

import math

import numpy as np
import pytest

from vbic_demo.exceptions import PresetError
from vbic_demo.scenario import preset
from vbic_demo.scenario.objects import OscillateMotion, StepMotion
from vbic_demo.scenario.vision import SensorSpec, VisionSensor

SOUND = 343.0  # m/s, air at 20 °C (independent of the app's constant)


@pytest.mark.parametrize(
    "kind, rate, latency, noise",
    [("camera", 30.0, 1 / 30, 0.003), ("magnetic", 240.0, 0.0035, 0.0013), ("ultrasonic", 16.0, 0.0, 0.003)],
)
def test_a_kind_fills_the_keys_the_preset_leaves_out(kind, rate, latency, noise):
    spec = preset.load("fig9", {"sensor.kind": kind}).cases[0].sensor
    assert (spec.rate, spec.latency, spec.noise) == pytest.approx((rate, latency, noise))
    assert not spec.perfect
    mine = preset.load("fig9", {"sensor.kind": kind, "sensor.rate": 50.0, "sensor.noise": 0.0}).cases[0].sensor
    assert (mine.rate, mine.latency, mine.noise) == pytest.approx((50.0, latency, 0.0))  # the preset's keys win


def test_each_sweep_case_takes_its_own_kind_from_the_file_not_from_another_case():
    raw = preset.toml_file.read(preset.resolve("fig9"), lambda problem: AssertionError(problem))
    raw["sensor"] = {"kind": "camera"}
    raw.pop("app", None)
    raw["sweep"] = [{"label": "magnetic", "sensor.kind": "magnetic"}, {"label": "camera"}]
    cases = preset.from_dict(raw, "fig9.toml").cases
    assert (cases[0].sensor.rate, cases[1].sensor.rate) == (240.0, 30.0)


def test_an_unknown_kind_is_one_line_naming_it():
    with pytest.raises(PresetError, match=r"^fig9.toml: sensor.kind: 'sonar' is not one of camera, magnetic"):
        preset.load("fig9", {"sensor.kind": "sonar"})


def test_the_ultrasonic_noise_grows_with_the_range():
    spec = SensorSpec(noise=0.001, noise_per_m=0.01, seed=3)
    errors = {}
    for reach in (0.5, 2.0):
        sensor = VisionSensor(spec, 0.001)
        sensor.place((0.0, 0.0))
        obj = StepMotion((reach, 0.0))
        seen = [sensor.measure(obj.state(k * 1e-3), k * 1e-3, (0.0, 0.0), (0.0, 0.0)) for k in range(400)]
        errors[reach] = max(max(abs(s.position[0] - reach), abs(s.position[1])) for s in seen)
    for reach, worst in errors.items():
        bound = 0.001 + 0.01 * reach  # uniform in ±(noise + noise_per_m · range)
        assert 0.95 * bound < worst <= bound + 1e-12


def test_the_time_of_flight_delays_each_frame_by_its_range_over_the_speed_of_sound():
    dt = 0.001
    spec = SensorSpec(time_of_flight=True)
    sensor = VisionSensor(spec, dt)
    sensor.place((0.0, 0.0))
    motion = OscillateMotion((2.5, 0.0), 0.5, 0.8, (1.0, 0.0))  # 2 … 3 m away: 5.8 … 8.7 ms of flight
    late = 0
    for k in range(800):
        t = k * dt
        seen = sensor.measure(motion.state(t), t, (0.0, 0.0), (0.0, 0.0))
        # the newest exposure j dt that has arrived: j dt + |X_o(j dt)| / c ≤ t (on the control clock)
        arrived = [j for j in range(k + 1) if j * dt + math.hypot(*motion.state(j * dt).position) / SOUND <= t + 1e-12]
        if arrived:
            assert seen.position == pytest.approx(motion.state(arrived[-1] * dt).position, abs=1e-12)
            late = max(late, k - arrived[-1])
    assert late == 9  # 3 m / 343 m/s = 8.7 ms: nine control periods at the far end


def test_a_magnetic_tracker_sees_the_led_behind_another_object(simulate):
    occluded = {
        "objects": [{"motion": "step", "position": [0.0, 0.26], "radius": 0.03}],
        "object.position": [0.0, 0.2],
        "sensor.camera": [0.0, 1.0],
    }
    camera = simulate("fig9", {**occluded, "sensor.kind": "camera", "duration": 0.5})
    magnetic = simulate("fig9", {**occluded, "sensor.kind": "magnetic", "duration": 0.5})
    assert not camera.column("seen").any() and magnetic.column("seen").all()
    assert np.any(magnetic.column("inside")) and not np.any(camera.column("inside"))
