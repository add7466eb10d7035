"""Occlusion (``[sensor] camera``, ``occluders``, ``hold``): the segment-to-sphere and segment-to-capsule
geometry, a hidden object adds nothing, and the occluder's force is the one-object law's."""

import math

import numpy as np
import pytest

from vbic_demo.exceptions import PresetError
from vbic_demo.physics.occlusion import point_segment_distance, seen_flags, segment_segment_distance
from vbic_demo.run.factory import build_simulation
from vbic_demo.run.line_of_sight import Sight
from vbic_demo.scenario import preset


def _brute_segments(p1, q1, p2, q2, n=400) -> float:
    """min |A(s) − B(u)| on an n × n grid of the two segments (an independent, slow estimate)."""
    s = np.linspace(0.0, 1.0, n)[:, None]
    a = np.asarray(p1) + s * (np.asarray(q1) - np.asarray(p1))
    b = np.asarray(p2) + s * (np.asarray(q2) - np.asarray(p2))
    return float(np.min(np.linalg.norm(a[:, None, :] - b[None, :, :], axis=2)))


def test_point_to_segment_distance_is_the_perpendicular_or_the_nearer_end():
    assert point_segment_distance((0.5, 0.3), (0.0, 0.0), (1.0, 0.0)) == pytest.approx(0.3)  # foot inside
    assert point_segment_distance((2.0, 0.0), (0.0, 0.0), (1.0, 0.0)) == pytest.approx(1.0)  # past the end
    assert point_segment_distance((-0.3, 0.4), (0.0, 0.0), (1.0, 0.0)) == pytest.approx(0.5)  # before the start
    assert point_segment_distance((0.0, 0.0, 1.0), (1.0, -1.0, 0.0), (1.0, 1.0, 0.0)) == pytest.approx(math.sqrt(2))


def test_segment_to_segment_distance_matches_a_brute_force_search():
    assert segment_segment_distance((0, 0), (1, 1), (0, 1), (1, 0)) == pytest.approx(0.0)  # crossing
    assert segment_segment_distance((0, 0, 0), (1, 0, 0), (0.5, -1, 1), (0.5, 1, 1)) == pytest.approx(1.0)  # skew
    assert segment_segment_distance((0, 0), (1, 0), (0, 0.2), (1, 0.2)) == pytest.approx(0.2)  # parallel
    rng = np.random.default_rng(7)
    for _ in range(30):
        p1, q1, p2, q2 = rng.uniform(-1.0, 1.0, (4, 3))
        assert segment_segment_distance(p1, q1, p2, q2) == pytest.approx(_brute_segments(p1, q1, p2, q2), abs=5e-3)


def test_an_object_is_hidden_only_by_an_object_nearer_the_camera_across_its_line_of_sight():
    camera = (0.0, 1.0)
    led, radii = (0.0, 0.0), (0.02, 0.03)
    assert seen_flags(camera, [led, (0.0, 0.5)], radii) == (False, True)  # across the line, nearer: hides it
    assert seen_flags(camera, [led, (0.0, -0.5)], radii) == (True, False)  # behind the LED: the LED hides it
    assert seen_flags(camera, [led, (0.031, 0.5)], radii) == (True, True)  # 31 mm off the line, radius 30 mm
    assert seen_flags(camera, [led, (0.029, 0.5)], radii) == (False, True)
    assert seen_flags(camera, [led, (0.0, 0.5)], (0.02, 0.0)) == (True, True)  # a point hides nothing


def test_an_arm_link_across_the_line_of_sight_hides_the_object():
    links = [((0.0, 0.5), (1.0, 0.5))]  # a link along x at y = 0.5, between the camera and the LED
    assert seen_flags((0.2, 1.0), [(0.2, 0.0)], (0.02,), links, 0.03) == (False,)
    assert seen_flags((1.5, 1.0), [(1.5, 0.0)], (0.02,), links, 0.03) == (True,)  # past the link's end


def test_the_last_measurement_is_kept_for_hold_seconds_then_nothing():
    sight = Sight((0.0, 1.0), (0.02,), True, False, hold=0.1, arm_radius=0.0)
    a, b = "seen at 0", "seen at 0.05"
    assert sight.keep(0.0, (True,), (a,)) == [a]
    assert sight.keep(0.05, (True,), (b,)) == [b]
    assert [sight.keep(t, (False,), ("x",))[0] for t in (0.1, 0.15, 0.151)] == [b, b, None]


# Fig. 9's arm, case 0 (K_e = K_o = 400 N/m, r = 0.3 m): the LED 0.2 m along y, a second object
# (radius 30 mm) at 0.26 m on the same line, the camera 1 m along y: the second object hides the LED.
OCCLUDED = {
    "objects": [{"motion": "step", "position": [0.0, 0.26], "radius": 0.03}],
    "object.position": [0.0, 0.2],
    "sensor.camera": [0.0, 1.0],
}


def test_the_occluder_pushes_as_the_one_object_law_and_the_hidden_led_adds_nothing(simulate):
    occluded = simulate("fig9", OCCLUDED)
    alone = simulate("fig9", {"object.position": [0.0, 0.26]})  # the occluder as the only object
    for name in ("x", "y", "xv", "yv", "fo_x", "fo_y"):
        np.testing.assert_allclose(occluded.column(name), alone.column(name), rtol=0, atol=1e-9)
    assert not occluded.column("seen").any() and occluded.column("seen_1").all()
    assert not occluded.column("inside").any()  # the hidden LED is in no sphere the controller knows of
    moved = occluded.column("y")[-1] - occluded.column("y")[0]
    assert moved == pytest.approx(400.0 * (0.26 - 0.3) / 800.0, abs=2e-4)  # K_o (d − r) / (K_e + K_o)
    seen_all = simulate("fig9", {k: v for k, v in OCCLUDED.items() if k != "sensor.camera"})
    assert abs(seen_all.column("y")[-1] - occluded.column("y")[-1]) > 0.01  # without the camera both push


def _led_force_when_hidden(hold: float) -> tuple[float, float]:
    """The second object sweeps across the camera's line to the LED (outside the sphere, it pushes
    nothing itself): |F_o| at the first step the LED is hidden, and ``hold`` + 20 ms later."""
    sweep = {"motion": "path", "waypoints": [[-1.0, 0.6], [1.0, 0.6]], "speed": 1.0, "loop": False, "radius": 0.1}
    overrides = {
        "objects": [sweep],
        "object.position": [0.0, 0.2],
        "sensor.camera": [0.0, 1.0],
        "sensor.hold": hold,
    }
    sim = build_simulation(preset.load("fig9", overrides).cases[0])
    samples = [sim.step() for _ in range(int(1.4 / sim.dt))]
    first = next(i for i, s in enumerate(samples) if not s.seen)
    assert samples[first].objects[0].seen and not samples[first].objects[0].inside
    later = first + int(round((hold + 0.02) / sim.dt))
    assert not samples[later].seen
    return math.hypot(*samples[first].f_virtual), math.hypot(*samples[later].f_virtual)


def test_a_hidden_object_contributes_nothing_after_the_hold():
    at_once, later = _led_force_when_hidden(0.0)
    assert at_once == 0.0 and later == 0.0
    held, after = _led_force_when_hidden(0.05)
    assert held > 1.0 and after == 0.0  # held: the LED's last measurement still pushes, then nothing


def test_the_arm_hides_an_led_behind_it_when_it_is_an_occluder(simulate):
    # The camera at X(0) + (−0.8, −0.2) looks at the LED at X(0) + (0, 0.2) through the base (X(0) = (0.4, 0)).
    base = {"object.position": [0.0, 0.2], "sensor.camera": [-0.8, -0.2], "duration": 1.0}
    seen = simulate("fig9", base)
    hidden = simulate("fig9", {**base, "sensor.occluders": ["objects", "arm"]})
    assert seen.column("seen").all() and np.max(np.abs(seen.column("fo_y"))) > 1.0
    assert not hidden.column("seen").any() and not hidden.column("fo_y").any()
    assert np.max(np.abs(hidden.column("y") - hidden.column("y")[0])) < 1e-9  # nothing pushes: the arm stays


@pytest.mark.parametrize(
    "key, value",
    [("sensor.occluders", ["walls"]), ("sensor.camera", [0.0]), ("sensor.hold", -1.0), ("sensor.arm_radius", 2.0)],
)
def test_a_bad_line_of_sight_key_is_one_line_naming_it(key, value):
    with pytest.raises(PresetError) as err:
        preset.load("fig9", {key: value})
    assert str(err.value).startswith(f"fig9.toml: {key}: ") and "\n" not in str(err.value)
