"""K_e dragged to the slider's own minimum, 0, in real Chromium: the run plays on and the read-out
says the static position is undefined (eq. 9 at rest, K_e dX = K_o dX_o, fixes no dX with K_e = 0;
it used to pause the run with "internal error: LinAlgError: Singular matrix").

The slider is moved as a keyboard user does (its thumb focused, Home: the minimum); what is checked
is what the page shows: the status line's clock moving on, the read-out's text, no pause.
"""

from __future__ import annotations

import re

import pytest

from browser_util import CLOSE_TOASTS_JS
from polling import wait_until

pytestmark = pytest.mark.browser  # drives Chromium

# the slider's thumb of the control labelled so (viser's label names the slider's root by ``for``)
THUMB_JS = """label => {
    const l = [...document.querySelectorAll("label")].find(e => e.textContent === label);
    return l ? '[id="' + l.htmlFor + '"] [role=slider]' : null;
}"""
CLOCK = re.compile(r"t = +([0-9.]+) s · playing")


def _text(page) -> str:
    return page.evaluate("() => document.body.innerText")


def _clock(page) -> float | None:
    found = CLOCK.search(_text(page))
    return float(found.group(1)) if found else None


def test_k_e_at_zero_keeps_the_run_playing_and_says_there_is_no_static_position(serve, chromium):
    app = serve("fig9")  # the LED sits inside the sphere from t = 0
    with chromium.page(app.url, {"width": 1280, "height": 720}) as page:
        session = wait_until(lambda: next(iter(app.sessions.values()), None), 30, "the browser's session")
        wait_until(lambda: session.last_sample, 60, "the simulation to step")
        page.evaluate(CLOSE_TOASTS_JS)
        thumb = page.locator(wait_until(lambda: page.evaluate(THUMB_JS, "K_e (N/m)"), 60, "the K_e slider"))
        thumb.focus()
        page.keyboard.press("Home")
        wait_until(lambda: thumb.get_attribute("aria-valuenow") == "0", 30, "the slider at 0")
        wait_until(lambda: session.sim.params.endpoint.K[0, 0] == 0.0, 30, "K_e = 0 applied")
        shown = wait_until(lambda: _clock(page), 60, "the status line's clock")
        wait_until(lambda: (_clock(page) or 0.0) > shown + 1.0, 90, f"the clock to move on past {shown + 1.0:.2f} s")
        undefined = "undefined (K_e = 0 on x, y"
        wait_until(lambda: undefined in _text(page), 30, "the read-out's text")
        text = _text(page)
        assert "no spring pulls the end-point back to X_d" in text
        assert "Paused" not in text and "internal error" not in text and "Singular" not in text
        assert session.pacing.playing and session.error is None
