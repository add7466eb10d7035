"""The app's side of ``[law]`` without a browser: the slider values carry the law both ways, and the
read-out and status line say what the chosen law does (``tests/test_browser_laws.py`` drives the page)."""

from __future__ import annotations

import numpy as np
import pytest

from vbic_demo.exceptions import ParameterError
from vbic_demo.scenario import preset
from vbic_demo.web.panel.controls import params_from_values, values_from_params
from vbic_demo.web.panel.readout_text import analysis_markdown, status_markdown


@pytest.mark.parametrize("case", [0, 1, 2])
def test_the_sliders_carry_each_law_there_and_back(case):
    params = preset.load("compare-fig4").cases[case].params
    values = values_from_params(params)
    again = params_from_values(values, params)
    assert again.law == params.law and values_from_params(again) == values


def test_a_law_chosen_in_the_panel_reaches_the_parameters_and_bad_values_name_the_key():
    base = preset.load("compare-fig4").cases[0].params
    values = values_from_params(base)
    values["law"] = {**values["law"], "kind": "cbf", "r_min": 0.12}
    chosen = params_from_values(values, base)
    assert (chosen.law.kind, chosen.law.r_min) == ("cbf", 0.12)
    values["law"]["alpha1"] = -1.0
    with pytest.raises(ParameterError, match="law.alpha1"):
        params_from_values(values, base)


def test_the_readout_states_each_laws_guarantee():
    cases = preset.load("compare-fig9").cases
    obj = np.array([0.0, 0.2])
    vbic, apf, cbf = (analysis_markdown(c.params, c.dt, 0.1, obj, obj) for c in cases)
    assert "| y | 29 | 220 | 800 | 0.722 |" in vbic  # ζ = 220 / (2 √(800 · 29)) and "Guarantee (vbic, eq. 14)" in vbic
    assert "K_e dX = F" in apf and "dX = (+0.0, -50.0) mm" in apf  # the static balance η was set for
    assert "h = |X - X_o|^2 - r_min^2 >= 0" in cbf and f"now h = {0.2**2 - 0.25**2:+.4f}" in cbf
    assert "| y | 25 | 200 | 400 | 1 |" in cbf  # M_e, B_e, K_e alone: ζ = 200 / (2 √(400 · 25)) = 1


def test_the_status_line_names_the_laws_region():
    line = lambda law, inside: status_markdown(1.0, True, 1.0, 1.0, inside, None, law=law)  # noqa: E731
    assert "inside" in line("vbic", True) and "barrier **active**" in line("cbf", True)
    assert "within rho0" in line("apf", True) and "beyond rho0" in line("apf", False)


@pytest.mark.parametrize("case, radius", [(0, 0.3), (1, 0.25), (2, 0.2)])
def test_a_recording_draws_the_circle_of_the_cases_law(case, radius):
    from vbic_demo.record.recorder import scene_frame
    from vbic_demo.run.factory import build_simulation

    chosen = preset.load("compare-fig4", {"law.rho0": 0.25}).cases[case]
    sim = build_simulation(chosen)
    sample = sim.step()
    trails = (np.zeros((0, 2)), np.zeros((0, 2)))
    frame = scene_frame(sim.robot, sample, sim.x_desired_world, chosen.params.virtual, trails, chosen.params.law)
    assert frame.r == radius  # r (vbic), rho0 (apf), r_min (cbf)


def test_the_api_analysis_reads_each_law():
    import vbic_demo as vb

    vbic, apf, cbf = (vb.analysis("compare-fig9", case) for case in range(3))
    assert vbic.zeta[1] == pytest.approx(220 / (2 * np.sqrt(800 * 29)))  # eq. 14's totals
    assert apf.K[1] == cbf.K[1] == 400.0 and apf.zeta[1] == pytest.approx(1.0)  # M_e, B_e, K_e alone
    # the potential's balance and the barrier's rest point, both 50 mm from X_d (the preset's choice)
    assert apf.static_displacement == pytest.approx([0.0, -0.05], abs=1e-6)
    assert cbf.static_displacement == pytest.approx([0.0, -(0.25 - 0.2)], abs=1e-12)
    assert "eq. 14" in vbic.guarantee and "K_e dX = F" in apf.guarantee and "r_min^2 >= 0" in cbf.guarantee
    assert np.isnan(apf.overshoot).all()
