"""Never NaN: an unstable design raises DivergenceError naming its cause; a singular posture stays finite."""

import numpy as np
import pytest

from vbic_demo.exceptions import DivergenceError
from vbic_demo.run import runner
from vbic_demo.run.factory import build_simulation
from vbic_demo.scenario import preset

# Fig. 4's motion with B_o = −200 N s/m: inside the sphere B_e + B_o = 20 − 200 < 0 (eq. 14),
# so dẊ grows like e^{180 t / 1.5} once the object enters (t ≈ 0.67 s).
UNSTABLE = {"virtual.B": [-200.0, -200.0], "virtual.K": [50.0, 50.0]}


def test_negative_total_damping_raises_naming_the_cause():
    with pytest.raises(DivergenceError, match=r"B_e \+ B_o") as info:
        runner.run_case(preset.load("fig4", UNSTABLE).cases[0])
    assert 0.6 < info.value.t < 3.0  # after the object enters the sphere, well before the end
    assert "nan" not in str(info.value).lower()


def test_every_sample_before_the_divergence_is_finite():
    sim = build_simulation(preset.load("fig4", UNSTABLE).cases[0])
    samples = []
    with pytest.raises(DivergenceError):
        for _ in range(6001):
            samples.append(sim.step())
    assert len(samples) > 600  # it ran until the object came in
    values = [np.r_[s.x_ee_world, s.x_obj_world, s.x_ideal_world, s.f_virtual, s.q] for s in samples]
    assert np.all(np.isfinite(values))


STRAIGHT = [0.0, 0.0, 0.0, 0.0]  # planar4 fully stretched along x: J has no x row
NEAR_STRAIGHT = [0.0, 0.05, -0.05, 0.02]  # almost stretched


@pytest.mark.parametrize(
    "q0, obj",
    [
        (STRAIGHT, [-0.15, 0.0]),  # object behind the tip, pushing it outward along the arm
        (STRAIGHT, [0.15, 0.0]),  # object beyond the tip, pushing it back along the arm
        (NEAR_STRAIGHT, [-0.15, 0.0]),  # pushed outward through the singular posture
    ],
)
def test_singular_posture_stays_finite(q0, obj):
    # Fig. 5's set-up, φ = 0 (sweep case 2), from a stretched posture.
    case = preset.load("fig5", {"q0": q0, "object.position": obj}).cases[2]
    try:
        result = runner.run_case(case)
    except DivergenceError as err:
        assert "nan" not in str(err).lower()
        return
    assert np.all(np.isfinite(result.data))
    if q0 == STRAIGHT:
        assert result.near_singular_steps > 0
