"""The arm's other parts see every object (``[[objects]]``): each link sphere (``[whole_arm]``) pushes
away from every object inside it, and the contact body is pushed by every object it overlaps, their
forces adding. Checked at the first step (the arm at rest at θ(0), the objects fixed) against the
springs written out here and against runs with each object alone."""

import numpy as np
import pytest

from vbic_demo.run.factory import build_simulation
from vbic_demo.scenario import preset

# whole-arm (docs/presets.md): link spheres r = 0.2 m, K = 300 N/m on six points of the 4-link arm
R_LINK, K_LINK = 0.2, 300.0
NEAR_ELBOW, NEAR_BASE = (-0.683, 0.383), (-0.966, -0.12)  # m from X(0): 0.1 m off joint 3, 0.12 m off joint 2


def _first(name: str, overrides: dict):
    return build_simulation(preset.load(name, overrides).cases[0]).step()


def _step(position) -> dict:
    return {"motion": "step", "position": list(position)}


def test_every_link_sphere_pushes_away_from_every_object_inside_it():
    both = _first("whole-arm", {"object": _step(NEAR_ELBOW), "objects": [_step(NEAR_BASE)]})
    x0 = np.array(both.x_ee_world)  # the arm at rest at θ(0): X = X(0)
    objects = [x0 + NEAR_ELBOW, x0 + NEAR_BASE]
    pushed = 0
    for point, inside, force in zip(both.links.positions, both.links.inside, both.links.forces):
        expected = np.zeros(2)
        for obj in objects:  # eqs. 6-8 per point and object at rest: K (X_r − r a), X_r = X_o − P
            x_r = obj - np.asarray(point)
            rho = float(np.linalg.norm(x_r))
            if rho < R_LINK:
                expected += K_LINK * (x_r - R_LINK * x_r / rho)
        np.testing.assert_allclose(force, expected, atol=1e-9)
        assert inside == bool(expected.any())
        pushed += bool(expected.any())
    assert pushed >= 3  # the elbow by one object, the base's points by the other (the test sees both)
    alone = [_first("whole-arm", {"object": _step(p)}) for p in (NEAR_ELBOW, NEAR_BASE)]
    np.testing.assert_allclose(both.links.tau, alone[0].links.tau + alone[1].links.tau, atol=1e-9)  # Σ J_iᵀ F_i


def test_the_contact_body_is_pushed_by_every_object_it_overlaps():
    # contact: penalty k = 2e4 N/m at a 0.05 m reach (object + end-effector); the arm at rest, so the
    # damping adds nothing: object 0 0.03 m along +x (0.02 m deep), object 1 0.04 m along −y (0.01 m)
    overlap = {"object": _step((0.03, 0.0)), "objects": [_step((0.0, -0.04))]}
    both = _first("contact", overlap)
    np.testing.assert_allclose(both.f_contact[:2], (-2.0e4 * 0.02, 2.0e4 * 0.01), atol=1e-6)  # each along its normal
    alone = [_first("contact", {"object": _step(p)}) for p in ((0.03, 0.0), (0.0, -0.04))]
    np.testing.assert_allclose(both.f_contact[:2], np.add(alone[0].f_contact[:2], alone[1].f_contact[:2]), atol=1e-9)
    assert alone[0].f_contact[0] == pytest.approx(-400.0, abs=1e-6)
