"""A live tab's steps in compiled calls (run/compiled_window.py) against ``Simulation.step`` one at a time:
the same arm, X_v and samples to 1e-12 over quanta of every size, through drags, parameter swaps and the
readings the loop covers; the same error at the same step where a run blows up; the stepped path for what
a live sample needs and the loop cannot give; and the physics it runs (eq. 14's static balance)."""

from __future__ import annotations

import os
import warnings

import numpy as np
import pytest

from vbic_demo.run import compiled_window
from vbic_demo.run.factory import build_simulation
from vbic_demo.scenario import preset
from vbic_demo.scenario.motions import Oscillate
from vbic_demo.scenario.objects import DraggedObject
from vbic_demo.scenario.sensor import PerfectSensor
from vbic_demo.web.live.live_physics import LivePhysics
from vbic_demo.web.panel.motion_modes import Delayed, make_motion


@pytest.fixture(autouse=True, scope="module")
def _loop_ready():
    """The loop is in the compile cache (conftest's session start compiles it): the window steps live, or the
    module fails (a skip would hide a loop that did not compile)."""
    assert compiled_window.ready(), "the whole-run loop is not in the compile cache"


class _Stepped:
    """A window that never fits: the LivePhysics steps with ``Simulation.step``, as before the window."""

    def fits(self, sim) -> bool:
        return False


def _pair(case):
    """Two LivePhysics of ``case``: the window's and the stepped one."""
    fast, slow = LivePhysics(build_simulation(case)), LivePhysics(build_simulation(case))
    slow.window = _Stepped()
    return fast, slow


SIZES = (10, 1, 7, 13, 64, 3, 10, 10, 40, 2)  # steps per call: a quantum, a fresh request's, a catch-up's


def _run_both(fast, slow, rounds: int, between=None) -> int:
    """Both advanced by the same steps (``SIZES`` in turn); ``between(k, live)`` may change either between
    calls; every sample and the state held equal to 1e-12. Returns the steps the window ran."""
    assert fast.window.fits(fast.sim)
    for k in range(rounds):
        if between is not None:
            between(k, fast)
            between(k, slow)
        n = SIZES[k % len(SIZES)]
        assert fast._run(n) == slow._run(n) == n
        for a, b in zip((*fast.pending, fast.last), (*slow.pending, slow.last), strict=True):
            assert a.t == b.t and a.inside == b.inside and a.near_singular == b.near_singular
            for name in ("x_ee_world", "x_obj_world", "x_ideal_world", "f_virtual", "q", "mo_diag", "bo_diag"):
                np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=0, atol=1e-12, err_msg=name)
            np.testing.assert_allclose(a.ko_diag, b.ko_diag, rtol=1e-12, atol=1e-9)  # (K_o reaches 1e4 N/m)
            np.testing.assert_allclose(a.x_obj_seen_world, b.x_obj_seen_world, rtol=0, atol=1e-12)
        fast.pending.clear()
        slow.pending.clear()
    a, b = fast.sim, slow.sim
    assert (a.steps, a.t, a.near_singular_steps) == (b.steps, b.t, b.near_singular_steps)
    np.testing.assert_allclose(a.joints.q, b.joints.q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.joints.v, b.joints.v, rtol=0, atol=1e-11)
    np.testing.assert_allclose(a.ideal.x + a.ideal.xdot, b.ideal.x + b.ideal.xdot, rtol=0, atol=1e-12)
    return a.steps


@pytest.mark.parametrize(
    ("name", "number", "overrides"),
    [
        ("fig4", 0, {}),
        ("fig4", 2, {"virtual.kinematics": "exact"}),
        ("fig5_exact", 0, {}),
        ("fig9", 0, {}),  # kobelco3: joint friction, 3 plant substeps a step
        ("compare-fig4", 1, {}),  # APF
        ("compare-fig4", 2, {}),  # CBF
        ("fig4", 0, {"virtual.adaptive": {"zeta": [1.0, 1.0], "omega_n": [10.0, 10.0], "M_max": [1.0, 1.0]}}),
        ("fig4", 1, {"virtual.injection": "literal"}),
        ("panda_z", 0, {}),  # the Panda: 3-D, gravity
    ],
)
def test_the_window_steps_a_live_tab_as_simulation_step_does(name, number, overrides):
    """1,280 steps in calls of 1 to 64 steps (a quantum, a fresh request, a catch-up; past several multiples
    of 64, where both check the joint speeds): every sample the tab gets and the state equal."""
    fast, slow = _pair(preset.load(name, overrides).cases[number])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        assert _run_both(fast, slow, 80) == 8 * sum(SIZES)


def test_drags_new_parameters_and_motions_between_calls_reach_both_paths_alike():
    """The LED dragged (its filter stepped by the window's object states as by each step), the parameters
    swapped between calls (the window repacks them), then the panel's oscillation started mid-run (a
    ``Delayed`` motion, its states computed ahead): both paths stay equal."""
    case = preset.load("fig4").cases[0]
    fast, slow = _pair(case)
    stiffer = preset.load("fig4", {"virtual.K": [[90.0, 0.0], [0.0, 70.0]]}).cases[0].params
    x0 = fast.sim.x0_world

    def between(k, live):
        if k == 0:
            live.sim.motion = DraggedObject((x0[0] + 0.3, x0[1]))
        elif k % 5 == 0 and k < 45:
            live.sim.motion.target = (x0[0] + 0.05 * (k % 3), x0[1] + 0.02 * (k % 4))
        if k == 30:
            live.sim.params = stiffer
        if k == 45:
            swing = Oscillate(center=np.array([0.1, 0.0]), amplitude=0.2, period=1.5, direction=np.array([1.0, 0.3]))
            live.sim.motion = make_motion("oscillate", swing, x0, live.sim.t)

    _run_both(fast, slow, 90, between)
    assert fast.sim.params is stiffer and isinstance(fast.sim.motion, Delayed)


def test_a_blow_up_pauses_both_paths_at_the_same_step_with_the_same_reason():
    """B_o = −200 N s/m makes B_e + B_o < 0 inside the sphere (eq. 14: a negative damping): the window stops
    before the step the stepped path raises at, which then says why; both tabs pause there."""
    case = preset.load("fig4", {"virtual.B": [[-200.0, 0.0], [0.0, -200.0]]}).cases[0]
    fast, slow = _pair(case)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        for _ in range(400):
            fast._run(10)
            slow._run(10)
            if slow.error:
                break
    assert slow.error and fast.error == slow.error
    assert fast.sim.t == slow.sim.t


def test_what_a_live_sample_needs_and_the_loop_cannot_give_is_stepped():
    """A camera (its frames depend on its own state), objects 1 … n (their forces), a line of sight, link
    spheres (their forces for the scene), contact: the window does not fit, ``Simulation.step`` runs."""
    window = compiled_window.CompiledWindow()
    assert window.fits(build_simulation(preset.load("fig4").cases[0]))
    for name in ("fig9_camera", "two-objects", "occlusion", "whole-arm", "contact"):
        for case in preset.load(name).cases:
            sim = build_simulation(case)
            plain = sim.sensor.__class__ is PerfectSensor and not sim.objects and sim.sight is None
            plain = plain and not case.params.whole_arm.enabled and not sim.contact.enabled
            assert window.fits(sim) is plain, (name, case.label)


def test_a_live_step_response_settles_at_eq14s_static_balance():
    """Fig. 5 at φ = 0 (the LED 0.15 m ahead along x), stepped live by the window for 3 s: the end-point
    settles where K_e x = K_o (X_r − r) with X_r = 0.15 − x, x = −0.15 K_o / (K_e + K_o) (eq. 14)."""
    live = LivePhysics(build_simulation(preset.load("fig5").cases[2]))
    assert live.window.fits(live.sim)
    for _ in range(300):
        live._run(10)
    x = np.array(live.last.x_ee_world) - live.sim.x0_world
    assert x[0] == pytest.approx(-0.15 * 50.0 / (100.0 + 50.0), abs=1e-4)
    assert abs(x[1]) < 1e-9


def test_without_the_loop_in_the_cache_a_tab_steps_one_at_a_time_until_it_is_there(monkeypatch, tmp_path):
    """A first launch (the loop not compiled yet): the window does not fit and ``Simulation.step`` runs the
    tab; once the cache has the loop (the figure pool compiles it), the next look finds it and it fits."""
    monkeypatch.setattr(compiled_window, "_READY", compiled_window._Ready())
    tests_cache = os.environ["NUMBA_CACHE_DIR"]  # (conftest's, which has it)
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))  # (an empty cache: no stamp)
    live = LivePhysics(build_simulation(preset.load("fig4").cases[0]))
    assert not compiled_window.compiled() and not live.window.fits(live.sim)
    live._run(10)
    assert live.sim.steps == 10 and live.last is not None
    monkeypatch.setenv("NUMBA_CACHE_DIR", tests_cache)
    assert not live.window.fits(live.sim), "looked again before READY_EVERY"
    compiled_window._READY.looked -= compiled_window.READY_EVERY
    assert live.window.fits(live.sim)
