"""How the app opens each preset: a *Try this* line for every one, and the case that shows the effect."""

from __future__ import annotations

import asyncio
import math

import pytest

from vbic_demo.bench.ws_client import HeadlessClient
from vbic_demo.scenario import preset
from vbic_demo.scenario.resources import preset_names

from tabs import close, read_until


@pytest.mark.parametrize("name", preset_names())
def test_every_shipped_preset_has_a_try_this_line(name):
    loaded = preset.load(name)
    assert len(loaded.opening.try_this) > 40, f"{name}: no usable 'Try this' line"


def test_camera_latency_opens_on_a_case_beyond_eq_14s_delay_free_overshoot(simulate):
    """Without delay, eq. 9 with the LED fixed 0.2 m ahead (r = 0.3 m) is
    (M_e + M_o) ẍ + (B_e + B_o) ẋ + (K_e + K_o) x = K_o (0.2 − r): 1.5 ẍ + 30 ẋ + 600 x = −50, a step
    to −83.3 mm with ζ = 0.5, peak −83.3 (1 + e^(−πζ/√(1−ζ²))) = −96.9 mm. The opened case must
    overshoot clearly beyond that (its delay is what the preset teaches)."""
    loaded = preset.load("camera_latency")
    opened = loaded.opening.case_index
    m, b, k = 1.5, 30.0, 600.0
    zeta = b / (2.0 * math.sqrt(k * m))
    assert zeta == pytest.approx(0.5)
    final = 500.0 * (0.2 - 0.3) / k
    peak_eq14 = final * (1.0 + math.exp(-math.pi * zeta / math.sqrt(1.0 - zeta**2)))
    run = simulate("camera_latency", case=opened)
    dx = run.column("x") - run.column("x")[0]
    assert dx.min() < 1.3 * peak_eq14, (loaded.cases[opened].label, dx.min(), peak_eq14)
    # the delay-free case does follow eq. 14 (so the comparison means what it says)
    free = simulate("camera_latency", case=[c.label for c in loaded.cases].index("latency 0 ms"))
    free_dx = free.column("x") - free.column("x")[0]
    assert free_dx.min() == pytest.approx(peak_eq14, abs=1.5e-3)


def test_a_tab_opening_camera_latency_shows_its_case_and_try_this(serve):
    srv = serve("camera_latency")
    loaded = preset.load("camera_latency")
    texts: list[str] = []

    def keep_markdown(message):
        for props in (message.get("props"), message.get("updates")):
            if isinstance(props, dict) and isinstance(props.get("_markdown"), str):
                texts.append(props["_markdown"])

    async def scenario():
        tab = HeadlessClient(srv.port)
        tab.on_message.append(keep_markdown)
        await tab.__aenter__()
        try:
            shown = await read_until(
                tab,
                lambda: (
                    "Sweep case" in tab.controls
                    and tab.value("Sweep case") == loaded.cases[loaded.opening.case_index].label
                    and any("Try this" in t for t in texts)
                ),
                20.0,
            )
            return shown, tab.values.get(tab.controls.get("Sweep case"))
        finally:
            await close(tab)

    shown, case = asyncio.run(scenario())
    assert shown, (case, [t[:60] for t in texts if "Try" in t])
    assert case == "latency 100 ms"
    assert any(loaded.opening.try_this in t for t in texts)
