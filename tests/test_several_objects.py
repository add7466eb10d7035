"""Several objects (``[[objects]]``, ``[virtual] combine``): eqs. 6-8 per object, joined by a sum or by
the nearest object, against balances and integrations written independently in ``reference``."""

import numpy as np
import pytest

from vbic_demo.exceptions import PresetError
from vbic_demo.physics import several
from vbic_demo.physics.task_law import task_acceleration
from vbic_demo.run import runner
from vbic_demo.run.factory import build_simulation, object_track
from vbic_demo.scenario import preset
from vbic_demo.scenario.motions import Step
from vbic_demo.scenario.object_set import ExtraObject
from vbic_demo.scenario.objects import ObjectState
from vbic_demo.scenario.vision import SensorSpec
from vbic_demo.web.live.commands import AddObject, SetSensor
from vbic_demo.web.live.live_physics import LivePhysics

import reference as ref

# Fig. 9's DD arm, case 0 (M_e 25 kg, B_e 200, K_e 400; r 0.3 m, M_o 4 kg, B_o 20, K_o 400), LED 0 at (0, 0.15)
# from X(0), a second object at (0.28, 0): both inside the sphere at X(0).
LED0, LED1 = (0.0, 0.15), (0.28, 0.0)
TWO = {"objects": [{"motion": "step", "position": list(LED1)}], "object.position": list(LED0), "duration": 4.0}


def _rest(result) -> np.ndarray:
    """dX = X − X(0) at the run's end (the arm has settled: ζ ≈ 1, ω ≈ 6 rad/s, 4 s)."""
    return np.array([result.column("x")[-1] - result.column("x")[0], result.column("y")[-1] - result.column("y")[0]])


@pytest.mark.parametrize("combine", ["sum", "nearest"])
def test_two_objects_settle_at_the_balance_of_their_virtual_springs(simulate, combine):
    result = simulate("fig9", {**TWO, "virtual.combine": combine})
    expected = ref.several_static_balance((400.0, 400.0), (400.0, 400.0), 0.3, [LED0, LED1], combine)
    assert np.max(np.abs(_rest(result) - expected)) < 2e-4  # m
    if combine == "nearest":  # only LED 0 (the nearer) pushes: the one-object balance K_o(d − r)/(K_e + K_o)
        np.testing.assert_allclose(expected, (0.0, 400.0 * (0.15 - 0.3) / 800.0), atol=1e-12)
    else:  # the second object pushes too: the sum's balance is elsewhere, off the y axis
        assert expected[0] < -0.005
    fo = np.array([result.column("fo_x")[-1], result.column("fo_y")[-1]])
    np.testing.assert_allclose(fo, 400.0 * _rest(result), atol=0.1)  # at rest eq. 9: F_o = K_e dX (total)


def test_the_arm_follows_eq9_with_two_objects_integrated_independently(simulate):
    result = simulate("fig9", {**TWO, "virtual.combine": "sum"})
    t_ref, x_ref = ref.eq9_several_rk4(
        4.0, [LED0, LED1], (25.0, 25.0), (200.0, 200.0), (400.0, 400.0), 0.3, (4.0, 4.0), (20.0,) * 2, (400.0,) * 2
    )
    t = result.column("t")
    peak = float(np.max(np.abs(x_ref)))
    assert peak > 0.02
    for i, axis in enumerate("xy"):
        moved = result.column(axis) - result.column(axis)[0]
        assert np.max(np.abs(moved - np.interp(t, t_ref, x_ref[:, i]))) < 0.02 * peak
        ideal = result.column(f"{axis}v") - result.column(axis)[0]  # X_v by the same rule
        assert np.max(np.abs(ideal - np.interp(t, t_ref, x_ref[:, i]))) < 0.02 * peak


def test_an_object_outside_the_sphere_changes_nothing_and_the_compiled_step_agrees(simulate):
    far = {"objects": [{"motion": "step", "position": [3.0, 3.0]}]}
    alone, with_far = simulate("fig9"), simulate("fig9", far)
    for name in ("x", "y", "xv", "yv", "fo_x", "fo_y", "inside"):
        np.testing.assert_allclose(with_far.column(name), alone.column(name), rtol=0, atol=1e-9)
    assert not with_far.column("inside_1").any() and with_far.column("seen_1").all()


def _state(p, v=(0.0, 0.0), a=(0.0, 0.0)):
    return ObjectState(tuple(p), tuple(v), tuple(a))


def test_without_virtual_inertia_the_sum_is_the_superposition_of_single_object_laws():
    params = preset.load("fig9", {"virtual.M": [0.0, 0.0]}).cases[0].params
    x, xdot, xd = (0.4, 0.0), (0.05, -0.1), (0.4, 0.0)
    objs = (_state((0.4, 0.15), (0.1, 0.0)), _state((0.62, 0.05), (0.0, -0.2)))
    both = several.combined(x, xdot, xd, objs, params, (0.0, 0.0))
    singles = [task_acceleration(x, xdot, xd, o, params) for o in objs]
    np.testing.assert_allclose(both.f_virtual, np.add(singles[0].f_virtual, singles[1].f_virtual), atol=1e-12)
    np.testing.assert_allclose(both.forces, [s.f_virtual for s in singles], atol=1e-12)
    # eq. 9: M_e Ẍ = −B_e Ẋ − K_e dX + F_o; with M_e = 25, B_e = 200, K_e = 400, dX = 0
    np.testing.assert_allclose(both.xddot, (np.array(both.f_virtual) - 200.0 * np.array(xdot)) / 25.0, atol=1e-12)


def test_with_virtual_inertia_the_summed_loop_closes_eq9_per_object():
    params = preset.load("fig9").cases[0].params  # M_o = 4 kg, B_o = 20 N s/m
    x, xdot, xd = (0.4, 0.0), (0.05, -0.1), (0.4, 0.0)
    objs = (_state((0.4, 0.15), (0.1, 0.0), (1.0, 0.0)), _state((0.62, 0.05), (0.0, -0.2), (0.0, 2.0)))
    out = several.combined(x, xdot, xd, objs, params, (0.0, 0.0))
    xddot = np.array(out.xddot)
    for obj, force in zip(objs, out.forces):  # F_o,k = M_o (Ẍ_o,k − Ẍ) + B_o (Ẋ_o,k − Ẋ) + K_o dX_o,k
        x_r = np.subtract(obj.position, x)
        dx_o = x_r - 0.3 * x_r / np.linalg.norm(x_r)
        expect = 4.0 * (np.array(obj.acceleration) - xddot) + 20.0 * np.subtract(obj.velocity, xdot) + 400.0 * dx_o
        np.testing.assert_allclose(force, expect, atol=1e-9)
    np.testing.assert_allclose(25.0 * xddot, -200.0 * np.array(xdot) + np.sum(out.forces, axis=0), atol=1e-9)


def test_nearest_is_the_single_object_law_of_the_nearer_object():
    params = preset.load("fig9", {"virtual.combine": "nearest"}).cases[0].params
    x, xdot, xd = (0.4, 0.0), (0.05, -0.1), (0.4, 0.0)
    near, far = _state((0.4, 0.12), (0.1, 0.0), (1.0, 0.0)), _state((0.62, 0.05))
    out = several.combined(x, xdot, xd, (far, near), params, (0.0, 0.0))
    single = task_acceleration(x, xdot, xd, near, params)
    assert out.xddot == single.xddot and out.f_virtual == single.f_virtual
    assert out.forces == ((0.0, 0.0), single.f_virtual)


def test_the_csv_gains_the_object_columns_only_with_several_objects(simulate):
    result = simulate("fig9", TWO)
    header = runner.csv_header([result])
    assert header[-5:] == ("seen", "xo_1", "yo_1", "inside_1", "seen_1")
    x0 = result.column("x")[0], result.column("y")[0]
    np.testing.assert_allclose(result.column("xo_1")[-1], x0[0] + LED1[0], atol=1e-3)  # X(0) + position
    assert result.column("inside_1").all() and result.column("inside").all()
    assert "seen" not in runner.csv_header([simulate("fig9")])


def test_the_space_arm_settles_at_the_balance_of_two_objects():
    objects = [{"motion": "step", "position": [0.05, 0.1, 0.0]}]
    case = preset.load("panda_side", {"objects": objects, "duration": 4.0}).cases[0]
    result = runner.run_case(case)
    moved = [result.column(a)[-1] - result.column(a)[0] for a in "xyz"]
    leds = [np.array([0.0, 0.1, 0.0]), np.array([0.05, 0.1, 0.0])]  # LED 0 ends 0.1 m along y (its path)
    expected = ref.several_static_balance((100.0,) * 3, (100.0,) * 3, 0.2, leds, "sum", guess=(0.0, -0.05, 0.0))
    assert np.max(np.abs(np.array(moved) - expected)) < 1e-3


@pytest.mark.parametrize(
    "overrides, key",
    [
        ({"objects": [{"motion": "step", "position": [0.1, 0.0], "radius": 0.0}]}, "objects[0].radius"),
        ({"objects": [{"motion": "step", "position": [0.1, 0.0], "colour": 1}]}, "objects[0].colour"),
        ({"objects": [{"position": [0.1, 0.0]}]}, "objects[0].motion"),
        ({"objects": [{"motion": "step", "position": [0.1]}]}, "objects[0].position"),
        ({"objects": {"motion": "step"}}, "objects"),
        ({"virtual.combine": "max"}, "virtual.combine"),
        ({"objects": [{"motion": "step", "position": [0.1, 0.0]}], "law.kind": "apf"}, "objects"),
    ],
)
def test_a_bad_objects_entry_is_one_line_naming_the_key(overrides, key):
    with pytest.raises(PresetError) as err:
        preset.load("fig9", overrides)
    message = str(err.value)
    assert message.startswith(f"fig9.toml: {key}: ") and "\n" not in message


def test_each_object_has_its_own_sensor_state():
    overrides = {**TWO, "sensor.noise": 0.003, "sensor.rate": 50.0}
    sim = build_simulation(preset.load("fig9", overrides).cases[0])
    assert sim.objects[0].sensor is not sim.sensor
    samples = [sim.step() for _ in range(40)]
    err0 = [s.x_obj_seen_world[0] - s.x_obj_world[0] for s in samples]
    err1 = [s.objects[0].seen_position[0] - s.objects[0].position[0] for s in samples]
    assert max(map(abs, err0 + err1)) <= 0.003 + 1e-12 and err0 != err1  # same device, independent noise


def test_a_sensor_swapped_live_measures_every_object_and_one_added_after_it():
    # the app's Vision sensor folder sends one sensor (``SetSensor``): each object gets its own of that
    # device (seed + k); an object added later too. 50 Hz frames, ±3 mm: a frame held 1/50 s, noisy.
    case = preset.load("fig9", TWO).cases[0]
    live = LivePhysics(build_simulation(case))
    spec = SensorSpec(rate=50.0, noise=0.003, seed=4)
    live.apply(SetSensor(spec.build(case.dt)))
    x0 = live.sim.x0_world
    live.apply(AddObject(object_track(case, x0, 2, ExtraObject(Step(position=(-0.2, 0.1))))))
    assert [t.sensor.spec.seed for t in live.sim.objects] == [5, 6]  # the swapped device's, seed + k
    samples = [live.sim.step() for _ in range(200)]  # 0.52 s: 26 frames of each object
    for k in range(2):
        errors = [np.subtract(s.objects[k].seen_position, s.objects[k].position) for s in samples]
        assert np.max(np.abs(errors)) <= 0.003 + 1e-12 and np.max(np.abs(errors)) > 0.0015
        changes = sum(not np.array_equal(a, b) for a, b in zip(errors, errors[1:]))
        assert changes <= 26  # one new reading per frame (the object is at rest): held in between


def test_adaptive_mode_gives_each_object_the_impedance_of_its_own_depth(simulate):
    # Fig. 6's adaptive law (M_e = 1 kg, K_e = 100 N/m, ζ = 1, ω_n = 10 rad/s, M_max = 1.5 kg, r = 0.3 m),
    # two fixed objects at different depths: eqs. 22-23 per object, K_o,k = ω_n² (M_e + depth_k / r M_max)
    # − K_e = 500 N/m² · depth_k, and at rest K_e dX = Σ_k K_o,k dX_o,k (eq. 9 with every rate zero)
    leds = [np.array((0.0, 0.15)), np.array((0.2, 0.0))]
    overrides = {
        "object": {"motion": "step", "position": list(leds[0])},
        "objects": [{"motion": "step", "position": list(leds[1])}],
        "virtual.adaptive.M_max": [1.5, 1.5],
        "duration": 3.0,
    }
    run = simulate("fig6", overrides)

    def balance(depth_of):
        def g(dx):
            push = np.zeros(2)
            for k, led in enumerate(leds):
                x_r = led - dx
                rho = float(np.linalg.norm(x_r))
                push += 500.0 * depth_of(k, rho) * (x_r - 0.3 * x_r / rho)
            return 100.0 * dx - push

        return ref.newton(g, np.zeros(2), 80)

    own = balance(lambda k, rho: 0.3 - rho)
    assert np.max(np.abs(_rest(run) - own)) < 2e-4  # m
    shared = balance(lambda k, rho: 0.3 - float(np.linalg.norm(leds[0] - own)))  # object 0's depth for both
    assert np.max(np.abs(shared - own)) > 2e-3  # (the depths matter: the test tells them apart)
    depths = [0.3 - float(np.linalg.norm(led - own)) for led in leds]
    assert run.column("ko_x")[-1] == pytest.approx(500.0 * sum(depths), rel=1e-3)  # the superposed K_o,k


def test_nearest_without_a_smooth_balance_holds_the_arm_equidistant_from_both(simulate):
    # two-objects (K_e = K_o = 100 N/m, r = 0.3 m), LEDs at +0.15 and −0.2 m along y. LED 0 alone would
    # hold the arm at K_o (0.15 − 0.3) / (K_e + K_o) = −75 mm, where LED 1 is the nearer; LED 1 alone
    # at +50 mm, where LED 0 is: neither balance stands. Each pushes the arm towards the other's side,
    # so it slides onto |X − X_o,0| = |X − X_o,1|, dy = (0.15 − 0.2) / 2, and F_o switches between them.
    run = simulate("two-objects", {"virtual.combine": "nearest"})
    late = run.column("t") > 4.0
    dy = run.column("y")[late] - run.column("y")[0]
    assert np.max(np.abs(dy - (0.15 - 0.2) / 2.0)) < 3e-4  # m
    fo = run.column("fo_y")[late]
    assert fo.min() < -5.0 and fo.max() > 5.0  # each LED by turns, pushing its own way
    assert float(np.mean(fo)) == pytest.approx(100.0 * float(np.mean(dy)), abs=0.1)  # on average K_e dX
