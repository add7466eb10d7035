"""*Reproduce with my settings*: the extra curve is named by what differs from the preset's case, the
title says so, and the curve is the physics of those settings (the static balance of eq. 9)."""

from __future__ import annotations

import asyncio
import csv
import io

import pytest

from vbic_demo.run.my_settings import settings_label, with_my_settings
from vbic_demo.scenario import preset
from vbic_demo.web.panel.controls import params_from_values, values_from_params

from polling import until
from tabs import close, only_session, open_tab


def slid(case, **changes):
    """``case``'s parameters with sliders moved, as the panel does it (values ↔ params)."""
    values = values_from_params(case.params)
    values.update(changes)
    return params_from_values(values, case.params)


def test_the_label_names_each_changed_slider_with_its_unit():
    fig4 = preset.load("fig4")
    case = fig4.cases[2]  # "K_o = 100 N/m"
    assert settings_label(case, slid(case, ko=(300.0, 300.0))) == "K_o = 300 N/m"
    assert settings_label(case, slid(case, ko=(300.0, 100.0), be=(40.0, 40.0))) == (
        "B_e = 40 N s/m, K_o = [300, 100] N/m"
    )
    assert settings_label(case, slid(case, phi_deg=30.0)) == "phi = 30 deg"
    assert settings_label(case, case.params) == "my settings (= K_o = 100 N/m)"
    # a label the sweep already has (K_o = 50 on the 100 N/m case) is not confused with the sweep's own
    taken = tuple(c.label for c in fig4.cases)
    assert settings_label(case, slid(case, ko=(50.0, 50.0)), taken) == "K_o = 50 N/m (my settings)"


def test_the_title_and_the_extra_case_say_what_was_changed():
    fig4 = preset.load("fig4")
    mine = with_my_settings(fig4, fig4.cases[2], slid(fig4.cases[2], ko=(300.0, 300.0)))
    assert [c.label for c in mine.cases] == [c.label for c in fig4.cases] + ["K_o = 300 N/m"]
    assert mine.cases[-1].params.virtual.K[0, 0] == 300.0
    assert mine.base.title.startswith(fig4.base.title) and "K_o = 300 N/m" in mine.base.title
    assert fig4.base.title != mine.base.title


def test_reproduce_with_my_settings_in_a_tab_draws_and_labels_the_sliders_case(serve):
    """fig9: the LED fixed 0.2 m from X(0) along y, r = 0.3 m, K_e = 400 N/m. With K_o slid to 1200 N/m
    the static balance of eq. 9, K_e dX = K_o dX_o with dX_o = (0.2 − dX) − r, gives
    dX = K_o (0.2 − r)/(K_e + K_o) = −75 mm (the preset's case, K_o = 400 N/m: −50 mm)."""
    srv = serve("fig9")

    async def scenario():
        tab = await open_tab(srv, labels=("K_o (N/m)", "Reproduce with my settings"))
        session = await only_session(srv)
        await tab.set_control("K_o (N/m)", 1200.0)
        assert await until(lambda: session.sim.params.virtual.K[0, 0] == 1200.0, 20.0)
        await tab.set_control("Reproduce with my settings", True)
        done = await until(lambda: session.figure is not None, 240.0)
        figure = session.figure
        await close(tab)
        return done, figure, session.case.label

    done, figure, shown = asyncio.run(scenario())
    assert done, "the figure never arrived"
    assert figure.labels[-1] == "K_o = 1200 N/m"
    assert "K_o = 1200 N/m" in figure.title and figure.title.startswith(preset.load("fig9").base.title)
    rows = list(csv.reader(io.StringIO(figure.csv_bytes.decode())))
    header, rows = rows[0], rows[1:]
    assert header[:2] == ["case", "label"]
    mine = [r for r in rows if r[1] == "K_o = 1200 N/m"]
    assert mine and {r[0] for r in mine} == {str(len(figure.labels) - 1)}
    y = header.index("y")
    dy = float(mine[-1][y]) - float(mine[0][y])
    assert dy == pytest.approx(1200.0 * (0.2 - 0.3) / (400.0 + 1200.0), abs=1e-3)
    base = [r for r in rows if r[1] == shown]
    assert float(base[-1][y]) - float(base[0][y]) == pytest.approx(400.0 * (0.2 - 0.3) / 800.0, abs=1e-3)
