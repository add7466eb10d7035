"""Each figure's story, as the paper tells it, asserted on the shipped preset (and docs/presets.md's numbers).

The reference for a moving object is eq. 9 with eq. 8 integrated independently by RK4 in task
space (``reference.eq9_task_rk4``; the arm realizes eq. 9, so X follows it); a fixed object's
numbers follow in closed form (static balance, eq. 14) in test_step_response and test_rotation.
"""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest

import reference as ref
from docs_text import preset_row, slashed

# docs/design.md §3 / the presets: Figs. 4 and 6 share the planar arm's end-point impedance and the object
M_E, B_E, K_E, R = (1.0, 1.0), (20.0, 20.0), (100.0, 100.0), 0.3
OSCILLATION = ref.oscillation(center=(0.45, 0.0), amplitude=0.3, period=2.0, phase_deg=90.0)
FIG10_PATH = [[0.0, 0.3], [0.0, 0.12], [0.12, 0.12], [0.12, -0.12], [-0.12, -0.12], [-0.12, 0.12], [0.0, 0.12]]


@cache
def fig4_reference(k_o: float) -> tuple[np.ndarray, np.ndarray]:
    return ref.eq9_task_rk4(6.0, OSCILLATION, M_E, B_E, K_E, R, ref.constant((0.5, 0.5), (10.0, 10.0), (k_o, k_o)))


@cache
def fig6_reference(m_max: float) -> tuple[np.ndarray, np.ndarray]:
    impedance = ref.adaptive((1.0, 1.0), (10.0, 10.0), (m_max, m_max), M_E, B_E, K_E, R)
    return ref.eq9_task_rk4(6.0, OSCILLATION, M_E, B_E, K_E, R, impedance)


def displacement(result) -> np.ndarray:
    """X − X(0), m, (n, 2)."""
    x, y = result.column("x"), result.column("y")
    return np.stack([x - x[0], y - y[0]], axis=1)


@pytest.mark.parametrize("case, k_o", [(0, 0.0), (1, 50.0), (2, 100.0)])
def test_fig4_the_arm_retreats_as_eq9_says(simulate, case, k_o):
    """The end-point's largest retreat from the oscillating LED: as eq. 9 integrated on its own (within
    1 mm)."""
    retreat = displacement(simulate("fig4", case=case))[:, 0].min()
    expected = fig4_reference(k_o)[1][:, 0].min()
    assert retreat == pytest.approx(expected, abs=1e-3)


def test_docs_fig4_retreats_are_eq9s():
    # docs/presets.md, fig4: "K_o = 0 / 50 / 100 N/m: largest retreat −25 / −47 / −69 mm"
    expected = [1000.0 * fig4_reference(k_o)[1][:, 0].min() for k_o in (0.0, 50.0, 100.0)]
    assert slashed(preset_row("fig4"), "largest retreat") == pytest.approx(expected, abs=0.6)


def test_fig4_retreat_grows_with_k_o(simulate):
    retreats = [displacement(simulate("fig4", case=case))[:, 0].min() for case in (0, 1, 2)]
    assert retreats[0] < -0.01 and retreats[2] < retreats[1] - 0.01 < retreats[0] - 0.02


def test_fig4_without_k_o_the_arm_follows_the_receding_led_and_overshoots(simulate):
    """K_o = 0 is overdamped inside the sphere (eq. 14: ζ = 30 / (2√(100·1.5)) = 1.22): B_o drags the
    end-point after the receding LED, and past X_d once the LED has left (the preset's text: +45 mm)."""
    overshoot = displacement(simulate("fig4", case=0))[:, 0].max()
    assert overshoot == pytest.approx(fig4_reference(0.0)[1][:, 0].max(), abs=1e-3)
    assert overshoot > 0.04


@pytest.mark.parametrize("case, m_max", [(0, 0.5), (1, 1.0), (2, 1.5)])
def test_fig6_adaptive_retreat_as_eqs_21_to_23_say(simulate, case, m_max):
    retreat = displacement(simulate("fig6", case=case))[:, 0].min()
    expected = fig6_reference(m_max)[1][:, 0].min()
    assert retreat == pytest.approx(expected, abs=1e-3)


def test_docs_fig6_retreats_are_eqs_21_to_23s():
    # docs/presets.md, fig6: "M_max = 0.5 / 1.0 / 1.5 kg: largest retreat −21 / −34 / −43 mm"
    expected = [1000.0 * fig6_reference(m_max)[1][:, 0].min() for m_max in (0.5, 1.0, 1.5)]
    assert slashed(preset_row("fig6"), "largest retreat") == pytest.approx(expected, abs=0.6)


@pytest.mark.parametrize("case", [0, 1, 2])
def test_fig6_the_end_point_returns_without_overshoot(simulate, case):
    """The paper: "the end-point returns to its initial position without overshoot" (ζ = 1 inside the
    sphere by eqs. 21-22, and ζ_e = B_e / (2√(K_e M_e)) = 1 outside), unlike Fig. 4's K_o = 0 (+45 mm)."""
    dx = displacement(simulate("fig6", case=case))[:, 0]
    assert dx.min() < -0.015  # it was pushed ...
    assert dx.max() < 0.5e-3  # ... and never went past X_d (0.2 mm by eq. 9 integrated on its own)


@pytest.mark.parametrize("case, m_max", [(0, 0.5), (1, 1.0), (2, 1.5)])
def test_fig7_impedance_histories_follow_eqs_21_to_23_along_the_motion(simulate, case, m_max):
    """Fig. 7: M_o(t) = depth(t) / r · M_max (23), B_o = 2 ω_n ζ (M_e + M_o) − B_e (21),
    K_o = ω_n² (M_e + M_o) − K_e (22), with depth(t) = r − |X_o − X| along the independently
    integrated motion (not the run's own positions): the CSV's mo_x, bo_x, ko_x columns."""
    result = simulate("fig6", case=case)
    t_ref, x_ref = fig6_reference(m_max)
    t = result.column("t")
    xo = np.array([OSCILLATION(tk)[0][0] for tk in t])
    depth = R - np.abs(xo - np.interp(t, t_ref, x_ref[:, 0]))
    m_o = np.clip(depth, 0.0, None) / R * m_max
    clear = np.abs(depth) > 2e-3  # away from the surface, where in/out may differ by a step
    assert np.mean(depth > 0) > 0.2  # the object is inside for part of every period
    np.testing.assert_allclose(result.column("mo_x")[clear], m_o[clear], atol=0.01 * m_max)
    inside = clear & (depth > 0)
    np.testing.assert_allclose(result.column("bo_x")[inside], 2 * 10.0 * 1.0 * (1.0 + m_o[inside]) - 20.0, atol=0.2)
    np.testing.assert_allclose(result.column("ko_x")[inside], 10.0**2 * (1.0 + m_o[inside]) - 100.0, atol=1.0)
    assert np.all(result.column("bo_x")[clear & (depth < 0)] == 0.0)


@cache
def fig10_reference() -> tuple[np.ndarray, np.ndarray]:
    impedance = ref.constant((4.0, 4.0), (80.0, 80.0), (400.0, 400.0))
    path = ref.closed_path(FIG10_PATH, 0.1)
    return ref.eq9_task_rk4(12.0, path, (25.0, 25.0), (200.0, 200.0), (400.0, 400.0), 0.2, impedance)


def test_fig10_the_dd_robot_gives_way_to_the_led_moved_around_it(simulate):
    """Fig. 10: the LED comes in from above and circles X(0) at 0.12 m; the end-point gives way (as eq. 9
    integrated on its own) and keeps further from the LED than the 0.12 m it would have if it stood still."""
    result = simulate("fig10")
    t_ref, x_ref = fig10_reference()
    dx = displacement(result)
    t = result.column("t")
    expected = np.stack([np.interp(t, t_ref, x_ref[:, i]) for i in range(2)], axis=1)
    assert np.max(np.abs(dx - expected)) < 1e-3
    largest = np.max(np.hypot(dx[:, 0], dx[:, 1]))
    assert largest == pytest.approx(np.max(np.hypot(x_ref[:, 0], x_ref[:, 1])), abs=1e-3)
    gap = np.hypot(result.column("xo") - result.column("x"), result.column("yo") - result.column("y"))
    assert result.column("inside").mean() > 0.5 and gap.min() > 0.12 + 0.02


def test_docs_fig10_largest_displacement_is_eq9s():
    # docs/presets.md, fig10: "largest displacement 50 mm"
    x_ref = fig10_reference()[1]
    expected = 1000.0 * np.max(np.hypot(x_ref[:, 0], x_ref[:, 1]))
    assert slashed(preset_row("fig10"), "largest displacement") == [pytest.approx(expected, abs=0.6)]
