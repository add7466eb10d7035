"""How long the page takes to show what a user did: a measuring tool, not a test (no figure here is asserted).

    python scripts/page_latency.py [--repeats N] [--port P]

Serves the app (``vbic-demo serve``, a process of its own, as a teacher runs it) and opens Debian's
Chromium on it through Playwright (headless, software WebGL, 1280x720, the page's own frame rate:
not the tests' 3 Hz cap). Each time is measured in the page itself, on its ``performance.now()``
clock: from the user's action (the option clicked, the button clicked, the key pressed) to the
first animation frame drawn after the page holds what the action should bring (checked on every
DOM mutation and after every animation frame):

- *pick planar*: Fig. 4 → Fig. 9 in the Preset dropdown, until Fig. 9's description is in the panel;
- *pick Panda*: Fig. 9 → Panda (rotated), until its description is in the panel, and *Panda drawn*:
  until the page's scene holds every link's meshes and the end-point's marker;
- *pick back*: Panda → Fig. 4, until Fig. 4's description is in the panel;
- *single step*: *Single step* pressed on a paused run, until the status line's clock shows the new t;
- *slider*: B_o's slider moved with the keyboard (its thumb focused, End or Home), until the eq. 14
  read-out's table shows the new B.

Prints the median and range of each over the repeats, and the machine's load average before and
after (other programs on the machine lengthen every figure: compare runs at a similar load).
Needs the test extra (Playwright) and Chromium; the tests' Chromium flags (``tests/browser_util.py``).
"""

from __future__ import annotations

import argparse
import os
import socket
import statistics
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

from vbic_demo.scenario import preset as preset_io  # noqa: E402

from browser_util import CHROMIUM, CHROMIUM_ARGS  # noqa: E402 (the tests' Chromium, software WebGL)

VIEWPORT = {"width": 1280, "height": 720}
START = "fig4"
PLANAR, PANDA = "fig9", "panda_rotated"
SLIDER = "B_o (N s/m)"
STEP_BUTTON, PLAY_BUTTON = "Single step (1 control period)", "Pause"
SETTLE_S = 1.5  # s after a measure before the next action (past the 0.5 s between two switches the server takes)
WAIT_S = 120.0  # s a page may take to hold what it should before the tool gives up (a loaded machine)

# window.__measure(checks, trigger): from the trigger (a function that acts and returns at once, or the
# string "keydown": the next key pressed on the page), for each named check (a function of no argument,
# true once the page holds what it waits for), the ms to the first animation frame drawn after the check
# first held, and to that moment in the DOM. Checks are run on every DOM mutation and after every frame.
MEASURE_JS = """
window.__measure = (checks, trigger) => new Promise(done => {
    const names = Object.keys(checks), out = {};  // (out.at: the action's epoch ms, for a server's log)
    let t0 = null, left = names.length;
    const frameAfter = fn => requestAnimationFrame(() => setTimeout(fn, 0));
    const look = () => {
        if (t0 === null) return;
        for (const name of names) {
            if (out[name] || !checks[name]()) continue;
            const held = performance.now() - t0;
            out[name] = {dom: held};
            frameAfter(() => {
                out[name].shown = performance.now() - t0;
                if (--left === 0) { observer.disconnect(); done(out); }
            });
        }
    };
    const observer = new MutationObserver(look);
    observer.observe(document.body, {subtree: true, childList: true, characterData: true, attributes: true});
    const everyFrame = () => { look(); if (left > 0) frameAfter(everyFrame); };
    frameAfter(everyFrame);
    const start = () => { t0 = performance.now(); out.at = performance.timeOrigin + t0; };
    if (trigger === "keydown") {
        window.addEventListener("keydown", start, {capture: true, once: true});
    } else {
        start();
        trigger();
    }
});
"""
# the page's pieces, read the same way by the checks and by the tool
HELPERS_JS = """
window.__status = () => {  // the Simulation folder's status line ("t = ... s · paused ...")
    for (const el of document.querySelectorAll("p")) {
        const text = (el.innerText || "").trim();
        if (/^t = /.test(text)) return text;
    }
    return null;
};
window.__described = title => [...document.querySelectorAll("strong")]
    .some(el => (el.innerText || "").trim() === title);
window.__meshes = prefix => {  // every link's meshes and the end-point's marker of the arm whose nodes hold prefix
    const tree = window.__viserSceneTree ? window.__viserSceneTree.getState() : {};
    const names = Object.keys(tree).filter(n => n.includes(prefix) && tree[n] && tree[n].message);
    return names.some(n => tree[n].message.type === "MeshMessage") && names.some(n => n.endsWith("/end_point"));
};
window.__readout = () => {  // the eq. 14 read-out's table (its header names omega_n)
    const table = [...document.querySelectorAll("table")].find(t => (t.innerText || "").includes("ω_n rad/s"));
    return table ? table.innerText : null;
};
window.__button = text => [...document.querySelectorAll("button")].find(b => (b.innerText || "").trim() === text);
window.__option = title => [...document.querySelectorAll('[role="option"]')]
    .find(o => (o.innerText || "").trim() === title);
window.__openDropdown = label => {
    const l = [...document.querySelectorAll("label")].find(l => (l.innerText || "").trim() === label);
    const input = l && document.getElementById(l.htmlFor);
    if (!input) return false;
    input.click();
    return true;
};
window.__thumb = label => {
    const l = [...document.querySelectorAll("label")].find(e => e.textContent === label);
    return l ? '[id="' + l.htmlFor + '"] [role=slider]' : null;
};
"""


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait(predicate, what: str, timeout: float = WAIT_S):
    end = time.monotonic() + timeout
    while not (value := predicate()):
        if time.monotonic() > end:
            raise SystemExit(f"page_latency: gave up after {timeout:.0f} s waiting for {what}")
        time.sleep(0.05)
    return value


def serve(port: int) -> subprocess.Popen:
    """``vbic-demo serve`` on ``port``, once its page is served."""
    server = subprocess.Popen(
        [sys.executable, "-m", "vbic_demo", "serve", "--port", str(port), "--preset", START],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )

    def served() -> bool:
        if server.poll() is not None:
            raise SystemExit(f"page_latency: the server exited: {server.stderr.read().strip()}")
        try:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=2) as answer:
                return answer.status == 200
        except OSError:
            return False

    wait(served, "the server's page")
    return server


def load() -> str:
    return "load average " + " ".join(f"{x:.2f}" for x in os.getloadavg())


class Page:
    """The app's page and the measures taken on it."""

    def __init__(self, page) -> None:
        self.page = page
        self.times: dict[str, list[float]] = {}

    def js(self, expression: str, arg=None):
        return self.page.evaluate(expression, arg)

    def status(self) -> str:
        return self.js("() => window.__status()") or ""

    def start(self, checks: dict[str, str], trigger: str, arg=None) -> None:
        """Start timing ``checks`` (name → a JS expression of ``arg``, true once the page shows it) from
        ``trigger`` (a JS statement of ``arg``, run now; or "keydown": the next key pressed)."""
        trigger_js = '"keydown"' if trigger == "keydown" else f"() => {{ {trigger}; }}"
        pairs = ", ".join(f"{name!r}: () => ({check})" for name, check in checks.items())
        self.js(f"arg => {{ window.__pending = window.__measure({{{pairs}}}, {trigger_js}); }}", arg)

    def result(self) -> dict[str, float]:
        """The started measure's times, s from the action to the frame that shows each check (kept)."""
        got = self.js("() => window.__pending")
        times = {name: t["shown"] / 1e3 for name, t in got.items() if name != "at"}
        for name, t in times.items():
            self.times.setdefault(name, []).append(t)
        return times

    def pick(self, name: str, checks: dict[str, str]) -> dict[str, float]:
        """Pick preset ``name`` in the Preset dropdown (its option clicked, as a user does)."""
        title = preset_io.load(name).base.title
        wait(lambda: self.js("() => window.__openDropdown('Preset')"), "the Preset dropdown")
        wait(lambda: self.js("t => !!window.__option(t)", title), f"the option {title!r}")
        self.start(checks, "window.__option(arg).click()", title)
        got = self.result()
        self.settle()
        return got

    def settle(self) -> None:
        """The run playing again (a new arm's run waits for its first frames), then SETTLE_S."""
        wait(lambda: "playing" in self.status(), "the run playing")
        time.sleep(SETTLE_S)


def described(name: str) -> str:
    """The check: the opening case of preset ``name`` is described in the panel (its title in bold)."""
    file = preset_io.load(name)
    return f"window.__described({file.cases[file.opening.case_index].title!r})"


def shown(times: dict[str, float]) -> str:
    return ", ".join(f"{name} {1e3 * t:.0f} ms" for name, t in times.items())


def run(p: Page, repeats: int) -> None:
    """Each measure ``repeats`` times: the picks, then Single step and the slider on a paused Fig. 4."""
    wait(lambda: "playing" in p.status(), "the first run playing")
    wait(lambda: p.js(described(START)), "Fig. 4's description")
    time.sleep(SETTLE_S)
    panda = {"pick Panda (description)": described(PANDA), "Panda drawn (meshes)": "window.__meshes('panda_link')"}
    for i in range(repeats):
        got = p.pick(PLANAR, {"pick planar (description)": described(PLANAR)})
        got |= p.pick(PANDA, panda)
        got |= p.pick(START, {"pick back (description)": described(START)})
        print(f"  picks {i + 1}/{repeats}: {shown(got)}", flush=True)
    wait(lambda: p.js("t => !!window.__button(t)", PLAY_BUTTON), "the Pause button")
    p.js("t => window.__button(t).click()", PLAY_BUTTON)
    wait(lambda: "paused" in p.status(), "the run paused")
    time.sleep(SETTLE_S)
    for i in range(repeats):  # the clock shows the new t (to the ms while paused)
        before = p.status().split("·")[0]
        p.start({"single step (clock)": f"(window.__status() || '').split('·')[0] !== {before!r}"},
                "window.__button(arg).click()", STEP_BUTTON)  # fmt: skip
        print(f"  step {i + 1}/{repeats} from {before.strip()}: {shown(p.result())}", flush=True)
        time.sleep(SETTLE_S)
    thumb = p.page.locator(wait(lambda: p.js("l => window.__thumb(l)", SLIDER), f"the {SLIDER} slider"))
    for i in range(repeats):  # the read-out's B = B_e + B_o changes
        before = wait(lambda: p.js("() => window.__readout()"), "the read-out")
        thumb.focus()
        key = "End" if i % 2 == 0 else "Home"
        p.start({"slider (read-out)": f"window.__readout() !== {before!r}"}, "keydown")
        thumb.press(key)
        print(f"  slider {i + 1}/{repeats} ({key}): {shown(p.result())}", flush=True)
        time.sleep(SETTLE_S)


def report(times: dict[str, list[float]]) -> None:
    print(f"\n{'what':28s} {'n':>3s} {'median s':>9s} {'range s':>13s}")
    for name, ts in times.items():
        print(f"{name:28s} {len(ts):3d} {statistics.median(ts):9.2f} {min(ts):6.2f}-{max(ts):.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="measures of each kind (default 5)")
    parser.add_argument("--port", type=int, default=0, help="the server's port (default: a free one)")
    args = parser.parse_args()
    from playwright.sync_api import sync_playwright

    print(f"before: {load()} ({os.cpu_count()} cores)", flush=True)
    server = serve(args.port or free_port())
    port = server.args[server.args.index("--port") + 1]
    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
            try:
                context = browser.new_context(viewport=VIEWPORT)
                page = context.new_page()
                page.set_default_timeout(WAIT_S * 1e3)
                page.add_init_script(MEASURE_JS + HELPERS_JS)
                page.goto(f"http://127.0.0.1:{port}/")
                measured = Page(page)
                run(measured, args.repeats)
                report(measured.times)
            finally:
                browser.close()
    finally:
        server.terminate()
        try:
            server.wait(10)
        except subprocess.TimeoutExpired:
            server.kill()
    print(f"after: {load()}")


if __name__ == "__main__":
    main()
