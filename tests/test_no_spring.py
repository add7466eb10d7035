"""K_e = 0, the slider's own minimum: no spring pulls the end-point back to X_d.

Eq. 9 at rest, K_e dX = K_o dX_o, then fixes no dX: a fixed object pushes the end-point until the
sphere's surface reaches it (dX_o = 0) and it stays wherever that happens. Along a principal axis,
from rest at X_d, that is dX = d − r sgn d, eq. 14's K_o (d − r) / (K_e + K_o) at K_e = 0. The law
runs; the read-out says the static position is undefined (it used to invert K_e: "internal error:
LinAlgError: Singular matrix", and the run paused, for every tab in ``--shared``).
"""

from __future__ import annotations

import asyncio

import numpy as np
import pytest

import vbic_demo as vb
from vbic_demo.exceptions import ParameterError
from vbic_demo.run import analysis
from vbic_demo.scenario import preset
from vbic_demo.web.panel.readout_text import analysis_markdown

from polling import until
from tabs import close, open_tab

NO_SPRING = {"endpoint.K": [0.0, 0.0]}
UNDEFINED = "Static dX for the object held here: undefined (K_e = 0 on x, y"


def test_with_no_spring_the_arm_rests_where_the_sphere_lets_go(simulate):
    """Fig. 9's LED at d = 0.2 m along y, r = 0.3 m, K_e = 0: dy → d − r = −0.1 m, the object on
    the sphere's surface (|X_o − X| = r), no force left; x stays."""
    run = simulate("fig9", NO_SPRING)
    x, y, yo = run.column("x"), run.column("y"), run.column("yo")
    assert y[-1] - y[0] == pytest.approx(0.2 - 0.3, abs=1e-3)
    assert yo[-1] - y[-1] == pytest.approx(0.3, abs=1e-3)
    assert abs(x[-1] - x[0]) < 1e-3
    assert abs(run.column("fo_y")[-1]) < 0.05  # N: K_o dX_o with dX_o → 0 (400 N/m × 1e-4 m)


def test_the_readout_says_the_static_position_is_undefined_inside_and_outside():
    params = preset.load("fig9", NO_SPRING).cases[0].params
    for inside in (True, False):
        text = analysis_markdown(params, 0.0026, 0.1, np.array([0.0, 0.2]), None, held_inside=inside)
        assert UNDEFINED in text and "no spring pulls the end-point back to X_d" in text
        assert "| y | 29 | 220 | 400 |" in text  # eq. 14's totals inside: M_e + M_o, B_e + B_o, 0 + K_o
    with pytest.raises(ParameterError, match="endpoint.K: no static position: K_e = 0 on x, y"):
        analysis.static_displacement(params, np.array([0.0, 0.2]))
    one_axis = preset.load("fig9", {"endpoint.K": [0.0, 400.0]}).cases[0].params
    assert analysis.no_static_position(one_axis).startswith("K_e = 0 on x:")
    assert analysis.no_static_position(preset.load("fig9").cases[0].params) is None


def test_the_api_gives_no_static_displacement_and_says_why():
    result = vb.analysis("fig9", set=NO_SPRING)
    assert result.static_displacement is None
    assert any(w.startswith("no static position: K_e = 0 on x, y") for w in result.warnings)
    np.testing.assert_allclose(result.K, [400.0, 400.0])  # K = K_e + K_o


def test_in_shared_mode_a_tab_setting_k_e_to_zero_pauses_no_one(serve):
    """One simulation for every tab: one tab moves K_e to 0; the run plays on, the other tab keeps
    receiving frames, and the read-out every tab sees says the static position is undefined."""
    srv = serve("fig9", shared=True)

    async def scenario():
        setter, watcher = await open_tab(srv, gizmo=False), await open_tab(srv, gizmo=False)
        (session,) = srv.sessions.values()
        stop = asyncio.Event()

        async def keep_reading(tab):  # both tabs read their frames all along, as pages do
            while not stop.is_set():
                await tab.read_for(0.1)

        readers = [asyncio.create_task(keep_reading(tab)) for tab in (setter, watcher)]
        await setter.set_control("K_e (N/m)", 0.0)
        assert await until(lambda: session.sim.params.endpoint.K[0, 0] == 0.0, 30.0), "K_e never applied"
        t0, frames0 = session.sim.t, watcher.frames
        playing_on = await until(lambda: session.sim.t > t0 + 1.0 and watcher.frames > frames0 + 5, 60.0)
        shown = await until(lambda: UNDEFINED in session.gui.readout.content, 30.0)
        stop.set()
        await asyncio.gather(*readers)
        assert playing_on, f"the run stopped: t {t0:.2f} → {session.sim.t:.2f} s, error {session.error!r}"
        assert shown, session.gui.readout.content
        assert session.pacing.playing and session.error is None
        notes = setter.notifications + watcher.notifications
        assert not [n for n in notes if "paused" in n.lower() or "error" in n.lower()], notes
        for tab in (setter, watcher):
            await close(tab)

    asyncio.run(scenario())
