"""What the frame shows and the status says, from one snapshot: a zero virtual impedance draws no orange
sphere and no spring (F_o = 0 by eq. 7 wherever the LED is), and the contact line keeps the run's peak."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from vbic_demo.physics.robot import Robot
from vbic_demo.run.factory import build_simulation
from vbic_demo.scenario.preset import load
from vbic_demo.web.panel.contact_panel import contact_status
from vbic_demo.web.panel.readout_text import status_markdown
from vbic_demo.web.session.frame_claims import claims_of, impedance_acts


def test_a_zero_virtual_impedance_is_not_engaged_inside_the_sphere():
    plain, vision, adaptive = load("contact").cases
    assert not impedance_acts(plain.params.virtual)  # M_o = B_o = K_o = 0
    assert impedance_acts(vision.params.virtual) and impedance_acts(adaptive.params.virtual)
    only_b = replace(plain.params.virtual, B=np.diag([0.0, 10.0]))  # one non-zero entry pushes (along y)
    assert impedance_acts(only_b)
    inside = claims_of(True, plain.params.virtual)
    assert inside.inside and not inside.engaged
    assert claims_of(True, vision.params.virtual).engaged and not claims_of(False, vision.params.virtual).engaged
    text = status_markdown(1.0, True, 1.0, 1.0, inside.inside, None, engaged=inside.engaged)
    assert "virtual impedance zero" in text and "**inside**" not in text
    assert "**inside**" in status_markdown(1.0, True, 1.0, 1.0, True, None, engaged=True)


def test_the_contact_line_keeps_the_runs_peak_over_several_bumps():
    """The plain-impedance ball passes twice (0.5 m/s, every 2 s): each touch's peak |F_c| is the largest
    contact force of that touch; the run's peak is the largest of them, whichever touch came last."""
    case = load("contact").cases[0]
    sim = build_simulation(case, Robot(case.robot))
    touch_peaks, touching, sampled = [], False, 0.0
    while sim.t < 4.2:
        s = sim.step()
        force = math.hypot(*s.f_contact)
        sampled = max(sampled, force)
        if sim._touching and not touching:
            touch_peaks.append(0.0)
        if sim._touching:
            touch_peaks[-1] = sim.contact_peak
        touching = sim._touching
    assert len(touch_peaks) >= 2, f"{len(touch_peaks)} touches in 4.2 s"
    assert touch_peaks[-1] < max(touch_peaks)  # (here the ball's second touch is the softer: 31 N after 67 N)
    assert sim.contact_run_peak == max(touch_peaks) >= sim.contact_peak == touch_peaks[-1]
    assert sim.contact_run_peak >= sampled > 10.0  # (a peak over substeps is at least the sampled force)
    claims = claims_of(False, case.params.virtual, (0.0, 0.0), sim.contact_peak, sim.contact_run_peak)
    line = contact_status(sim.contact, (0.0, 0.0), claims.peak, claims.run_peak)
    assert f"peak of the last touch {sim.contact_peak:.1f} N" in line
    assert f"peak of the run {sim.contact_run_peak:.1f} N" in line
