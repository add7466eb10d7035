"""The contact preset in real Chromium at the projector size: the ball on the LED bumps the arm.

The session runs the contact preset's first case (plain impedance: no virtual force) with its path
motion, at 0.1x speed from 0.3 m out; the test pauses it while the ball pushes, and checks the screenshot: the
ball's grey body is drawn, and the contact force's own colour appears only during the bump.
Screenshots go to the test's temporary folder.
"""

from __future__ import annotations

import time

import numpy as np
import pytest

from vbic_demo.web.panel import events as ev

from browser_util import CLOSE_TOASTS_JS, FRAMES_JS, pixels
from polling import wait_until

pytestmark = pytest.mark.browser  # each test here drives Chromium

SCENE_BOX_JS = """() => {
    const boxes = [...document.querySelectorAll("canvas")].map(c => c.getBoundingClientRect());
    const b = boxes.reduce((a, c) => (c.width * c.height > a.width * a.height ? c : a));
    return {x: b.x, y: b.y, width: b.width, height: b.height};
}"""


def _cyan(png: bytes) -> int:
    """Pixels of the contact force's hue (green ≈ blue ≫ red), however the arrow's shading lights it;
    the gizmo's blue handle (blue ≫ green) and the grey body are not."""
    r, g, b = np.moveaxis(pixels(png), -1, 0)
    return int(np.count_nonzero((g - r > 50) & (b - r > 50) & (np.abs(g - b) < 40)))


def _body(png: bytes) -> int:
    """Pixels of the ball's bluish grey, as shaded (the grid is neutral grey, the sphere's tint paler)."""
    r, g, b = np.moveaxis(pixels(png), -1, 0)
    return int(np.count_nonzero((np.abs(r - g) <= 6) & (b - r >= 8) & (b - r <= 22) & (r >= 150) & (r <= 225)))


def _distance(sample) -> float:
    return float(np.hypot(*np.subtract(sample.x_obj_world, sample.x_ee_world)))


def approaching(session, near: float, far: float):
    """A check: the ball between ``near`` and ``far`` of the end-point and closer than at the last new sample."""
    last = [np.inf]

    def check() -> bool:
        sample = session.last_sample
        d = _distance(sample) if sample is not None else np.inf
        coming, last[0] = d < last[0], d
        return coming and near < d < far

    return check


def _stopped(session, still: float = 0.5):
    """A check: the simulated time has not moved for ``still`` s of wall time (the pause reached the physics)."""
    seen = [None, time.perf_counter()]

    def check() -> bool:
        t, now = session.last_sample.t, time.perf_counter()
        if t != seen[0]:
            seen[:] = [t, now]
        return now - seen[1] >= still

    return check


def _pause_during_a_bump(session, attempts: int = 5) -> None:
    """Pause while the ball pushes. The arm (M_e = 1 kg) rebounds off the stiff, lightly damped contact (ζ = 50 /
    (2 √(2e4 · 1)) = 0.18): a bump is two touches, 23 and 43 ms of simulated time (headless), 0.2-0.4 s of wall
    time at 0.1x. A pause that reaches the physics after a touch (a loaded machine: once in CI) is undone, and
    the next touch tried."""
    for _ in range(attempts):
        wait_until(lambda: session.last_sample.f_contact != (0.0, 0.0), 60, "the ball to touch the end-point")
        session.post(ev.PlayPressed())  # pause during the bump
        wait_until(lambda: not session.pacing.playing, 10, "the pause")
        wait_until(_stopped(session), 10, "the simulation to stop")
        if session.last_sample.f_contact != (0.0, 0.0):
            return
        session.post(ev.PlayPressed())
        wait_until(lambda: session.pacing.playing, 10, "play again")
    raise AssertionError(f"paused while pushing: every one of {attempts} pauses came after its touch")


def test_browser_contact_bump_shows_body_force_and_peak(serve, chromium, tmp_path):
    srv = serve("contact")
    with chromium.page(srv.url, {"width": 1280, "height": 720}) as page:
        session = wait_until(lambda: next(iter(srv.sessions.values()), None), 30, "the tab's session")
        wait_until(lambda: session.last_sample is not None, 30, "the simulation to step")
        assert session.sim.contact.enabled and session.case.label.startswith("plain impedance")
        wait_until(lambda: page.evaluate(SCENE_BOX_JS)["width"] > 600, 60, "the 3-D scene's canvas")
        box = page.evaluate(SCENE_BOX_JS)
        page.evaluate(CLOSE_TOASTS_JS)
        camera = next(iter(srv.server.get_clients().values())).camera
        reported = []  # the camera positions the page reported back, newest last
        camera.on_update(lambda cam: reported.append(np.array(cam.position)))

        def zoom():
            """Onto the middle of end-point and ball, as the mouse wheel would (the ball is 6 cm across);
            right before each shot, since the browser's own first view may arrive late and the top-down
            lock re-aims it. The shot waits for the page: its report of the new camera (sent after it took
            the pause's frame: one websocket, in order), then frames drawn with it."""
            x, y = 0.5 * (np.add(session.last_sample.x_ee_world, session.last_sample.x_obj_world))
            aim = np.array((x, y - 0.005, 0.4))
            reported.clear()
            camera.position, camera.look_at = aim, (x, y, 0.0)
            taken = lambda: any(np.allclose(p, aim, atol=1e-4) for p in reported)  # noqa: E731
            wait_until(taken, 60, "the page to report the zoomed camera")
            page.evaluate(FRAMES_JS, 3)

        # The preset's own motion, running since the tab opened: in at 0.5 m/s from 0.5 m, 5 cm past touch, and
        # back out, over and over. (Choosing it again restarted it from 0.5 m only when the loop drained the event:
        # the waits below, already met by the motion before the restart, then paused the ball 0.5 m out.)
        assert session.motion_mode == "path"
        wait_until(approaching(session, 0.12, 0.3), 30, "the ball on its way in")
        session.gui.speed.value = 0.1  # as the speed slider would: from here a bump lasts ~1 s of wall time
        wait_until(lambda: session.pacing.speed == 0.1, 10, "the speed 0.1x")
        wait_until(approaching(session, 0.06, 0.12), 60, "the ball's approach")
        session.post(ev.PlayPressed())  # pause: the ball near, not touching
        wait_until(lambda: not session.pacing.playing, 10, "the pause")
        zoom()
        apart = page.screenshot(path=str(tmp_path / "contact_apart.png"), clip=box, timeout=120_000)
        session.post(ev.PlayPressed())
        _pause_during_a_bump(session)
        peak = session.sim.contact_peak
        page.wait_for_function("() => document.body.innerText.includes('touching')", timeout=30_000)
        zoom()
        bump = page.screenshot(path=str(tmp_path / "contact_bump.png"), clip=box, timeout=120_000)
        page.screenshot(path=str(tmp_path / "contact_bump_page.png"), timeout=120_000)
        text = page.evaluate("() => document.body.innerText")
    assert _body(apart) > 500 and _body(bump) > 500, "the ball's body is drawn"
    assert _cyan(apart) < 20, "no contact force while apart"
    assert _cyan(bump) > 500, "the contact force arrow during the bump"
    assert "Contact" in text and f"peak of the last touch {peak:.1f} N" in text
