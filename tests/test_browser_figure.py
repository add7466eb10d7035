"""The reproduced figure as a class reads it, in real Chromium at 1280x720: Reproduce's labelled progress
bar (the case being run) and Fig. 5's x-y chart (mm axes, equal scales, one colour per case, the LED).

One server (opening on Fig. 4) and one page for the module; each test presses the page's own button and reads what the
page holds: the panel's text, the progress bar's value, the uPlot charts' data
(``window.__viserTestpoints.uplots``).
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from vbic_demo.scenario import preset as preset_io
from vbic_demo.scenario.preset import load

import reference as ref
from browser_util import FRAMES_JS, switched
from polling import wait_until

pytestmark = pytest.mark.browser

PRESET = "fig4"  # served once for the module (conftest: page, session; ``app`` below)
LONG_S = 30.0  # s of each Fig. 4 case the module's server runs: a figure that lasts long enough to follow
VIEWPORT = {"width": 1280, "height": 720}


@pytest.fixture(scope="module")
def app(serve_module, tmp_path_factory):
    """Fig. 4 with LONG_S s per case (the shipped 6 s run compiled is over in a fraction of a second, before
    a page mid-frame has drawn its bar): the preset as a file of the same name, served from a folder of its own."""
    folder = tmp_path_factory.mktemp("presets")
    text = preset_io.resolve(PRESET).read_text()
    assert "duration = 6.0" in text
    (folder / f"{PRESET}.toml").write_text(text.replace("duration = 6.0", f"duration = {LONG_S}", 1))
    return serve_module(str(folder / f"{PRESET}.toml"))


SLOW_S = 120.0
# the progress bar and the label under it, read in one evaluation of the page
PROGRESS_JS = """() => {
    const bar = document.querySelector('[role="progressbar"]');
    const label = Array.from(document.querySelectorAll("p")).map(p => p.innerText || "")
        .find(t => t.startsWith("Reproducing"));
    return {value: bar ? Number(bar.getAttribute("aria-valuenow")) : null, label: label ?? null};
}"""
# from now on, each state of the page that shows the bar with its label: kept in window.__progressSeen as
# [bar %, label] (a MutationObserver: every state the DOM takes, however briefly, not what a poll catches)
WATCH_PROGRESS_JS = """() => {
    const read = READ;
    window.__progressSeen = [];
    const seen = () => {
        const got = read(), last = window.__progressSeen[window.__progressSeen.length - 1];
        if (got.value !== null && got.label !== null && !(last && last[0] === got.value && last[1] === got.label))
            window.__progressSeen.push([got.value, got.label]);
    };
    const all = {subtree: true, childList: true, attributes: true, characterData: true};
    new MutationObserver(seen).observe(document.body, all);
}""".replace("READ", PROGRESS_JS)
# a click on the panel's button labelled ``text`` (as a mouse's: the button's own click handler)
CLICK_JS = """text => Array.from(document.querySelectorAll("button"))
    .find(b => (b.innerText || "").trim() === text).click()"""
# the chart titled with ``part`` scrolled into view: its box on the page
CHART_BOX_JS = """part => {
    const chart = Object.values(window.__viserTestpoints.uplots).map(({chart}) => chart)
        .find(c => (c.root.querySelector('.u-title')?.textContent || '').includes(part));
    chart.root.scrollIntoView({block: "center"});
    const b = chart.root.getBoundingClientRect();
    return {x: b.x, y: b.y, width: b.width, height: b.height};
}"""
# every chart whose title holds ``part``: its series' labels, colours, data and scales
CHART_JS = """part => Object.values((window.__viserTestpoints || {}).uplots || {})
    .map(({chart}) => chart)
    .filter(chart => (chart.root.querySelector('.u-title')?.textContent || '').includes(part))
    .map(chart => ({labels: chart.series.slice(1).map(s => s.label),
                    strokes: chart.series.slice(1).map((s, i) => typeof s.stroke === 'function'
                        ? s.stroke(chart, i + 1) : s.stroke),
                    data: chart.data.map(d => Array.from(d, v => Number.isFinite(v) ? v : null)),
                    x: [chart.scales.x.min, chart.scales.x.max], y: [chart.scales.y.min, chart.scales.y.max],
                    width: chart.bbox.width, height: chart.bbox.height}))"""


def reference_path(phi: float) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 9 in task space (``reference.eq9_task_rk4``) for Fig. 5's case ``phi`` (rad): M_o, B_o, K_o times
    R(phi), the LED fixed 0.15 m along x from X_d; X - X_d in m over the preset's 3 s."""
    c, s = math.cos(phi), math.sin(phi)
    rot = np.array([[c, -s], [s, c]])
    impedance = ref.constant(rot * 0.5, rot * 10.0, rot * 50.0)
    led = lambda t: ((0.15, 0.0), (0.0, 0.0), (0.0, 0.0))  # noqa: E731
    return ref.eq9_task_rk4(3.0, led, (1.0, 1.0), (20.0, 20.0), (100.0, 100.0), 0.3, impedance, h=1e-3)


def reproduce(page, session, name: str) -> list[tuple[float, str]]:
    """Preset ``name`` on the page and its Reproduce pressed: what the progress bar and its label said
    while it ran, (bar %, label) as often as the page could be read."""
    if session.preset_file.name != name:
        before = session.sim
        session.gui.preset.value = session.titles[session.names.index(name)]
        wait_until(lambda: session.preset_file.name == name and switched(session, before), SLOW_S, f"{name} loaded")
    page.evaluate(FRAMES_JS, 3)  # (the page drawing again after the switch: it reads its bar as it comes)
    page.evaluate(WATCH_PROGRESS_JS)  # every state the page's DOM takes from here on (a fast run: a few)
    page.evaluate(CLICK_JS, "Reproduce figure")  # (a locator's click waits for a still page: minutes when loaded)
    wait_until(lambda: session.figure is not None and session.figure.preset == name, 300, f"{name}'s figure")
    wait_until(lambda: page.evaluate(PROGRESS_JS)["value"] is None, 60, "the bar to go once the figure is shown")
    return [(value, label) for value, label in page.evaluate("() => window.__progressSeen")]


def test_reproduce_shows_a_labelled_bar_with_the_case_being_run(page, session):
    """Fig. 4's three cases run one after another, each an equal share of the run: while case k of 3 runs
    the bar stands between 100 (k - 1) / 3 and 100 k / 3 %, and the label under it names case k by its preset label."""
    labels = [c.label for c in load("fig4").cases]
    seen = reproduce(page, session, "fig4")
    assert seen, "no progress bar with a label was seen while the figure ran"
    cases = []
    for value, text in seen:
        m = re.search(r"case (\d) of (\d), (.+?) · (\d+) %", text)
        assert m, f"the label says {text!r}"
        k, n, label, percent = int(m[1]), int(m[2]), m[3], int(m[4])
        assert n == len(labels) and label == labels[k - 1], text
        assert 100 * (k - 1) / n - 1 <= percent <= 100 * k / n + 1, text
        assert abs(value - percent) <= 1.5 or value == 0, f"bar {value} % beside {text!r}"  # (one frame apart)
        cases.append(k)
    assert cases == sorted(cases), f"the cases went back: {cases}"  # (a loaded page may show only one of them)
    wait_until(lambda: page.evaluate(PROGRESS_JS)["value"] is None, 60, "the bar to go once the figure is shown")


def test_fig5_is_an_xy_chart_in_mm_with_the_led(page, session, screenshot_path):
    """Fig. 5 (eq. 9 with F_o turned by R(phi)): the LED sits 150 mm from X_d along x, inside the sphere
    (r = 300 mm), so F_o pushes the end-point, at rest at X_d, along R(phi)(-x): each case's path leaves
    (0, 0) mm in that direction, and the path is eq. 9's (an independent integration, ``reference``).
    The chart: one series per case in its own colour, the LED a point at (150, 0) mm, equal x and y
    spans."""
    reproduce(page, session, "fig5")
    drawn = lambda: [c for c in page.evaluate(CHART_JS, "x-y path") if c["width"] > 0 and len(c["data"][0]) > 2]  # noqa: E731
    (chart,) = wait_until(drawn, 60, "the x-y chart drawn")
    labels = [c.label for c in load("fig5").cases]
    assert chart["labels"][: len(labels)] == labels
    assert len(set(chart["strokes"][: len(labels)])) == len(labels), "two cases share a colour"
    x = np.array(chart["data"][0], float)
    for i, label in enumerate(labels):
        y = np.array([np.nan if v is None else v for v in chart["data"][i + 1]], float)
        path = np.column_stack([x, y])[np.isfinite(y)]
        assert len(path) > 50, f"{label}: {len(path)} points"
        assert np.linalg.norm(path[0]) < 0.5, f"{label} starts at {path[0]} mm, not at X_d"
        phi = math.radians(float(label.split("=")[1].split()[0]))
        t, ref_path = reference_path(phi)
        end, far = 1e3 * ref_path[-1], 1e3 * np.linalg.norm(ref_path, axis=1).max()
        assert np.linalg.norm(path[-1] - end) < 2.0, f"{label} ends at {path[-1]} mm, eq. 9 at {end}"
        assert abs(np.linalg.norm(path, axis=1).max() - far) < 2.0, f"{label}: farthest from X_d {far:.1f} mm by eq. 9"
        away = ref_path[np.argmax(np.linalg.norm(ref_path, axis=1) > 2e-3)]  # eq. 9's first 2 mm: along R(phi)(-x)
        assert away @ (-math.cos(phi), -math.sin(phi)) > 0.0
    led = [i for i, name in enumerate(chart["labels"]) if name.startswith("object")]
    assert len(led) == 1
    led_y = [(xv, v) for xv, v in zip(x, chart["data"][led[0] + 1]) if v is not None]
    assert led_y and np.allclose(led_y[0], (150.0, 0.0), atol=0.5), f"the LED at {led_y} mm"
    (x0, x1), (y0, y1) = chart["x"], chart["y"]
    assert abs((x1 - x0) - (y1 - y0)) < 1e-6 * (x1 - x0) and x0 < 0.0 < 150.0 < x1, (chart["x"], chart["y"])
    assert abs(chart["width"] - chart["height"]) < 0.2 * chart["width"], "x and y not drawn at equal scales"
    box = page.evaluate(CHART_BOX_JS, "x-y path")
    page.screenshot(path=str(screenshot_path), clip=box)
