"""Whole runs in one compiled loop (run/compiled_run.py, physics/run_kernel.py) against the stepped run
(``Simulation.step`` per step, through Pinocchio): the same CSV numbers to 1e-12 for every shipped case
the loop covers, the same error at the same step where a run blows up, the fallback named for the rest;
and an independent check of the physics the loop computes (eq. 14's static balance and poles)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from vbic_demo.exceptions import DivergenceError
from vbic_demo.physics.robot import Robot
from vbic_demo.run import compiled_run, runner
from vbic_demo.run.factory import build_simulation
from vbic_demo.scenario import preset
from vbic_demo.scenario.resources import preset_names

import reference

COVERED = ("fig4", "fig5", "fig5_exact", "fig6", "fig9", "fig10", "compare-fig4", "compare-fig9", "two-objects")
COVERED += ("fig9_camera", "camera_latency", "occlusion", "sensors", "whole-arm")
COVERED += ("panda_rotated", "panda_side", "panda_z", "contact")


def _both_ways(case, robot=None):
    """The case run compiled and stepped (``compiled=False``), equal to 1e-12 of each column's largest value
    (forces reach ~100 N); (compiled, stepped)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        fast = runner.run_case(case, robot=robot)
        stepped = runner.run_case(case, robot=robot, compiled=False)
    assert fast.columns == stepped.columns
    scale = np.maximum(1.0, np.abs(stepped.data).max(axis=0))
    np.testing.assert_allclose(fast.data / scale, stepped.data / scale, rtol=0, atol=1e-12)
    return fast, stepped


def _covered_cases():
    """Every shipped case the compiled loop runs (``why_not`` None), named preset-case."""
    for name in preset_names():
        for i, case in enumerate(preset.load(name).cases):
            if compiled_run.why_not(build_simulation(case)) is None:
                yield pytest.param(case, id=f"{name}-{i}")


@pytest.mark.parametrize("case", list(_covered_cases()))
def test_the_compiled_run_equals_the_stepped_run(case):
    robot = Robot(case.robot)
    fast, stepped = _both_ways(case, robot=robot)
    assert fast.near_singular_steps == stepped.near_singular_steps
    assert np.array_equal(fast.column("inside"), stepped.column("inside"))


def test_the_shipped_figures_run_compiled_and_the_rest_say_why_not():
    reasons = {}
    for name in preset_names():
        for case in preset.load(name).cases:
            reasons.setdefault(name, set()).add(compiled_run.why_not(build_simulation(case)))
    for name in COVERED:
        assert reasons[name] == {None}, (name, reasons[name])
    filtered = preset.load("camera_latency", {"sensor.estimator": "filter"}).cases[1]  # (rates from X_r's frames)
    assert compiled_run.why_not(build_simulation(filtered)) == "a camera that sees X_r (measures = 'relative')"


@pytest.mark.parametrize(
    ("name", "number", "more"),
    [
        ("fig4", 0, {}),
        ("camera_latency", 2, {}),
        ("camera_latency", 2, {"sensor.rate": 40.0, "sensor.dropout": 0.2, "sensor.noise": 0.002}),
        ("two-objects", 0, {}),
    ],
    ids=["fig4", "late-camera", "late-lossy-40Hz-camera", "two-objects"],
)
def test_a_blow_up_stops_the_loop_at_the_stepped_runs_step(name, number, more):
    """B_o = −200 N s/m makes B_e + B_o < 0 inside the sphere (eq. 14: a negative damping): both paths
    raise the same DivergenceError at the same time (a late camera's frames, a lossy camera at its own
    rate, two objects' summed law)."""
    case = preset.load(name, {"virtual.B": [[-200.0, 0.0], [0.0, -200.0]], **more}).cases[number]
    errors = []
    for compiled in (True, False):
        with warnings.catch_warnings(), pytest.raises(DivergenceError) as caught:
            warnings.simplefilter("ignore", RuntimeWarning)
            runner.run_case(case, compiled=compiled)
        errors.append(str(caught.value))
    assert errors[0] == errors[1]


def test_a_compiled_step_response_follows_eq9_and_settles_where_eq14_says():
    """Fig. 5 at φ = 0 (the LED 0.15 m ahead along x from t = 0), run by the compiled loop: X − X(0) follows
    eq. 9 integrated on its own (``reference.eq9_task_rk4``, within 1 mm), and settles at eq. 14's static
    balance inside the sphere, K_e x = K_o (X_r − r) with X_r = 0.15 − x: x = −0.15 K_o / (K_e + K_o)."""
    case = preset.load("fig5").cases[2]
    assert compiled_run.why_not(build_simulation(case)) is None
    result = runner.run_case(case)
    dx = np.stack([result.column("x") - result.column("x")[0], result.column("y") - result.column("y")[0]], axis=1)
    obj = lambda t: ((0.15, 0.0), (0.0, 0.0), (0.0, 0.0))  # noqa: E731
    t_ref, x_ref = reference.eq9_task_rk4(
        3.0,
        obj,
        (1.0, 1.0),
        (20.0, 20.0),
        (100.0, 100.0),
        0.3,
        reference.constant((0.5, 0.5), (10.0, 10.0), (50.0, 50.0)),
    )
    t = result.column("t")
    expected = np.stack([np.interp(t, t_ref, x_ref[:, i]) for i in range(2)], axis=1)
    assert np.max(np.abs(dx - expected)) < 1e-3
    assert dx[-1, 0] == pytest.approx(-0.15 * 50.0 / (100.0 + 50.0), abs=1e-4)
    assert abs(dx[-1, 1]) < 1e-9


@pytest.mark.parametrize(
    "overrides",
    [
        {"virtual.combine": "nearest"},
        {"virtual.kinematics": "exact", "virtual.injection": "literal"},
        {"virtual.adaptive": {"zeta": [1.0, 1.0], "omega_n": [10.0, 10.0], "M_max": [1.0, 1.0]}},
        {"virtual.phi_deg": 40.0, "virtual.M": [[0.6, 0.1], [0.1, 0.4]]},
    ],
    ids=["nearest", "exact-literal", "adaptive", "rotated"],
)
def test_two_objects_run_compiled_as_stepped_under_each_reading(overrides):
    """Both LEDs inside the sphere at once (``several_kernel``'s summed loop) under the readings the preset
    does not choose: the compiled run equals the stepped one (``several``'s numpy form) to 1e-12."""
    case = preset.load("two-objects", overrides).cases[0]
    assert compiled_run.why_not(build_simulation(case)) is None
    fast, stepped = _both_ways(case)
    both = (stepped.column("inside") > 0) & (stepped.column("inside_1") > 0)
    assert both.sum() > 1000  # (the summed loop ran)


@pytest.mark.parametrize(
    ("overrides", "number"),
    [
        ({"sensor.noise": 0.003}, 0),
        ({"sensor.noise": 0.003, "sensor.seed": 11}, 2),
        ({"sensor.noise": 0.001, "sensor.noise_per_m": 0.01}, 1),
        ({"sensor.rate": 60.0}, 2),
        ({"sensor.rate": 30.0, "sensor.dropout": 0.2, "sensor.noise": 0.003, "sensor.seed": 3}, 1),
        ({"sensor.time_of_flight": True, "sensor.rate": 50.0, "sensor.noise_per_m": 0.01}, 0),
    ],
    ids=["noisy-0ms", "noisy-50ms", "noise-per-m-20ms", "60Hz-50ms", "30Hz-lossy-noisy-20ms", "flight-50Hz"],
)
def test_a_noisy_relative_camera_runs_compiled_as_stepped(overrides, number):
    """A hand-eye camera with a seeded uniform error on X_r, its own frame rate, lost frames, a range-borne
    time of flight (which frame the law reads at each step, and each frame's error, worked out before the
    loop from the same Generator in the same order as the sensor's): the compiled run equals the stepped
    one to 1e-12; at 0 ms, a frame every step, the controller saw X_o off by at most the half-width, and
    by nearly all of it somewhere."""
    case = preset.load("camera_latency", overrides).cases[number]
    sim = build_simulation(case)
    assert compiled_run.why_not(sim) is None
    fast, stepped = _both_ways(case)
    if number == 0 and len(overrides) == 1:  # (at 0 ms, every step, the column shows X_o + this step's error)
        error = np.stack([fast.column(f"{a}o_meas") - fast.column(f"{a}o") for a in "xy"], axis=1)
        assert np.all(np.abs(error) <= sim.sensor.spec.noise + 1e-12)
        assert np.abs(error).max() > 0.9 * sim.sensor.spec.noise  # (3000 uniform draws reach the edge)


@pytest.mark.parametrize(
    "overrides",
    [{}, {"dt": 0.002, "contact.damping": 0.0}, {"contact.stiffness": 5.0e3, "endpoint.M": [0.3, 0.3]}],
    ids=["shipped", "two-plant-substeps-undamped", "soft-light"],
)
def test_a_contact_bump_runs_compiled_as_stepped(overrides):
    """Plain impedance against the ball (the contact preset's first case): the penalty contact's substeps,
    F_ext in eq. 9 and X_v, and Jᵀ F_c at each plant substep, compiled, equal the stepped run to 1e-12;
    the bump happens (|F_c| > 0) and F_c ≤ 2 k_c δ_max with δ_max ≤ the ball's 0.05 m travel past touch."""
    case = preset.load("contact", overrides).cases[0]
    assert compiled_run.why_not(build_simulation(case)) is None
    fast, stepped = _both_ways(case)
    peak = fast.column("f_contact").max()
    assert 0.0 < peak <= 2.0 * case.table("contact").stiffness * 0.05


@pytest.mark.parametrize(
    ("name", "overrides"),
    [
        ("two-objects", {"sensor.noise": 0.003}),
        ("two-objects", {"sensor.latency": 0.02, "sensor.rate": 100.0, "sensor.estimator": "filter"}),
        ("occlusion", {"sensor.noise": 0.002, "sensor.dropout": 0.1}),
    ],
    ids=["two-noisy", "two-late-filtered", "occlusion-lossy"],
)
def test_objects_each_seen_by_its_own_camera_run_compiled_as_stepped(name, overrides):
    """Objects 1 … n each behind its own object camera (its own seed: ``object_tracks.object_sensor``),
    frames taken before the loop as for object 0: the compiled run equals the stepped one to 1e-12, with
    object 1 inside the sphere (its camera's frames reached the law) for over 1000 steps."""
    case = preset.load(name, overrides).cases[0 if name == "two-objects" else 1]
    assert compiled_run.why_not(build_simulation(case)) is None
    fast, stepped = _both_ways(case)
    assert stepped.column("inside_1").sum() > 1000
