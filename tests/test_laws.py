"""The laws beside the paper's (``[law] kind``): Khatib's potential field and the barrier filter.

APF: U = ½ η (1/ρ − 1/ρ₀)², F = −∇U, checked by finite differences of U; at rest K_e dX = F(X),
solved again in ``tests/reference.py`` (Newton). CBF: h = |X − X_o|² − r_min² stays ≥ 0 (to the
integrator's step) on a run where the plain impedance lets the object pass through X(0), and the
filter returns the impedance's Ẍ untouched where ḧ + (α₁+α₂)ḣ + α₁α₂h ≥ 0 already holds.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from vbic_demo.exceptions import PresetError
from vbic_demo.physics import apf, cbf, planar_kernel
from vbic_demo.run import runner
from vbic_demo.run.factory import build_simulation
from vbic_demo.scenario import preset

import reference as ref

RNG = np.random.default_rng(31)


def _u(x, obj, eta, rho0):
    """U = ½ η (1/ρ − 1/ρ₀)² for ρ < ρ₀, written out here."""
    rho = math.dist(x, obj)
    return 0.5 * eta * (1.0 / rho - 1.0 / rho0) ** 2 if rho < rho0 else 0.0


@pytest.mark.parametrize("dim", [2, 3])
def test_apf_force_is_minus_the_gradient_of_u_by_finite_differences(dim):
    eta, rho0, h = 1.7, 0.3, 1e-6
    for _ in range(20):
        obj = RNG.uniform(-1, 1, dim)
        direction = RNG.normal(size=dim)
        x = obj + direction / np.linalg.norm(direction) * RNG.uniform(0.03, 0.29)
        assert apf.potential(x, obj, eta, rho0) == pytest.approx(_u(x, obj, eta, rho0), rel=1e-12)
        grad = np.array([(_u(x + e, obj, eta, rho0) - _u(x - e, obj, eta, rho0)) / (2 * h) for e in h * np.eye(dim)])
        force = np.array(apf.apf_force(x, obj, eta, rho0))
        assert force == pytest.approx(-grad, rel=1e-6, abs=1e-9 * np.max(np.abs(grad)))
        assert float(force @ (x - obj)) > 0.0  # away from the object


def test_apf_force_vanishes_beyond_rho0_and_is_continuous_there():
    obj = np.zeros(2)
    assert apf.apf_force((0.31, 0.0), obj, 2.0, 0.3) == (0.0, 0.0)
    inside = apf.apf_force((0.3 - 1e-9, 0.0), obj, 2.0, 0.3)
    assert abs(inside[0]) < 1e-6  # η (1/ρ − 1/ρ₀)/ρ² → 0 at ρ₀: no jump at the level set


def _settled(result) -> tuple[float, float]:
    x, y = result.column("x"), result.column("y")
    return x[-1] - x[0], y[-1] - y[0]


@pytest.mark.parametrize(
    "k_e, obj",
    [
        ([400.0, 400.0], [0.0, 0.2]),  # Fig. 9's LED along y
        ([[400.0, 0.0], [0.0, 250.0]], [0.12, 0.15]),  # anisotropic K_e, object off both axes
    ],
)
def test_apf_static_balance_is_k_e_dx_equals_f(simulate, k_e, obj):
    eta, rho0 = 1.875, 0.3
    overrides = {"law.kind": "apf", "law.eta": eta, "law.rho0": rho0, "endpoint.K": k_e, "object.position": obj}
    result = simulate("fig9", overrides, duration=10.0)
    k_matrix = np.diag(k_e) if np.ndim(k_e) == 1 else np.array(k_e)
    expected = ref.apf_static_balance(k_matrix, eta, rho0, obj)
    assert np.array(_settled(result)) == pytest.approx(expected, abs=2e-4)
    # and the balance holds in force: K_e dX = η (1/ρ − 1/ρ₀)/ρ³ (dX − X_o)
    p = expected - np.array(obj)
    rho = float(np.linalg.norm(p))
    assert k_matrix @ expected == pytest.approx(eta * (1 / rho - 1 / rho0) / rho**3 * p, rel=1e-9)


def test_apf_rho0_defaults_to_the_virtual_sphere():
    case = preset.load("fig9", {"law.kind": "apf"}).cases[0]
    assert case.params.law.rho0 == case.params.virtual.r == 0.3
    assert preset.load("fig9", {"law.rho0": 0.25}).cases[0].params.law.rho0 == 0.25


SWEEP_THROUGH = {  # Fig. 4's arm; the LED runs along x straight through X(0) and back
    "object.center": [0.0, 0.0],
    "object.amplitude": 0.4,
    "object.period": 4.0,
    "object.phase_deg": -90.0,  # from 0.4 m behind X(0), through it at t = 1 s, to 0.4 m ahead
    "duration": 4.0,
}


def _distance(result) -> np.ndarray:
    return np.hypot(result.column("x") - result.column("xo"), result.column("y") - result.column("yo"))


def test_cbf_keeps_h_nonnegative_where_the_plain_impedance_lets_the_object_through(simulate):
    r_min = 0.15
    no_sphere = {"virtual.K": [0.0, 0.0], "virtual.B": [0.0, 0.0], "virtual.M": [0.0, 0.0]}
    plain = simulate("fig4", {**SWEEP_THROUGH, **no_sphere})  # the end-point impedance alone
    assert np.min(_distance(plain)) < 0.01  # unfiltered, the LED passes (nearly) through the end-point
    filtered = simulate("fig4", {**SWEEP_THROUGH, "law.kind": "cbf", "law.r_min": r_min})
    distance = _distance(filtered)
    # h ≥ 0 to discretisation: |X − X_o| ≥ r_min less one control period of the relative motion
    t = filtered.column("t")
    rel_speed = np.max(np.abs(np.diff(distance)) / np.diff(t))
    assert np.min(distance) >= r_min - rel_speed * (t[1] - t[0])
    assert np.min(distance) < r_min + 0.005  # the barrier is reached, not avoided by luck


def test_cbf_bound_holds_in_3d(simulate):
    r_min = 0.1  # the LED rises through the Panda's tool point along z
    overrides = {"law.kind": "cbf", "law.r_min": r_min, "object.center": [0.0, 0.0, 0.0], "object.phase_deg": -90.0}
    result = simulate("panda_z", overrides, duration=2.0)
    gap = np.column_stack([result.column(a) - result.column(a + "o") for a in "xyz"])
    distance = np.linalg.norm(gap, axis=1)
    t = result.column("t")
    rel_speed = np.max(np.abs(np.diff(distance)) / np.diff(t))
    assert np.min(distance) >= r_min - rel_speed * (t[1] - t[0])  # h ≥ 0 to discretisation
    assert np.min(distance) < r_min + 0.005


def test_cbf_leaves_the_command_untouched_when_inactive():
    seen = set()
    for _ in range(200):
        a_imp = RNG.normal(size=2)
        p, pdot, acc = RNG.normal(size=2), RNG.normal(size=2), RNG.normal(size=2)
        r_min, a1, a2 = 0.2, 5.0, 8.0
        h = p @ p - r_min**2
        hdot = 2 * p @ pdot
        hddot = 2 * pdot @ pdot + 2 * p @ (a_imp - acc)
        out, active = cbf.filter_acceleration(a_imp, p, pdot, acc, r_min, a1, a2)
        if hddot + (a1 + a2) * hdot + a1 * a2 * h >= 0.0:
            assert not active and out is a_imp
        else:  # active: the condition met with equality, by the least change (along g = 2p)
            assert active
            hddot_new = 2 * pdot @ pdot + 2 * p @ (out - acc)
            assert hddot_new + (a1 + a2) * hdot + a1 * a2 * h == pytest.approx(0.0, abs=1e-9)
            change = out - a_imp
            assert change[0] * p[1] - change[1] * p[0] == pytest.approx(0.0, abs=1e-9)  # parallel to p
        seen.add(active)
    assert seen == {True, False}  # both branches met


def test_cbf_run_equals_the_plain_impedance_while_the_object_stays_away(simulate):
    far = {"object.position": [0.0, 0.9], "duration": 1.0, "endpoint.Xd": [0.0, 0.05]}  # X_d moves, LED far
    plain = simulate("fig9", far)
    filtered = simulate("fig9", {**far, "law.kind": "cbf", "law.r_min": 0.3})
    assert not np.any(filtered.column("inside"))
    assert filtered.column("y") == pytest.approx(plain.column("y"), abs=1e-12)
    assert np.ptp(plain.column("y")) > 0.04  # the arm did move (towards X_d)


@pytest.mark.parametrize("kind", ["apf", "cbf"])
def test_the_arm_realizes_each_law_as_x_v_integrates_it(simulate, kind):
    result = simulate("fig4", {"law.kind": kind, "law.eta": 0.2, "law.r_min": 0.2})
    error = np.hypot(result.column("x") - result.column("xv"), result.column("y") - result.column("yv"))
    assert np.max(error) < 5e-4  # eq. 3-5 realize the law's Ẍ*: arm and task-space X_v agree


@pytest.mark.parametrize("kind", ["vbic", "apf", "cbf"])
def test_every_law_takes_the_planar_compiled_step(kind):
    case = preset.load("fig4", {"law.kind": kind}).cases[0]
    sim = build_simulation(case)
    runs_compiled = sim.compiled is not None and sim.compiled.fits(sim)
    assert runs_compiled is planar_kernel.available()  # without numba: Python for every law


@pytest.mark.parametrize("kind", ["vbic", "apf", "cbf"])
def test_the_live_compiled_step_equals_the_python_step_under_each_law(kind):
    """The app's step (``compiled_step`` → ``planar_kernel``, the law in ``law_kernel`` or ``avoid_kernel``)
    against the pure Python step (the law in scalars), step by step, through the object's passes."""
    case = preset.load("fig4", {"law.kind": kind, "law.eta": 0.2, "law.r_min": 0.2}).cases[2]
    fast, pure = build_simulation(case), build_simulation(case)
    pure.compiled = None
    assert fast.compiled is not None and fast.compiled.fits(fast)
    met = set()
    for _ in range(2500):
        a, b = fast.step(), pure.step()
        assert a.x_ee_world == pytest.approx(b.x_ee_world, abs=1e-12)
        assert a.f_virtual == pytest.approx(b.f_virtual, abs=1e-9)
        assert a.x_ideal_world == pytest.approx(b.x_ideal_world, abs=1e-12)
        assert a.inside == b.inside
        met.add(bool(b.inside))
    assert met == {True, False}  # the law acted on some steps and not on others


def test_compiled_and_python_steps_agree_on_the_papers_law(monkeypatch):
    case = preset.load("fig4", {"duration": 1.5}).cases[2]
    fast = runner.run_case(case)
    monkeypatch.setenv("VBIC_DEMO_PURE", "1")
    pure = runner.run_case(case)
    for column in ("x", "y", "fo_x", "xv"):
        assert fast.column(column) == pytest.approx(pure.column(column), abs=1e-9)


@pytest.mark.parametrize(
    "overrides, key",
    [
        ({"law.kind": "potential"}, "law.kind"),
        ({"law.eta": 0.0}, "law.eta"),
        ({"law.rho0": -0.1}, "law.rho0"),
        ({"law.r_min": "big"}, "law.r_min"),
        ({"law.alpha1": float("inf")}, "law.alpha1"),
        ({"law.gain": 1.0}, "law.gain"),
        ({"law.kind": "cbf", "sensor.measures": "relative"}, "law.kind"),
    ],
)
def test_law_keys_are_validated_naming_the_key(overrides, key):
    with pytest.raises(PresetError) as err:
        preset.load("fig9", overrides)
    assert f": {key}:" in str(err.value) and "\n" not in str(err.value)


@pytest.mark.parametrize("obj", [[0.0, 0.2], [0.12, -0.15], [-0.05, 0.01]])
def test_the_readouts_apf_balance_is_the_independent_one(obj):
    from vbic_demo.run.law_guarantee import apf_static_balance, guarantee

    params = preset.load("fig9", {"law.kind": "apf", "law.eta": 1.875, "endpoint.K": [[400.0, 0.0], [0.0, 250.0]]})
    params = params.cases[0].params
    expected = ref.apf_static_balance(np.diag([400.0, 250.0]), 1.875, 0.3, obj)
    assert apf_static_balance(params, np.array(obj)) == pytest.approx(expected, abs=1e-9)
    line = guarantee(params, np.array(obj))
    assert "K_e dX = F" in line and f"{1e3 * expected[1]:+.1f}" in line


def test_the_readout_states_each_laws_guarantee():
    from vbic_demo.run.law_guarantee import guarantee

    cbf_params = preset.load("fig9", {"law.kind": "cbf", "law.r_min": 0.25}).cases[0].params
    line = guarantee(cbf_params, x_r=np.array([0.0, 0.2]), xdot_r=np.array([0.0, -0.1]))
    assert "h = |X - X_o|^2 - r_min^2 >= 0" in line
    assert f"h = {0.2**2 - 0.25**2:+.4f}" in line and f"hdot = {2 * 0.2 * -0.1:+.3f}" in line
    assert "eq. 14" in guarantee(preset.load("fig9").cases[0].params)


def test_the_panda_realizes_the_potential_field_in_3d(simulate):
    result = simulate("panda_z", {"law.kind": "apf", "law.eta": 0.2}, duration=2.0)
    gap = np.column_stack([result.column(a) - result.column(a + "v") for a in "xyz"])
    assert np.max(np.linalg.norm(gap, axis=1)) < 5e-4  # the 3-D law (controller_nd) realizes X_v's Ẍ*
    z = result.column("z") - result.column("z")[0]
    assert np.max(z) > 0.05 and np.min(z) > -1e-6  # the LED rises from below: the hand lifts away, up only


@pytest.mark.parametrize("kind", ["apf", "cbf"])
def test_the_planar_scalar_path_equals_the_numpy_one(kind):
    """Each law runs in scalars for d = 2 (the 1 ms loop) and in numpy for any d: the same numbers."""
    from vbic_demo.scenario.objects import ObjectState

    fast, general = (
        (apf.apf_acceleration, apf.apf_acceleration_nd)
        if kind == "apf"
        else (
            cbf.cbf_acceleration,
            cbf.cbf_acceleration_nd,
        )
    )
    overrides = {"law.kind": kind, "endpoint.K": [[120.0, 15.0], [15.0, 80.0]], "endpoint.B": [[20.0, 3.0], [1.0, 9.0]]}
    params = preset.load("fig4", overrides).cases[0].params
    met = set()
    for _ in range(300):
        x, xdot, x_d = RNG.normal(0, 0.2, 2), RNG.normal(0, 0.5, 2), RNG.normal(0, 0.1, 2)
        obj = ObjectState(tuple(x + RNG.normal(0, 0.2, 2)), tuple(RNG.normal(0, 0.5, 2)), tuple(RNG.normal(0, 2, 2)))
        f_ext = tuple(RNG.normal(0, 1, 2))
        a, b = fast(tuple(x), tuple(xdot), tuple(x_d), obj, params, f_ext), general(x, xdot, x_d, obj, params, f_ext)
        assert a.xddot == pytest.approx(b.xddot, rel=1e-12, abs=1e-12)
        assert a.f_virtual == pytest.approx(b.f_virtual, rel=1e-12, abs=1e-12)
        assert a.contact.inside == b.contact.inside and a.contact.dx_o == pytest.approx(b.contact.dx_o, abs=1e-12)
        met.add(a.contact.inside)
    assert met == {True, False}  # the law acted on some states and not on others


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("kind", ["apf", "cbf"])
def test_the_compiled_form_equals_the_numpy_one_on_random_states(kind, d):
    """``avoid_kernel`` (the whole-run loop's APF and CBF, any d) against ``apf_acceleration_nd`` /
    ``cbf_acceleration_nd``: the same Ẍ, F, dX_o, depth and activity to 1e-12, with F_ext and full
    (non-symmetric) M_e, B_e, K_e."""
    from vbic_demo.physics import avoid_kernel
    from vbic_demo.scenario.law import Law
    from vbic_demo.scenario.objects import ObjectState
    from vbic_demo.scenario.params import ControlParams, EndpointImpedance, NullSpace, VirtualImpedance

    numpy_form = apf.apf_acceleration_nd if kind == "apf" else cbf.cbf_acceleration_nd
    rng = np.random.default_rng(7 * d + len(kind))
    met = set()
    for _ in range(200):
        a = rng.normal(size=(d, d))
        m, b, k = a @ a.T + 0.5 * np.eye(d), rng.normal(20.0, 5.0, (d, d)), rng.normal(100.0, 30.0, (d, d))
        law = Law(kind=kind, eta=rng.uniform(0.1, 3.0), rho0=rng.uniform(0.1, 0.4), r_min=rng.uniform(0.1, 0.3),
                  alpha1=rng.uniform(1.0, 30.0), alpha2=rng.uniform(1.0, 30.0))  # fmt: skip
        virtual = VirtualImpedance(0.3, np.eye(d), 10.0 * np.eye(d), 50.0 * np.eye(d))
        params = ControlParams(EndpointImpedance(m, b, k, np.zeros(d)), virtual, NullSpace(), law=law)
        x, xdot, x_d, f_ext = rng.normal(0, 0.3, d), rng.normal(0, 0.5, d), rng.normal(0, 0.3, d), rng.normal(0, 2, d)
        obj = ObjectState(tuple(x + rng.normal(0, 0.2, d)), tuple(rng.normal(0, 0.5, d)), tuple(rng.normal(0, 2, d)))
        expected = numpy_form(x, xdot, x_d, obj, params, f_ext)
        got = avoid_kernel.acceleration(x, xdot, x_d, obj, params, f_ext)
        scale = 1.0 + np.abs(np.r_[expected.xddot, expected.f_virtual]).max()
        np.testing.assert_allclose(got.xddot, expected.xddot, rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(got.f_virtual, expected.f_virtual, rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(got.contact.dx_o, expected.contact.dx_o, rtol=0, atol=1e-12)
        assert got.contact.depth == pytest.approx(expected.contact.depth, abs=1e-12)
        assert got.contact.inside == expected.contact.inside
        met.add(expected.contact.inside)
    assert met == {True, False}  # the law acted on some states and not on others
