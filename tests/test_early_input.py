"""An input sent the moment its control reaches the tab is taken: a user who clicks at once loses nothing.

A session builds its panel and scene (seconds on a loaded machine) before the page gets any of it, in one
atomic batch (``app/web/session/session.py``): every control the tab sees already has its callback and
the preset's value, and what the user does while the session is still starting waits in its inbox for
its first tick. (A control that reached the page before its callback was attached took a press as
nothing; a slider moved at once was written back to the preset's value.)
"""

from __future__ import annotations

import asyncio

from vbic_demo.bench.ws_client import HeadlessClient
from vbic_demo.scenario import preset as preset_io

from polling import until
from tabs import read_until

SLIDER, BUTTON = "K_o (N/m)", "Reproduce figure"


def test_a_slider_and_a_press_sent_the_moment_their_controls_arrive_are_both_taken(serve):
    """fig4 opens on a case with K_o = 100 N/m; the tab sets K_o = 150 N/m and presses *Reproduce figure*
    in the same instant its controls arrive: the figure starts (the button greys out while it runs),
    and the simulation and the slider take K_o = 150 N/m (eq. 8's virtual stiffness, its x-x entry)."""
    opening = preset_io.load("fig4")
    ko = float(opening.cases[opening.opening.case_index].params.virtual.K[0, 0]) + 50.0
    server = serve("fig4")

    async def scenario():
        async with HeadlessClient(server.port) as tab:
            greyed = []  # the button's "disabled" updates, as the tab gets them

            def observe(m: dict) -> None:
                if m["type"] == "GuiUpdateMessage" and m["uuid"] == tab.controls.get(BUTTON):
                    greyed.append(m["updates"].get("disabled") is True)

            tab.on_message.append(observe)
            while not {SLIDER, BUTTON} <= set(tab.controls):  # a frame at a time: act once they are there
                await tab.read_for(0.005)
            await tab.set_control(SLIDER, ko)
            await tab.set_control(BUTTON, True)
            assert await read_until(tab, lambda: any(greyed), 60.0), f"the press was lost: {tab.notifications}"
            (session,) = server.sessions.values()
            slider = session.gui.pairs["ko"][0]
            assert await until(lambda: session.sim.params.virtual.K[0, 0] == ko and slider.value == ko, 30.0), (
                f"K_o is {session.sim.params.virtual.K[0, 0]} N/m, its slider {slider.value}, not the {ko} sent"
            )
            assert session.figures.running or session.figure is not None

    asyncio.run(scenario())
