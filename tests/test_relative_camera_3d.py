"""A relative camera (``sensor.measures = "relative"``: X_r = X_o − X seen directly) on the Panda, on
the pure Python step: the 3-axis reading is the planar one (eqs. 6-9 with X_r, Ẋ_r, Ẍ_r as measured).
At rest before a fixed LED both cameras see the same X_r, so the relative camera settles where the
object camera does, at eq. 8's static balance K_e dX = K_o (X_r − r a); and the stepped run of a late
relative camera equals the compiled whole-run loop's (which takes the delay in) to 1e-9."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from vbic_demo.physics.robot import Robot
from vbic_demo.run import compiled_run, runner
from vbic_demo.run.compiled_step import KERNEL_ENV
from vbic_demo.run.factory import build_simulation
from vbic_demo.scenario import preset

import reference as ref

LATENCY = 0.01  # s: ten control periods late, so the law reads a RelativeState (not a frame closed at once)
LED = (0.03, 0.04, -0.1)  # m from X_d = X(0): inside the Panda presets' sphere (r = 0.2 m)


@pytest.fixture(scope="module")
def panda():
    return Robot("panda")


def _case(measures: str, **more):
    changes = {"sensor.measures": measures, "sensor.latency": LATENCY, **more}
    return preset.load("panda_z", changes).cases[0]


def _run(case, robot, pure: bool, monkeypatch):
    """The case's run: stepped through ``Simulation.step`` in Python (``pure``), else compiled."""
    with monkeypatch.context() as patch, warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        if pure:
            patch.setenv(KERNEL_ENV, "1")
        return runner.run_case(case, robot=robot, compiled=not pure)


def test_a_relative_camera_on_the_panda_settles_at_the_object_cameras_static_balance(panda, monkeypatch):
    fixed = {"object": {"motion": "step", "position": list(LED)}, "duration": 2.5}
    params = preset.load("panda_z").cases[0].params
    k_e, k_o, r = np.diag(params.endpoint.K), np.diag(params.virtual.K), params.virtual.r
    expected = ref.several_static_balance(k_e, k_o, r, [np.array(LED)], "sum")
    assert np.linalg.norm(expected) > 0.01  # the LED pushes the hand by more than 1 cm
    rests = {}
    for measures in ("relative", "object"):
        result = _run(_case(measures, **fixed), panda, pure=True, monkeypatch=monkeypatch)
        rests[measures] = np.array([result.column(a)[-1] - result.column(a)[0] for a in "xyz"])
        assert result.column("inside")[-1]
    np.testing.assert_allclose(rests["relative"], expected, atol=1e-4)
    np.testing.assert_allclose(rests["object"], expected, atol=1e-4)


def test_the_stepped_relative_camera_on_the_panda_equals_the_compiled_loop(panda, monkeypatch):
    case = _case("relative", duration=1.0)  # the LED rises into the sphere at t ≈ 0.58 s
    assert compiled_run.why_not(build_simulation(case)) is None
    fast = _run(case, panda, pure=False, monkeypatch=monkeypatch)
    stepped = _run(case, panda, pure=True, monkeypatch=monkeypatch)
    assert stepped.column("inside").any()
    scale = np.maximum(1.0, np.abs(stepped.data).max(axis=0))
    np.testing.assert_allclose(fast.data / scale, stepped.data / scale, rtol=0, atol=1e-9)
    assert np.array_equal(fast.column("inside"), stepped.column("inside"))
