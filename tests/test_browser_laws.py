"""Switching the avoidance law in real Chromium: the Law dropdown, the circle drawn, the read-out.

compare-fig4 (r = 0.3 m, apf's ρ₀ = r, cbf's r_min = 0.2 m). Choosing a law in the *Law* dropdown must
reach the controller, make the page draw the circle that law acts at (the sphere r, the potential's ρ₀,
the barrier's r_min) instead of the sphere, say in the Analysis read-out what the law guarantees, and
land the *Sweep case* dropdown on the case it now equals. Under cbf the LED, oscillating through the
sphere, never comes nearer the end-point than r_min (h ≥ 0), as the samples the page is drawn from say.
"""

from __future__ import annotations

import time

import numpy as np
import pytest

from page_scene import scene_nodes
from polling import wait_until

pytestmark = pytest.mark.browser

PRESET = "compare-fig4"  # served once for the module (conftest: app, page, session)
VIEWPORT = {"width": 1280, "height": 720}
SLOW_S = 60.0  # s for the loaded page to show one action's outcome
TEXT_JS = "() => document.body.innerText"
INPUTS_JS = "() => Array.from(document.querySelectorAll('input')).map(i => i.value)"


def drawn_radius(page) -> float:
    """The radius of the circle the page shows around the end-point (the shown ring's points, world frame)."""
    nodes = scene_nodes(page, points=True)
    rings = [n for name, n in nodes.items() if name.endswith("_ring") and "/virtual/" in name and n["visible"]]
    assert len(rings) == 1, f"{len(rings)} virtual rings shown"
    points = np.asarray(rings[0]["points"])[:, :2]
    return float(np.mean(np.linalg.norm(points - points.mean(axis=0), axis=1)))


def choose_law(session, kind: str) -> None:
    """The Law dropdown on ``kind``, as the page sets it; back once the controller runs that law."""
    session.gui.law.controls["kind"].value = kind
    wait_until(lambda: session.sim.params.law.kind == kind, SLOW_S, f"the law {kind} in force")


def wait_page(page, check, what: str) -> None:
    deadline = time.monotonic() + SLOW_S
    while not check() and time.monotonic() < deadline:
        time.sleep(0.2)
    assert check(), f"the page did not show {what}"


def test_each_law_draws_its_circle_and_states_its_guarantee(page, session):
    assert session.sim.params.law.kind == "vbic"
    wait_page(page, lambda: abs(drawn_radius(page) - 0.3) < 1e-3, "the sphere r = 0.3 m")
    wait_page(page, lambda: "Guarantee (vbic, eq. 14)" in page.evaluate(TEXT_JS), "the vbic read-out")

    choose_law(session, "cbf")
    law = session.sim.params.law
    assert law.r_min == 0.2 and (law.alpha1, law.alpha2) == (10.0, 10.0)  # the preset's, kept
    wait_page(page, lambda: abs(drawn_radius(page) - 0.2) < 1e-3, "the barrier's r_min = 0.2 m circle")
    wait_page(page, lambda: "Guarantee (cbf)" in page.evaluate(TEXT_JS), "the cbf read-out")
    wait_page(page, lambda: "cbf (barrier)" in page.evaluate(INPUTS_JS), "the case dropdown on the cbf case")
    assert session.case.label == "cbf (barrier)"

    choose_law(session, "apf")
    session.gui.law.controls["rho0"].value = 0.25
    wait_until(lambda: session.sim.params.law.rho0 == 0.25, SLOW_S, "rho0 = 0.25 m in force")
    wait_page(page, lambda: abs(drawn_radius(page) - 0.25) < 1e-3, "the potential's rho0 = 0.25 m circle")
    wait_page(page, lambda: "Guarantee (apf)" in page.evaluate(TEXT_JS), "the apf read-out")
    wait_page(page, lambda: "edited" in " ".join(page.evaluate(INPUTS_JS)), "the case dropdown saying edited")


def test_under_the_barrier_the_led_stays_r_min_away(page, session):
    choose_law(session, "cbf")
    start = session.sim.t
    wait_until(lambda: session.sim.t > start + 5.0, 240, "two periods of the LED under cbf")  # (2 s each)
    rows = session.history.window()  # columns t, x, xo, y, yo, … (``plots.COLUMNS``)
    rows = rows[rows[:, 0] > start]
    distance = np.hypot(rows[:, 1] - rows[:, 2], rows[:, 3] - rows[:, 4])
    # The barrier's guarantee (app/physics/cbf.py) is forward invariance of h ≥ 0 *and* ḣ + α₁h ≥ 0: the law
    # may take over with the LED inside r_min (after apf, whose LED comes nearer), or outside but closing
    # fast (ḣ + α₁h < 0), and h may then dip before it recovers at the rates α₁, α₂. Both conditions hold
    # once the LED recedes outside r_min (h > 0, ḣ > 0): from the middle of a strict rise of the distance
    # on, through the LED's next approach, h ≥ 0 to one control period.
    rising = (distance[1:-1] > 0.2) & (distance[:-2] < distance[1:-1]) & (distance[1:-1] < distance[2:])
    receded = np.flatnonzero(rising) + 1
    assert receded.size, f"the LED never receded outside r_min (closest {np.min(distance):.4f} m)"
    kept, since = distance[receded[0] :], rows[receded[0], 0]
    speed = 0.3 * 2 * np.pi / 2.0 + 0.2  # the LED's peak speed (0.3 m, 2 s) + the end-point's, m/s, bound
    assert np.min(kept) >= 0.2 - speed * session.sim.dt  # h ≥ 0 to one control period
    assert rows[-1, 0] - since > 2.0  # for at least one period of the LED after it receded
    approach = np.min(distance[rows[:, 0] > since + 0.1])  # the next approach: it came into the sphere's reach
    assert approach < 0.3, f"the LED did not come back within r = 0.3 m (closest {approach:.4f} m)"
