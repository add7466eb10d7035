"""Issue 8 in real Chromium: what a teacher sees after each action.

One server and one browser tab for the module (Chromium with software WebGL is slow to start);
each test drives the app the way a user does (the GUI handles post the same events a click
does, plot double-clicks and button clicks go through the mouse) and reads what the page shows:
the charts' scales from ``window.__viserTestpoints.uplots``, the panel's text, the scene.
"""

from __future__ import annotations

import os
import time

import pytest

from browser_util import CHARTS_JS, CHROMIUM, CHROMIUM_ARGS, CLOSE_TOASTS_JS, chromium_available, free_port, wait_for

if not os.environ.get("CI") and not chromium_available():
    pytest.skip("chromium is not installed (the browser tests run in CI)", allow_module_level=True)

import numpy as np  # noqa: E402
from playwright.sync_api import sync_playwright  # noqa: E402

from vbic_demo.web.events import PlayPressed, ResetPressed  # noqa: E402
from vbic_demo.web.plots import LIVE_SPAN_S, PANELS, panel_columns  # noqa: E402
from vbic_demo.web.server import DemoServer  # noqa: E402

LIVE_TITLES = [p.title for p in PANELS]
LAG_S = 40.0  # s of wall time the page may take to show a sample (software WebGL on a loaded 2-core machine)


@pytest.fixture(scope="module")
def app():
    srv = DemoServer(host="127.0.0.1", port=free_port(), preset="fig4")
    try:
        yield srv
    finally:
        srv.close()


@pytest.fixture(scope="module")
def page(app):
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS, headless=True)
        try:
            pg = browser.new_page(viewport={"width": 1600, "height": 1000})
            pg.set_default_timeout(180_000)  # a loaded 2-core machine stalls software WebGL pages > 30 s
            errors: list[str] = []
            pg.on("pageerror", lambda err: errors.append(str(err)))
            pg.goto(app.url)
            wait_for(lambda: len(app.sessions) == 1, 20, "the browser's session")
            yield pg
            assert not errors, f"JavaScript errors in the page: {errors}"
        finally:
            browser.close()


@pytest.fixture(scope="module")
def session(app, page):
    (s,) = app.sessions.values()
    wait_for(lambda: s.last_sample, 10, "the simulation to step")
    page.evaluate(CLOSE_TOASTS_JS)
    return s


def live_charts(page) -> list[dict]:
    return [c for c in page.evaluate(CHARTS_JS) if c["title"] in LIVE_TITLES]


def _poll(check, what: str) -> None:
    """Retry ``check()`` (a list of problems) for up to LAG_S s of wall time; fail with the last."""
    deadline = time.monotonic() + LAG_S
    problems = check()
    while problems and time.monotonic() < deadline:
        time.sleep(0.2)
        problems = check()
    assert not problems, f"after {what}: " + "; ".join(problems)


def assert_live_window(page, session, what: str, fresh: bool = False) -> None:
    """Every live chart's x scale is [-10 s, 0] (t - now), and its newest point is the newest sample.

    With ``fresh``, the second half pauses the simulation (and plays again if it was playing): then the newest
    sample stops changing, and however late the loaded browser renders, it must come to show it.
    """

    def window():
        charts = live_charts(page)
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
    if playing:
        session.post(PlayPressed())
        wait_for(lambda: not session.pacing.playing, 5, "the pause")
        time.sleep(0.1)
    newest = session.history.window()[-1:]
    x_d = session.sim.x_desired_world

    def newest_shown():
        by_title = {c["title"]: c for c in live_charts(page)}
        problems = []
        for panel in PANELS:
            want = [float(col[0]) for col in panel_columns(panel, newest, x_d)]
            got = by_title[panel.title]["last"]
            if not np.allclose(got, want, rtol=1e-9, atol=1e-12):
                problems.append(f"{panel.title}: newest point {got}, newest sample (t = {newest[0, 0]:.3f} s) {want}")
        return problems

    _poll(newest_shown, what)
    if playing:
        session.post(PlayPressed())


def test_live_plots_keep_the_present(page, session):
    g = session.gui
    time.sleep(1.0)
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
    for what, act in actions:
        act()
        time.sleep(1.5)
        assert_live_window(page, session, what, fresh=what.startswith("preset"))
    # the long run: past the 10 s window, the window slides
    time.sleep(max(0.0, LIVE_SPAN_S + 1.0 - session.sim.t))
    assert_live_window(page, session, "more than 10 s")
    # a drag-zoom on one plot, then a double-click on each: all back to the last 10 s
    over = page.locator(".uplot .u-over")
    box = over.first.bounding_box()
    page.mouse.move(box["x"] + 0.3 * box["width"], box["y"] + 0.5 * box["height"])
    page.mouse.down()
    page.mouse.move(box["x"] + 0.6 * box["width"], box["y"] + 0.5 * box["height"], steps=4)
    page.mouse.up()
    time.sleep(0.5)
    for i in range(over.count()):
        over.nth(i).dblclick()
    time.sleep(1.0)
    assert_live_window(page, session, "a drag-zoom and double-clicks", fresh=True)
