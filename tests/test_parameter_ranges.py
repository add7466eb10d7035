"""The ranges the physics needs, enforced in the one path presets, ``--set`` and the GUI share.

Every ControlParams passes ``params.check`` and every object motion its own constructor, so the
same value is refused the same way, naming the key, whether it comes from a file or a slider.
"""

import numpy as np
import pytest

from vbic_demo.exceptions import ParameterError, PresetError
from vbic_demo.scenario import preset
from vbic_demo.scenario.objects import OscillateMotion, PathMotion, StepMotion
from vbic_demo.scenario.params import MIN_MASS, AdaptiveGains, ControlParams, EndpointImpedance, VirtualImpedance

I2 = np.eye(2)


def params(me=1.0, mo=0.5, adaptive=None, bo=10.0):
    endpoint = EndpointImpedance(me * I2, 20.0 * I2, 100.0 * I2)
    return ControlParams(endpoint, VirtualImpedance(0.3, mo * I2, bo * I2, 50.0 * I2, adaptive=adaptive))


@pytest.mark.parametrize("m_e", [1e-300, 0.5 * MIN_MASS, 0.0, -1.0])
def test_an_end_point_mass_below_the_floor_is_refused_from_a_file_and_from_the_gui(m_e):
    # M_e⁻¹ is taken every step (eq. 9): 1e-300 kg made its determinant 0.0 (ZeroDivisionError).
    with pytest.raises(PresetError, match=r"^fig4\.toml: endpoint\.M: M_e must be positive definite"):
        preset.load("fig4", {"endpoint.M": [m_e, m_e]})
    with pytest.raises(ParameterError, match=r"^endpoint\.M: "):
        params(me=m_e)


def test_the_mass_floor_itself_is_accepted():
    p = params(me=MIN_MASS, mo=0.0)
    assert p.me_inv[0] == pytest.approx(1.0 / MIN_MASS)  # (M_e)⁻¹ of a diagonal M_e


def test_total_inertia_below_the_floor_is_refused():
    # Eq. 14: the closed loop inside the sphere has inertia M_e + M_o; M_o = -M_e + 1e-9 leaves 1e-9 kg.
    with pytest.raises(ParameterError, match=r"^virtual\.M: M_e \+ R\(phi\) M_o must be positive definite"):
        params(me=1.0, mo=-1.0 + 1e-9)


@pytest.mark.parametrize("key", ["zeta", "omega_n", "M_max"])
def test_non_finite_adaptive_gains_are_refused_by_name(key):
    gains = {"zeta": [1.0, 1.0], "omega_n": [10.0, 10.0], "M_max": [0.5, 0.5]}
    gains[key] = [float("nan"), 1.0]
    with pytest.raises(ParameterError, match=rf"^virtual\.adaptive\.{key}: must be finite$"):
        params(adaptive=AdaptiveGains(*(np.array(gains[k]) for k in ("zeta", "omega_n", "M_max"))))


def test_an_entry_whose_square_overflows_is_refused():
    # 1e200 N s/m is finite, yet the product of two such entries (a 2×2 determinant) is inf: refused, named.
    with pytest.raises(ParameterError, match=r"^virtual\.B: entries must be within"):
        params(bo=1e200)


@pytest.mark.parametrize(
    ("make", "key"),
    [
        (lambda: OscillateMotion((0.0, 0.0), 0.1, 0.0, (1.0, 0.0)), "object.period"),
        (lambda: OscillateMotion((0.0, 0.0), 0.1, float("nan"), (1.0, 0.0)), "object.period"),
        (lambda: OscillateMotion((0.0, 0.0), float("inf"), 2.0, (1.0, 0.0)), "object.amplitude"),
        (lambda: OscillateMotion((0.0, 0.0), 0.1, 2.0, (float("inf"), 0.0)), "object.direction"),
        (lambda: OscillateMotion((0.0, 0.0), 0.1, 2.0, (0.0, 0.0)), "object.direction"),
        (lambda: PathMotion(((0.0, 0.0), (0.1, 0.0)), 0.0), "object.speed"),
        (lambda: PathMotion(((0.0, 0.0), (float("nan"), 0.0)), 0.2), "object.waypoints"),
        (lambda: StepMotion((float("nan"), 0.0)), "object.position"),
    ],
)
def test_object_motions_refuse_what_their_equations_cannot_use(make, key):
    # X_o = c + A sin(2π t / T) u: T must be > 0 and finite, A and u finite, |u| > 0.
    with pytest.raises(ParameterError, match=rf"^{key}: "):
        make()


@pytest.mark.parametrize("period", [0.0, 1e-300, 0.0019])
def test_a_period_under_two_control_periods_from_a_file_is_named(period):
    # fig4 samples X_o every dt = 1 ms: a period under 2 dt aliases (1e-300 s overflowed A (2π/T)² to inf).
    with pytest.raises(PresetError, match=r"^fig4\.toml: object\.period: "):
        preset.load("fig4", {"object.period": period})
    assert preset.load("fig4", {"object.period": 0.002}).base.obj.period == 0.002


def test_duration_over_dt_is_held_to_the_memory_budget():
    # fig9: 3 cases at dt = 2.6 ms; 3600 s each is 3 × 1.38e6 steps ≈ 4.15e6 > 4e6: refused before any allocation.
    steps = 3 * (round(3600 / 0.0026) + 1)
    assert steps > preset.MAX_STEPS
    with pytest.raises(PresetError, match=r"^fig9\.toml: duration: 3 case\(s\) of up to 3600 s .* over the memory"):
        preset.load("fig9", {"duration": 3600.0})
    one_hour = preset.load("fig4", {"duration": 3600.0, "sweep": []})  # one case, 3.6e6 steps at 1 ms: within
    assert round(one_hour.base.duration / one_hour.base.dt) + 1 <= preset.MAX_STEPS
