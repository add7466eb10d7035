"""Null-space damping (docs/design.md §1): τ_null = (I − Jᵀ J̄ᵀ)(−D_n θ̇) on the redundant planar4.

The paper's law (τ_null = 0) leaves the 2-dimensional self-motion of the 4-joint arm
uncontrolled and, without friction, undamped: whatever null-space speed the task motion
excites is never removed, so the posture drifts for as long as the object keeps moving.
With D_n = 5 N m s/rad against joint inertias of a few kg m², self-motion decays within
about a second; over 10 s the drift must be many times smaller. τ_null is projected out
of the task space, so X(t) must not change: both runs equal X_v (eq. 9).
"""

import numpy as np
import pytest

import reference as ref

DURATION = 10.0  # s: five periods of Fig. 4's object
PAPER_LAW = {"nullspace.enabled": False}
DEFAULT = {}  # damping 5 N m s/rad, stiffness 0


@pytest.fixture(scope="module")
def runs(simulate):
    # Fig. 4, K_o = 50 N/m (sweep case 1).
    return (
        simulate("fig4", PAPER_LAW, case=1, duration=DURATION),
        simulate("fig4", DEFAULT, case=1, duration=DURATION),
    )


def joints(result) -> np.ndarray:
    return np.stack([result.column(f"q{i}") for i in range(1, 5)], axis=1)


def test_task_motion_is_unchanged_by_the_nullspace_term(runs):
    paper, damped = runs
    bound = 0.01 * ref.peak_displacement(paper)  # the closed-loop bound of test_closed_loop
    assert ref.endpoint_error(paper) < bound
    assert ref.endpoint_error(damped) < bound
    assert np.max(np.abs(paper.column("x") - damped.column("x"))) < bound
    assert np.max(np.abs(paper.column("y") - damped.column("y"))) < bound


@pytest.mark.parametrize("nullspace", [{"nullspace.stiffness": 20.0}, {"nullspace.damping": 50.0}])
def test_other_nullspace_gains_leave_the_task_motion_alone(simulate, runs, nullspace):
    paper, _ = runs
    other = simulate("fig4", nullspace, case=1, duration=DURATION)
    bound = 0.01 * ref.peak_displacement(paper)
    assert ref.endpoint_error(other) < bound
    assert np.max(np.hypot(paper.column("x") - other.column("x"), paper.column("y") - other.column("y"))) < bound


def test_paper_law_drifts_and_nullspace_damping_holds_the_posture(runs):
    paper, damped = runs
    # At t = 10 s the object is at its far point, outside the sphere, and X is back at X_d:
    # what is left of q − q0 is self-motion.
    for r in runs:
        assert np.hypot(r.column("x")[-1] - r.column("x")[0], r.column("y")[-1] - r.column("y")[0]) < 0.001
    drift_paper = np.linalg.norm(joints(paper)[-1] - joints(paper)[0])
    drift_damped = np.linalg.norm(joints(damped)[-1] - joints(damped)[0])
    assert drift_paper > 0.5  # the paper's law drifts about 1 rad in 10 s
    assert drift_damped < drift_paper / 5


def test_paper_law_self_motion_keeps_growing(runs):
    # Undamped self-motion accumulates period after period: compare t = 4 s and 8 s, both with the
    # object at its far point (outside the sphere) so that q − q0 is self-motion only.
    paper, _ = runs
    q, t = joints(paper), paper.column("t")
    drift = lambda when: np.linalg.norm(q[np.argmin(np.abs(t - when))] - q[0])
    assert drift(8.0) > 1.5 * drift(4.0)
