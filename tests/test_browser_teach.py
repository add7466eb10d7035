"""The teacher's tools in real Chromium: what a teacher sees after each action.

One server and one browser tab for the module (Chromium with software WebGL is slow to start);
each test drives the app the way a user does (the GUI handles post the same events a click
does, plot double-clicks and button clicks go through the mouse) and reads what the page shows:
the charts' scales from ``window.__viserTestpoints.uplots``, the panel's text, the scene.
"""

from __future__ import annotations

import time

import numpy as np
import pytest

from vbic_demo.web.panel import events as ev
from vbic_demo.web.panel.events import PlayPressed, ResetPressed
from vbic_demo.web.panel.plots import LIVE_SPAN_S, PANELS, panel_columns

from browser_util import CHARTS_JS, CLOSE_TOASTS_JS, FRAMES_JS, click_button, download_by_click, switched
from polling import wait_until

pytestmark = pytest.mark.browser  # each test here drives Chromium

PLANAR_PANELS = [p for p in PANELS if not p.spatial]  # (the z chart is shown for a 3-D arm only)
LIVE_TITLES = [p.title for p in PLANAR_PANELS]
LAG_S = 120.0  # s of wall time the page may take to show a sample (software WebGL on a loaded 2-core machine)


@pytest.fixture(scope="module")
def app(serve_module):
    return serve_module("fig4")


@pytest.fixture(scope="module")
def page(app, chromium):
    # 1280x720, the projector's (the opening test looks at 1600x1000 too): software WebGL costs a core at 1600x1000
    with chromium.page(app.url, {"width": 1280, "height": 720}) as pg:
        wait_until(lambda: len(app.sessions) == 1, 20, "the browser's session")
        yield pg


@pytest.fixture(scope="module")
def session(app, page):
    (s,) = app.sessions.values()
    # up to 60 s, as test_browser's: on a fresh checkout each physics worker first compiles the kernel
    # (~2 s of CPU each; at the suite's start four workers and two Chromiums share the two cores)
    wait_until(lambda: s.last_sample, 60, "the simulation to step")
    page.evaluate(CLOSE_TOASTS_JS)
    return s


# the i-th plot area (.u-over) scrolled into view; its box in page pixels
OVER_BOX_JS = """i => {
    const el = document.querySelectorAll(".uplot .u-over")[i];
    el.scrollIntoView({block: "center"});
    const b = el.getBoundingClientRect();
    return {x: b.x, y: b.y, width: b.width, height: b.height};
}"""


def live_charts(page) -> list[dict]:
    return [c for c in page.evaluate(CHARTS_JS) if c["title"] in LIVE_TITLES]


def _poll(check, what: str) -> None:
    """Retry ``check()`` (a list of problems) for up to LAG_S s of wall time; fail with the last."""
    deadline = time.monotonic() + LAG_S
    problems = check()
    while problems and time.monotonic() < deadline:
        time.sleep(0.05)
        problems = check()
    assert not problems, f"after {what}: " + "; ".join(problems)


def assert_live_window(page, session, what: str, fresh: bool = False) -> None:
    """Every live chart's x scale is [-10 s, 0] (t - now), and its newest point is the newest sample.

    With ``fresh``, the second half pauses the simulation (and plays again if it was playing): then the newest
    sample stops changing, and however late the loaded browser renders, it must come to show it.
    """

    def window(charts=None):
        charts = live_charts(page) if charts is None else charts
        if len(charts) != len(LIVE_TITLES):
            return [f"{len(charts)} live charts, expected {len(LIVE_TITLES)}"]
        problems = []
        for c in charts:
            if c["n"] < 3 or (c["t0"], c["t1"]) != (-LIVE_SPAN_S, 0.0):
                problems.append(f"{c['title']}: data t - now {c['t0']}..{c['t1']} ({c['n']} points)")
            elif abs(c["xmin"] + LIVE_SPAN_S) > 1e-9 or abs(c["xmax"]) > 1e-9:
                problems.append(f"{c['title']}: x shows {c['xmin']:.3f}..{c['xmax']:.3f} s, not -10..0")
        return problems

    _poll(window, what)
    if not fresh:
        return
    playing = session.pacing.playing
    for _ in range(5):  # the loop may still be applying the action (a new history) when the queue is empty
        # (a preset, a case or a reset starts the history again: let it have a few samples)
        wait_until(lambda: len(session.history.window()) >= 3, 30, f"samples after {what}")
        if playing:
            session.post(PlayPressed())
            wait_until(lambda: not session.pacing.playing, 30, "the pause")
            time.sleep(0.1)
        newest = session.history.window()[-1:]
        if len(newest) or not playing:
            break
        session.post(PlayPressed())  # the history restarted under the pause: play on and take it again
        wait_until(lambda: session.pacing.playing, 30, "play")
    assert len(newest), f"after {what}: no sample to compare the charts with"
    x_d = session.sim.x_desired_world

    def newest_shown():  # on one read of the page: the window, and the newest sample in it
        charts = live_charts(page)
        problems = window(charts)
        if problems:
            return problems
        by_title = {c["title"]: c for c in charts}
        for panel in PLANAR_PANELS:
            want = [float(col[0]) for col in panel_columns(panel, newest, x_d)]
            got = by_title[panel.title]["last"]
            if not np.allclose(got, want, rtol=1e-9, atol=1e-12):
                problems.append(f"{panel.title}: newest point {got}, newest sample (t = {newest[0, 0]:.3f} s) {want}")
        return problems

    _poll(newest_shown, what)
    if playing:
        session.post(PlayPressed())
        wait_until(lambda: session.pacing.playing, 30, "play on")


def _texts(page) -> str:
    return page.evaluate("() => document.body.innerText")


def _preset(session, prefix: str) -> None:
    """Choose a preset as the dropdown does; return once the loop has written its values into the panel and
    its simulation has stepped (a later tick: the loop's own snapshot of the new simulation)."""
    if session.preset_file.base.title.startswith(prefix):
        return  # already shown (choosing it again is no change of the dropdown)
    before = session.sim
    session.gui.preset.value = next(t for t in session.titles if t.startswith(prefix))
    wait_until(
        lambda: session.preset_file.base.title.startswith(prefix) and switched(session, before),
        20,
        f"preset {prefix} loaded and stepping",
    )


def test_opening_shows_the_effect_and_the_panel_explains_it(page, session, tmp_path):
    """Fig. 4 opens oscillating on K_o = 100 N/m: the arm gives way (static balance K_e dX = K_o dX_o,
    so dX < 0 while the LED is inside) within a few seconds; the try-this line and scene key show."""
    g = session.gui
    assert session.case.label == "K_o = 100 N/m" and session.motion_mode == "oscillate"
    x0 = session.sim.x0_world[0]
    wait_until(
        lambda: session.last_sample and session.last_sample.inside and session.last_sample.x_ee_world[0] < x0 - 0.01,
        10,
        "the end-point to give way (10 mm) while the LED is inside",
    )
    assert session.scene.spring.visible or not session.last_sample.inside  # the spring-damper dX_o, drawn inside
    wait_until(lambda: "Try this:" in _texts(page) and "Scene key" in _texts(page), 30, "the try-this line and key")
    # presets in figure order, Fig. 5 opens on phi = 0
    figures = [n for n in session.names if n in ("fig4", "fig5", "fig6", "fig9", "fig10")]
    assert figures == ["fig4", "fig5", "fig6", "fig9", "fig10"] and list(g.preset.options) == session.titles
    _preset(session, "Fig. 5:")
    assert session.case.label == "phi = 0 deg" and g.phi_deg.value == 0.0
    # typing a value equal to a case shows that case; another value says "edited"
    _preset(session, "Fig. 4")
    ko = g.pairs["ko"][0]
    for value, shown in ((50.0, "K_o = 50 N/m"), (55.0, "(edited"), (100.0, "K_o = 100 N/m")):
        ko.value = value
        wait_until(lambda shown=shown: g.case.value.startswith(shown), 10, f"the case shown for K_o = {value}")
    for size in ((1280, 720), (1600, 1000)):
        page.set_viewport_size({"width": size[0], "height": size[1]})
        page.evaluate(FRAMES_JS, 3)  # frames drawn at the new size
        page.screenshot(path=str(tmp_path / f"opening_{size[0]}x{size[1]}.png"), timeout=120_000)
    page.set_viewport_size({"width": 1280, "height": 720})


def test_paused_clock_readout_and_camera_lock(page, app, session):
    g = session.gui
    _preset(session, "Fig. 9:")  # the LED sits inside the sphere from t = 0
    wait_until(lambda: "Static dX for the object held here: (" in g.readout.content, 10, "the static dX read-out")
    session.post(ev.FloorClicked((session.sim.x0_world[0] + 1.0, session.sim.x0_world[1] - 1.0)))  # far outside
    wait_until(lambda: "none (the object is outside" in g.readout.content, 10, "the static dX to clear")
    session.post(PlayPressed())
    wait_until(lambda: not session.pacing.playing, 30, "the pause")
    t = session.sim.t
    session.post(ev.SingleStepPressed())
    wait_until(lambda: session.sim.t > t, 5, "the single step")
    clock = f"t = {session.sim.t:.3f} s"
    wait_until(lambda: clock in _texts(page), 30, f"'{clock}' in the status")
    session.post(PlayPressed())
    # the locked camera returns to top-down after an orbit; with Orbit ticked it stays
    client = app.server.get_clients()[next(iter(app.sessions))]
    look = np.array(client.camera.look_at)
    client.camera.position = (look[0] + 1.0, look[1], 0.5)
    tilted = time.monotonic()
    wait_until(
        lambda: (
            -(np.array(client.camera.look_at) - client.camera.position)[2]
            / np.linalg.norm(np.array(client.camera.look_at) - client.camera.position)
            > 0.99
        ),
        20,
        "the camera back to top-down",
    )
    relock_s = time.monotonic() - tilted  # how long the lock took to act, round trip through the page
    g.orbit.value = True
    wait_until(session.events.empty, 5, "the loop to take the earlier camera reports")
    tilt = (look[0] + 1.0, look[1], 0.5)
    reported: list[float] = []  # the height of each camera the page reports from here on

    async def report(camera) -> None:  # (async: run as the report lands, before a later one replaces it)
        reported.append(float(camera.position[2]))

    client.camera.on_update(report)

    def tilted_in_place() -> bool:  # the page's own report (a set position is the server's copy at once)
        if any(abs(z - tilt[2]) < 0.05 for z in reported):
            return True
        client.camera.position = tilt  # a report the page sent before it had the tilt can still land once
        return False

    client.camera.position = tilt
    wait_until(tilted_in_place, 60, "the tilted camera reported back by the page", period=0.5)
    time.sleep(min(5.0, max(1.0, 3.0 * relock_s)))  # three times what the lock needed to act: it does not
    assert client.camera.position[2] < 0.6  # left where the user put it
    g.orbit.value = False


def test_reproduce_figure_downloads_and_clears(page, app, session, tmp_path):
    _preset(session, "Fig. 9:")
    page.evaluate(CLOSE_TOASTS_JS)
    wait_until(lambda: "Reproduce figure" in _texts(page), 60, "the panel")
    click_button(page, "Reproduce figure")
    wait_until(lambda: session.figures.running, 20, "the run to start")
    assert session.gui.reproduce.disabled  # one run per tab: the button is off while it runs
    session.post(ev.ReproducePressed())  # a click that still got through is refused
    wait_until(lambda: session.figure is not None, 120, "the figure")
    titles = lambda: [c["title"] for c in page.evaluate(CHARTS_JS)]  # noqa: E731
    wait_until(
        lambda: any("(a) dy(t)" in t for t in titles()) and any("(b) e_y(t)" in t for t in titles()),
        30,
        "Fig. 9 (a) and (b) in the panel",
    )
    client = app.server.get_clients()[next(iter(app.sessions))]
    csv = download_by_click(page, client, "Download CSV", "fig9.csv")  # one click (a second if unheard)
    path = tmp_path / csv.suggested_filename
    csv.save_as(path)
    assert path.read_text().startswith("case,label,t,x,y,")
    png = tmp_path / "fig9.png"
    download_by_click(page, client, "Download PNG", png.name).save_as(png)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    page.screenshot(path=str(tmp_path / "figure.png"), full_page=True, timeout=120_000)
    _preset(session, "Fig. 4")  # the figure belongs to Fig. 9: gone
    wait_until(lambda: not any("(a) dy(t)" in t for t in titles()), 30, "the Fig. 9 figure to clear")
    assert session.figure is None and session.gui.download.disabled


def test_live_plots_keep_the_present(page, session):
    """After every action the live charts show the last 10 s (t - now) and come to show the newest sample:
    each action is applied (the loop has drained its event) before the page is read, then paused on."""
    g = session.gui
    assert_live_window(page, session, "opening", fresh=True)
    actions = [
        ("motion = oscillate", lambda: setattr(g.motion, "value", "oscillate")),
        (
            "preset = Fig. 9",
            lambda: setattr(g.preset, "value", next(t for t in session.titles if t.startswith("Fig. 9"))),
        ),
        ("case 2", lambda: setattr(g.case, "value", g.case.options[2])),
        ("speed 2x", lambda: setattr(g.speed, "value", 2.0)),
        ("anisotropic", lambda: setattr(g.anisotropic, "value", True)),
        ("reset", lambda: session.post(ResetPressed())),
        ("speed 0.1x", lambda: setattr(g.speed, "value", 0.1)),
        (
            "preset = Fig. 4",
            lambda: setattr(g.preset, "value", next(t for t in session.titles if t.startswith("Fig. 4"))),
        ),
        ("speed 1x", lambda: setattr(g.speed, "value", 1.0)),
        ("pause", lambda: session.post(PlayPressed())),
        ("play", lambda: session.post(PlayPressed())),
    ]
    playing_after = {"pause": False, "play": True}
    for what, act in actions:
        act()
        wait_until(session.events.empty, 20, f"the loop to apply '{what}'")
        if what in playing_after:  # (the queue is empty once the loop took the event, before a pause is applied:
            # it first waits up to 1 s for the worker's last samples; read then, the session looked still playing)
            wait_until(lambda want=playing_after[what]: session.pacing.playing == want, 30, f"'{what}' applied")
        assert_live_window(page, session, what, fresh=True)
    # the long run: past the 10 s window, the window slides (at 2x, as the speed slider allows)
    g.speed.value = 2.0
    wait_until(lambda: session.sim.t > LIVE_SPAN_S + 1.0, 60, f"t > {LIVE_SPAN_S + 1.0:.0f} s")
    assert_live_window(page, session, "more than 10 s")
    # a drag-zoom on one plot, then a double-click on each: all back to the last 10 s
    # (the plot areas located in one read of the page each: Playwright's locator calls first wait for the
    # element to hold still over animation frames, 20-70 s each on a loaded machine)
    box = page.evaluate(OVER_BOX_JS, 0)
    page.mouse.move(box["x"] + 0.3 * box["width"], box["y"] + 0.5 * box["height"])
    page.mouse.down()
    page.mouse.move(box["x"] + 0.6 * box["width"], box["y"] + 0.5 * box["height"], steps=2)
    page.mouse.up()
    time.sleep(0.5)
    for i in range(page.evaluate("() => document.querySelectorAll('.uplot .u-over').length")):
        box = page.evaluate(OVER_BOX_JS, i)  # the mouse's double-click at the plot's centre, as a user does
        page.mouse.dblclick(box["x"] + 0.5 * box["width"], box["y"] + 0.5 * box["height"])
    assert_live_window(page, session, "a drag-zoom and double-clicks", fresh=True)
    g.speed.value = 1.0
