"""The law in two forms: the readable numpy one (``task_law_nd.general_acceleration_nd``, any d) and the
compiled one (``law_kernel``), equal to 1e-12 on random states, for d = 2 and 3 and every reading: constant a
and eq. 8 taken literally, an object camera (the algebraic loop) and a relative one, eq. 9's A = M_e and eq.
10's literal A = Λ, the constant impedance and the adaptive one (T = I and T ≠ I). For d = 2 the numpy form
also equals the planar scalar law (``task_law``) it replaces."""

from __future__ import annotations

import zlib

import numpy as np
import pytest

from vbic_demo.exceptions import ParameterError, SingularInertiaError
from vbic_demo.physics import law_kernel
from vbic_demo.physics.task_law import general_acceleration, task_acceleration
from vbic_demo.physics.task_law_nd import general_acceleration_nd
from vbic_demo.scenario.objects import ObjectState
from vbic_demo.scenario.params import AdaptiveGains, ControlParams, EndpointImpedance, NullSpace, VirtualImpedance
from vbic_demo.scenario.sensor import RelativeState

import reference as ref


def _seed(*case) -> int:
    """The same random states for a case in every process (``hash`` of a str changes per process)."""
    return zlib.crc32(repr(case).encode())


TOL = 1e-12
READINGS = [
    (kinematics, camera, injection, adaptive)
    for kinematics in ("constant_a", "exact")
    for camera in ("object", "relative")
    for injection in ("eq9", "literal")
    for adaptive in (None, "diagonal", "rotated")
]


def _spd(rng, d: int, scale: float) -> np.ndarray:
    a = rng.normal(size=(d, d))
    return scale * (a @ a.T + 0.5 * np.eye(d))


def _rotation(rng, d: int) -> np.ndarray:
    if d == 2:
        c, s = np.cos(rng.uniform(0.2, 1.2)), np.sin(rng.uniform(0.2, 1.2))
        return np.array([[c, -s], [s, c]])
    return ref.rodrigues(rng.normal(size=3), rng.uniform(0.2, 1.2))


def _params(rng, d: int, kinematics: str, injection: str, adaptive: str | None) -> ControlParams:
    for _ in range(1000):
        try:
            if adaptive == "rotated":
                t = _rotation(rng, d)
                m, b, k = (t.T @ np.diag(rng.uniform(lo, hi, d)) @ t for lo, hi in ((0.5, 3), (5, 40), (50, 300)))
            else:
                m, b, k = _spd(rng, d, 1.0), rng.normal(20.0, 5.0, (d, d)), rng.normal(100.0, 30.0, (d, d))
                if adaptive == "diagonal":
                    m, b, k = (np.diag(np.diag(a)) for a in (m, b, k))
            gains = None
            if adaptive is not None:
                gains = AdaptiveGains(rng.uniform(0.5, 1.5, d), rng.uniform(5, 15, d), rng.uniform(0.2, 1.5, d))
            virtual = VirtualImpedance(
                rng.uniform(0.1, 0.4),
                _spd(rng, d, 0.3),
                rng.normal(10.0, 3.0, (d, d)),
                rng.normal(60.0, 20.0, (d, d)),
                phi_deg=rng.uniform(-120.0, 120.0),
                adaptive=gains,
                kinematics=kinematics,
                injection=injection,
            )
            endpoint = EndpointImpedance(m, b, k, rng.normal(0.0, 0.05, d))
            return ControlParams(endpoint, virtual, NullSpace(damping=1.0, stiffness=1.0))
        except ParameterError:
            continue
    raise AssertionError("no valid parameters drawn")


def _seen(rng, x, xdot, r: float, inside: bool, camera: str):
    d = len(x)
    u = rng.normal(size=d)
    dist = r * (rng.uniform(0.05, 0.98) if inside else rng.uniform(1.02, 3.0))
    x_r = dist * u / np.linalg.norm(u)
    v_r, a_r = rng.normal(0, 0.5, d), rng.normal(0, 3, d)
    if camera == "relative":
        return RelativeState(tuple(x_r.tolist()), tuple(v_r.tolist()), tuple(a_r.tolist()))
    return ObjectState(tuple((x + x_r).tolist()), tuple((xdot + v_r).tolist()), tuple(a_r.tolist()))


def _close(a, b, scale):
    np.testing.assert_allclose(np.ravel(a), np.ravel(b), rtol=0, atol=TOL * scale)


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize(("kinematics", "camera", "injection", "adaptive"), READINGS)
def test_the_compiled_law_equals_the_numpy_law_on_random_states(d, kinematics, camera, injection, adaptive):
    rng = np.random.default_rng(_seed(d, kinematics, camera, injection, adaptive))
    compared = inside_seen = 0
    for trial in range(60):
        params = _params(rng, d, kinematics, injection, adaptive)
        x, xdot, x_d = (rng.normal(0, s, d) for s in (0.5, 0.3, 0.5))
        seen = _seen(rng, x, xdot, params.virtual.r, trial % 3 != 0, camera)
        f_ext = rng.normal(0, 2, d)
        inertia = _spd(rng, d, 1.0) if injection == "literal" else None
        try:
            numpy_form = general_acceleration_nd(x, xdot, x_d, seen, params, f_ext, inertia)
        except SingularInertiaError:
            with pytest.raises(SingularInertiaError):  # the compiled form refuses it too, by the same error
                law_kernel.acceleration(x, xdot, x_d, seen, params, f_ext, inertia)
            continue
        compiled = law_kernel.acceleration(x, xdot, x_d, seen, params, f_ext, inertia)
        assert compiled.contact.inside == numpy_form.contact.inside
        scale = 1.0 + np.abs(np.r_[numpy_form.xddot, numpy_form.f_virtual]).max()
        _close(compiled.xddot, numpy_form.xddot, scale)
        _close(compiled.f_virtual, numpy_form.f_virtual, scale)
        _close(compiled.contact.dx_o, numpy_form.contact.dx_o, 1.0)
        assert compiled.contact.depth == pytest.approx(numpy_form.contact.depth, abs=TOL)
        compared += 1
        inside_seen += numpy_form.contact.inside
    assert compared >= 40 and inside_seen >= 20


@pytest.mark.parametrize(("kinematics", "camera", "injection", "adaptive"), READINGS)
def test_the_numpy_law_equals_the_planar_scalar_law_it_replaces(kinematics, camera, injection, adaptive):
    rng = np.random.default_rng(_seed(kinematics, camera, injection, adaptive, "planar"))
    compared = 0
    for trial in range(60):
        params = _params(rng, 2, kinematics, injection, adaptive)
        x, xdot, x_d = (rng.normal(0, s, 2) for s in (0.5, 0.3, 0.5))
        seen = _seen(rng, x, xdot, params.virtual.r, trial % 3 != 0, camera)
        f_ext = tuple(rng.normal(0, 2, 2).tolist())
        inertia = _spd(rng, 2, 1.0) if injection == "literal" else None
        args = (tuple(x.tolist()), tuple(xdot.tolist()), tuple(x_d.tolist()), seen, params, f_ext)
        try:
            numpy_form = general_acceleration_nd(*args, inertia)
        except SingularInertiaError:
            continue
        flat = None if inertia is None else tuple(inertia.ravel().tolist())
        scalar = task_acceleration(*args) if inertia is None else general_acceleration(*args, flat)
        scale = 1.0 + np.abs(np.r_[scalar.xddot, scalar.f_virtual]).max()
        assert numpy_form.contact.inside == scalar.contact.inside
        _close(numpy_form.xddot, scalar.xddot, scale)
        _close(numpy_form.f_virtual, scalar.f_virtual, scale)
        compared += 1
    assert compared >= 40
