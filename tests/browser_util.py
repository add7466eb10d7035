"""Helpers shared by the real-browser tests: Chromium's flags, one page per use, chart and pixel read-outs.

The browser itself is the ``chromium`` fixture of conftest.py: one Chromium per test process, started by
the first browser test and closed after the last (each browser file's tests run first, one after another).
"""

from __future__ import annotations

import contextlib
import io
import os
import shutil
import signal
import threading
import time

import numpy as np

from polling import HANG_S, wait_until

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--use-gl=angle",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
]
# Upper bound for one Playwright call on a loaded 2-core machine: software WebGL then draws ~1 frame/s and
# the page's main thread can stall for tens of seconds (Playwright's own default is 30 s).
PAGE_TIMEOUT_MS = 180_000
# The page's animation frames, at most FRAME_HZ per second, as on a display refreshing at FRAME_HZ. viser
# renders on demand, but the app changes the scene every frame (and re-sends the LED's handle while paused),
# so uncapped a page redraws back to back, 0.1-0.4 core-s per frame in software WebGL: each Chromium took
# every core it could get from the tests and their servers. At 3 Hz viser's adaptive resolution still
# settles where it did (0.75 of the device's: it reads < 38 frames/s either way). VBIC_TEST_FRAME_HZ=0: uncapped.
FRAME_HZ = float(os.environ.get("VBIC_TEST_FRAME_HZ", "3"))
FRAME_CAP_JS = """(hz => {
    if (!(hz > 0)) return;
    const raf = window.requestAnimationFrame.bind(window);
    let queue = new Map(), next = 1, pending = false, last = -Infinity;
    const frame = t => {
        pending = false;
        last = performance.now();
        const due = queue;
        queue = new Map();
        for (const cb of due.values()) {
            try { cb(t); } catch (err) { setTimeout(() => { throw err; }); }
        }
    };
    window.requestAnimationFrame = cb => {
        const id = next++;
        queue.set(id, cb);
        if (!pending) {
            pending = true;
            const wait = last + 1000 / hz - performance.now();
            if (wait > 0) setTimeout(() => raf(frame), wait); else raf(frame);
        }
        return id;
    };
    window.cancelAnimationFrame = id => { queue.delete(id); };
})(%s)"""
CLOSE_TOASTS_JS = """() => document.querySelectorAll(".mantine-Notification-closeButton").forEach(b => b.click())"""
# resolves after n animation frames of the page: drawn frames, not wall time
FRAMES_JS = """n => new Promise(done => {
    const f = () => (--n > 0 ? requestAnimationFrame(f) : done());
    requestAnimationFrame(f);
})"""
# the 3-D scene's WebGL canvas: viser puts a 0x0 canvas before it, and the uPlot charts come after
SCENE_CANVAS = 'canvas:not([width="0"])'
# the first element matching a selector: its box in page pixels (null while there is none). One read of the page:
# Playwright's locator calls wait for animation frames first, tens of seconds on a loaded machine.
BOX_JS = """selector => {
    const el = document.querySelector(selector);
    if (!el) return null;
    const b = el.getBoundingClientRect();
    return {x: b.x, y: b.y, width: b.width, height: b.height};
}"""
# every uPlot chart of the page: its title, x scale and the first/last x of its data
CHARTS_JS = """() => Object.values((window.__viserTestpoints || {}).uplots || {}).map(({chart}) => {
    const t = chart.data[0] || [];
    return {title: chart.root.querySelector('.u-title')?.textContent || '',
            xmin: chart.scales.x.min, xmax: chart.scales.x.max,
            t0: t.length ? t[0] : null, t1: t.length ? t[t.length - 1] : null, n: t.length,
            last: chart.data.slice(1).map(d => d.length ? d[d.length - 1] : null),
            series: chart.series.slice(1).map(s => s.label)};
})"""

# the dropdown labelled ``label`` opened, as a user clicks it (false while it is not on the page)
OPEN_DROPDOWN_JS = """label => {
    const l = Array.from(document.querySelectorAll("label")).find(l => (l.innerText || "").trim() === label);
    const input = l && document.getElementById(l.htmlFor);
    if (!input) return false;
    input.click();
    return true;
}"""
# the panel's enabled button whose text is ``text``, scrolled into view: its centre in page pixels, or null
# while there is none or something else (a toast, a folder still opening) is drawn over that point
BUTTON_JS = """text => {
    const b = [...document.querySelectorAll("button")].find(e => (e.innerText || "").trim() === text);
    if (!b || b.disabled) return null;
    b.scrollIntoView({block: "nearest"});
    const r = b.getBoundingClientRect(), x = r.x + r.width / 2, y = r.y + r.height / 2;
    return r.width > 0 && b.contains(document.elementFromPoint(x, y)) ? [x, y] : null;
}"""


def switched(session, before) -> bool:
    """The session's loop has finished replacing the simulation ``before`` (another preset or case) and
    holds a sample of the new one. The loop sets the new preset's name and case first, its simulation next,
    drops the old sample, and takes a new one from the new simulation's snapshots only: a preset's name with
    a sample, or a new simulation with a sample, can still be a moment of the old run (the old sample's t
    is then past the new simulation's clock, which starts at 0)."""
    sim = session.sim
    sample = session.last_sample
    return sim is not before and sample is not None and sample.t <= sim.t


def click_button(page, text: str, timeout: float = 60.0) -> None:
    """The mouse clicks the panel's button ``text``, as a user does, once it is shown, enabled, uncovered
    and holding still (its centre the same on two reads 0.25 s apart). A locator's click waits for the
    same over animation frames, at the tests' capped frame rate and on a loaded machine 20-70 s a click."""

    def still():
        first = page.evaluate(BUTTON_JS, text)
        time.sleep(0.25)
        again = page.evaluate(BUTTON_JS, text)
        return again if first and again and max(abs(a - b) for a, b in zip(first, again)) < 0.5 else None

    page.mouse.click(*wait_until(still, timeout, f"the {text!r} button shown and still"))


def download_by_click(page, client, text: str, filename: str, retry_s: float = 30.0):
    """Click the button ``text`` as a user does and return the page's download named ``filename``.

    The server's side is watched (``client.send_file_download``, the tab's handle): a click the page
    drew but the server never heard of in ``retry_s`` s is made again, as a user clicks again when
    nothing happens; a file the server sent that the page never saved fails naming which side it was.
    Only a download named ``filename`` counts, so a late second one is not taken for the next button's."""
    sent: list[str] = []
    send = client.send_file_download

    def spy(name, content, *args, **kwargs):
        sent.append(name)
        return send(name, content, *args, **kwargs)

    client.send_file_download = spy
    try:
        with page.expect_download(
            predicate=lambda d: d.suggested_filename == filename, timeout=PAGE_TIMEOUT_MS
        ) as download:
            for _ in range(3):
                click_button(page, text)
                end = time.monotonic() + retry_s
                while filename not in sent and time.monotonic() < end:
                    time.sleep(0.05)
                if filename in sent:
                    break
            assert filename in sent, f"the server never heard the {text!r} clicks (3 clicks, {retry_s:.0f} s each)"
        return download.value
    finally:
        del client.send_file_download  # (the instance's attribute: the class's method again)


def chromium_available() -> bool:
    return bool(shutil.which("chromium")) or os.path.exists("/usr/bin/chromium")


class Chromium:
    """Headless Chromium (Debian's, software WebGL), launched on first use, until ``close``."""

    def __init__(self) -> None:
        self._playwright = self._browser = None

    def browser(self):
        if self._browser is None:
            from playwright.sync_api import sync_playwright

            self._playwright = sync_playwright().start()
            self._browser = self._playwright.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        return self._browser

    def close(self) -> None:
        """Close the browser and Playwright's driver. A driver that has not answered after HANG_S is
        killed, which ends the call (on a loaded machine Chromium was found gone and ``close`` still
        waiting on the driver after 18 minutes: the run's tests had all passed)."""
        if self._browser is None:
            return
        browser, playwright = self._browser, self._playwright
        self._playwright = self._browser = None
        watchdog = threading.Timer(HANG_S, _kill_drivers)
        watchdog.daemon = True
        watchdog.start()
        try:
            with contextlib.suppress(Exception):  # (a browser that died has nothing left to close)
                if browser.is_connected():
                    browser.close()
            with contextlib.suppress(Exception):
                playwright.stop()
        finally:
            watchdog.cancel()

    @contextlib.contextmanager
    def page(self, url: str, viewport: dict, **options):
        """A fresh page (its own browser context, with Playwright's context ``options``: ``has_touch``,
        ``is_mobile`` ...) on ``url``; on leaving, no JavaScript error may have happened."""
        context = self.browser().new_context(viewport=viewport, **options)
        try:
            page = context.new_page()
            page.add_init_script(FRAME_CAP_JS % FRAME_HZ)
            page.set_default_timeout(PAGE_TIMEOUT_MS)
            page.set_default_navigation_timeout(PAGE_TIMEOUT_MS)
            errors: list[str] = []
            page.on("pageerror", lambda err: errors.append(str(err)))
            page.goto(url)
            yield page
            assert not errors, f"JavaScript errors in the page: {errors}"
        finally:
            context.close()


def _kill_drivers() -> None:
    """SIGKILL this process's Playwright driver processes (its children running playwright's node)."""
    me = str(os.getpid())
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            with open(f"/proc/{pid}/stat") as f:
                parent = f.read().rpartition(")")[2].split()[1]
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                command = f.read()
        except OSError:
            continue
        if parent == me and b"playwright" in command and b"driver" in command:
            with contextlib.suppress(OSError):
                os.kill(int(pid), signal.SIGKILL)


def pixels(png: bytes) -> np.ndarray:
    """A screenshot's RGB pixels as int16 (differences of channels do not wrap)."""
    from PIL import Image  # a dependency of viser, through imageio

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(np.int16)
