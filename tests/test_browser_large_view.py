"""A projector's or a small screen's view of the reproduced figure, in real Chromium: at 1280x720 and
1600x1000 *Large figure view* shows Fig. 9's two charts and Fig. 6's four whole, without scrolling, at
every *Text size*; the size chosen on the page makes the panel's text and the charts' axis fonts
larger by its factor; on a phone upright (393x727, where viser draws no floating panel) the button says
to turn the phone, and the text size chosen there enlarges the panel's text.

One server (opening on Fig. 9) and one page; the viewport is resized between the two sizes. What is
read is the page's own layout: each chart's box (``getBoundingClientRect``) inside the viewport and the
large view's scroll box not scrolling, none overlapping, and the computed font sizes (the panel's text,
a chart's title, uPlot's axis font). The screenshots go to the test's temporary folder.
"""

from __future__ import annotations

import pytest

from browser_util import CLOSE_TOASTS_JS, FRAMES_JS, OPEN_DROPDOWN_JS
from polling import wait_until

pytestmark = pytest.mark.browser

PRESET = "fig9"
SLOW_S = 180.0
# s for a Reproduce figure: its first run in the pool may compile the headless loop first (numba), minutes
# on a loaded 2-core machine (155 s measured at load 20)
FIGURE_S = 600.0
SIZES = ({"width": 1280, "height": 720}, {"width": 1600, "height": 1000})
PHONE = {"width": 393, "height": 727}
VIEWPORT = SIZES[0]
TEXT_SIZES = ("100 %", "150 %")  # the smallest and the largest (app/web/panel/figure_view.py: TEXT_SIZES)
# a click on the panel's button labelled ``text``, once it is enabled on the page (false until then)
CLICK_JS = """text => {
    const b = Array.from(document.querySelectorAll("button")).find(b => (b.innerText || "").trim() === text);
    if (!b || b.disabled) return false;
    b.click();
    return true;
}"""
# a click on the open dropdown's option ``text`` (false while it is not shown)
CHOOSE_JS = """text => {
    const o = Array.from(document.querySelectorAll('[role="option"]')).find(o => (o.innerText || "").trim() === text);
    if (!o) return false;
    o.click();
    return true;
}"""
# every drawn chart (wider than 100 px: not one being laid out): its box, its plot's height, its axis
# font, its title's size and text
CHARTS_JS = """() => Object.values((window.__viserTestpoints || {}).uplots || {})
    .map(({chart}) => chart)
    .map(c => ({box: c.root.getBoundingClientRect().toJSON(), plot: c.height, font: c.axes[1].font[1],
                title: parseFloat(getComputedStyle(c.root.querySelector('.u-title')).fontSize),
                text: c.root.querySelector('.u-title').textContent}))
    .filter(c => c.box.width > 100 && c.box.height > 0)"""
# the scroll boxes holding a chart of the large view (its title the panel's alone, "(a) ..."): how far each
# can scroll (none: nothing hidden)
SCROLL_JS = """() => {
    const out = [];
    for (const {chart} of Object.values((window.__viserTestpoints || {}).uplots || {})) {
        if (!(chart.root.querySelector('.u-title')?.textContent || '').startsWith('(')) continue;
        for (let el = chart.root.parentElement; el; el = el.parentElement)
            if (el.scrollHeight > el.clientHeight + 1 && getComputedStyle(el).overflowY !== "visible") {
                out.push(el.scrollHeight - el.clientHeight);
                break;
            }
    }
    return out;
}"""
PANEL_TEXT_JS = """() => {
    const p = Array.from(document.querySelectorAll(".mantine-Paper-root p")).find(el => el.offsetParent);
    return p ? parseFloat(getComputedStyle(p).fontSize) : null;
}"""
# a phone's bottom sheet opened, as a tap on its handle (false while there is none, or it is open already)
OPEN_SHEET_JS = """() => {
    const sheet = Array.from(document.querySelectorAll(".mantine-Paper-root")).find(p => {
        const s = getComputedStyle(p);
        return s.position === "fixed" && s.bottom === "0px";
    });
    const handle = sheet && Array.from(sheet.querySelectorAll("div"))
        .find(d => d.style.cursor === "pointer" && d.style.height === "3.5em");
    if (!handle || sheet.getBoundingClientRect().height > 3 * handle.getBoundingClientRect().height) return false;
    handle.click();
    return true;
}"""
# the text of the notifications on the page
TOASTS_JS = """() => Array.from(document.querySelectorAll(".mantine-Notification-root"))
    .map(n => n.innerText).join(" | ")"""


def _choose_text_size(page, session, choice: str) -> None:
    """*Text size* set to ``choice`` on the page, as a user does: the dropdown opened, the option clicked."""
    wait_until(lambda: page.evaluate(OPEN_DROPDOWN_JS, "Text size"), SLOW_S, "the Text size dropdown opened")
    wait_until(lambda: page.evaluate(CHOOSE_JS, choice), SLOW_S, f"the option {choice!r} clicked")
    wait_until(lambda: session.gui.figure.view.text_size.value == choice, SLOW_S, f"the server told {choice!r}")


def _reproduce(page, session, name: str) -> None:
    if session.preset_file.name != name:
        session.gui.preset.value = session.titles[session.names.index(name)]
        wait_until(lambda: session.preset_file.name == name and session.last_sample, SLOW_S, f"{name} loaded")
    wait_until(lambda: page.evaluate(CLICK_JS, "Reproduce figure"), SLOW_S, "Reproduce clicked")
    wait_until(lambda: session.figure is not None and session.figure.preset == name, FIGURE_S, f"{name}'s figure")


def _large_charts(page, size: dict, n: int, font_px: int) -> list[dict]:
    """The large view's ``n`` charts (titled "(a) ..." alone) once drawn at the axis font ``font_px``."""

    def drawn():
        charts = [c for c in page.evaluate(CHARTS_JS) if c["text"].startswith("(") and c["font"] == font_px]
        return charts if len(charts) == n else None

    return wait_until(drawn, SLOW_S, f"{n} large charts at a {font_px} px axis font, at {size}")


def test_large_view_shows_fig9_and_fig6_whole_at_both_sizes_and_text_sizes(page, session, tmp_path):
    """Each chart wholly inside the viewport, none overlapping, no scrolling, each plot at least 60 px
    high; the axis font 12 px at 100 % and 18 px at 150 %, the chart titles 1.5x larger."""
    shots = []
    for name, n in (("fig9", 2), ("fig6", 4)):
        _reproduce(page, session, name)
        page.evaluate(CLOSE_TOASTS_JS)
        for size in SIZES:
            page.set_viewport_size(size)
            cam = next(iter(session.view.clients())).camera
            wait_until(lambda: cam.image_height == size["height"], SLOW_S, "the resized canvas told")  # noqa: B023
            wait_until(lambda: page.evaluate(CLICK_JS, "Large figure view"), SLOW_S, "Large figure view clicked")
            titles = {}
            for choice in TEXT_SIZES:
                _choose_text_size(page, session, choice)
                factor = float(choice.split()[0]) / 100.0
                charts = _large_charts(page, size, n, round(12 * factor))
                page.evaluate(FRAMES_JS, 3)
                path = tmp_path / f"{name}_{size['width']}x{size['height']}_{choice.split()[0]}.png"
                page.screenshot(path=str(path))
                shots.append(path)
                for c in charts:
                    b = c["box"]
                    assert b["y"] >= 0 and b["y"] + b["height"] <= size["height"], f"{name} off the screen: {b}"
                    assert b["x"] >= 0 and b["x"] + b["width"] <= size["width"], f"{name} off the screen: {b}"
                    assert c["plot"] >= 60, f"{name}: a chart {c['plot']} px high at {size}, {choice}"
                boxes = [c["box"] for c in charts]
                apart = lambda a, b: (
                    min(a["right"], b["right"]) <= max(a["x"], b["x"]) + 1
                    or min(  # noqa: E731
                        a["bottom"], b["bottom"]
                    )
                    <= max(a["y"], b["y"]) + 1
                )
                assert all(apart(a, b) for i, a in enumerate(boxes) for b in boxes[i + 1 :]), f"{name}: overlap"
                assert min(b["width"] for b in boxes) >= 0.25 * size["width"], f"{name}: a chart too narrow"
                assert not page.evaluate(SCROLL_JS), f"{name} scrolls at {size}"
                titles[choice] = min(c["title"] for c in charts)
            assert titles[TEXT_SIZES[1]] == pytest.approx(1.5 * titles[TEXT_SIZES[0]], rel=0.05)
            _choose_text_size(page, session, TEXT_SIZES[0])
            wait_until(lambda: page.evaluate(CLICK_JS, "Close the large view"), SLOW_S, "Close clicked")
            wait_until(lambda: not session.figures.large_open, SLOW_S, "the large view closed")
    print("screenshots:", *shots, sep="\n  ")


def test_text_size_makes_the_panel_and_the_live_charts_text_larger(page, session):
    """The panel's text and the live charts' axis font follow the page's *Text size*: 1.25x at 125 %."""
    _choose_text_size(page, session, "100 %")
    before = wait_until(lambda: page.evaluate(PANEL_TEXT_JS), SLOW_S, "the panel's text")
    _choose_text_size(page, session, "125 %")
    wait_until(lambda: (page.evaluate(PANEL_TEXT_JS) or 0) >= 1.2 * before, SLOW_S, "the panel's text 1.25x")
    assert page.evaluate(PANEL_TEXT_JS) == pytest.approx(1.25 * before, rel=0.03)
    live = lambda: [c for c in page.evaluate(CHARTS_JS) if c["text"].startswith("x - x_d")]  # noqa: E731
    wait_until(lambda: live() and all(c["font"] == 15 for c in live()), SLOW_S, "the live x chart's axes at 15 px")
    _choose_text_size(page, session, "100 %")


def test_on_a_phone_the_button_says_turn_it_and_the_text_size_applies(page, session, tmp_path):
    """Upright, the large view cannot show (no floating panel in viser's phone layout): pressing the button
    says so and opens nothing; the sheet's *Text size* makes the panel's text 1.5x larger at 150 %."""
    page.set_viewport_size(PHONE)
    cam = next(iter(session.view.clients())).camera
    wait_until(lambda: cam.image_width == PHONE["width"], SLOW_S, "the phone's canvas told")
    page.evaluate(CLOSE_TOASTS_JS)
    wait_until(lambda: page.evaluate(OPEN_SHEET_JS), SLOW_S, "the bottom sheet opened")
    before = wait_until(lambda: page.evaluate(PANEL_TEXT_JS), SLOW_S, "the sheet's text")
    wait_until(lambda: page.evaluate(CLICK_JS, "Large figure view"), SLOW_S, "Large figure view tapped")
    wait_until(lambda: "turn the phone" in page.evaluate(TOASTS_JS), SLOW_S, "the notice to turn the phone")
    assert not session.figures.large_open
    _choose_text_size(page, session, "150 %")
    wait_until(lambda: (page.evaluate(PANEL_TEXT_JS) or 0) >= 1.4 * before, SLOW_S, "the sheet's text 1.5x")
    assert page.evaluate(PANEL_TEXT_JS) == pytest.approx(1.5 * before, rel=0.03)
    page.screenshot(path=str(tmp_path / "phone_150.png"))
    print("screenshot:", tmp_path / "phone_150.png")
    _choose_text_size(page, session, "100 %")
    page.set_viewport_size(VIEWPORT)
