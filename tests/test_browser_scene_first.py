"""A newly picked arm's run starts when its scene is on the page, in real Chromium: from Fig. 9's
direct-drive arm, the user picks *Panda: rotated virtual impedance* in the Preset dropdown; the page
records, at each animation frame it draws, whether the Panda's meshes are in its scene and where its
end-point is. At the first frame that draws the meshes the end-point is still at X(0): the step (the
LED 0.1 m from X(0), inside the sphere from t = 0) has not moved the hand, so the run's clock is still
at 0; the preset's description is on the page by then. Afterwards the run plays: the hand gives way
(eq. 9's static balance puts it 39 mm back along x and 40 mm up; here at least 20 mm from X(0)).

The order is read on the page itself, frame by frame, not from the server's clock at some later
moment: nothing here depends on how long the page took.
"""

from __future__ import annotations

import numpy as np
import pytest

from browser_util import OPEN_DROPDOWN_JS
from page_scene import SCENE_JS
from polling import wait_until

pytestmark = pytest.mark.browser

PRESET = "fig9"  # the direct-drive arm (no meshes); the Panda is picked from it
VIEWPORT = {"width": 1280, "height": 720}
SLOW_S = 180.0
PANDA = "panda_rotated"
STILL_M = 1e-3  # m: "at X(0)" (the first frame's end-point; float32 poses are good to ~1e-6 m)
GIVEN_WAY_M = 0.02  # m: the hand has given way (the static balance: 56 mm from X(0))
# from the next animation frame on, after each frame is drawn: the first frame whose scene holds a Panda
# mesh, with its nodes, its status text and whether the panel shows ``title`` (the preset's description),
# kept as window.__firstMesh (a promise); then a click on the open dropdown's option ``title``
PICK_JS = """([sceneJs, title]) => {
    const read = eval(sceneJs);
    const option = Array.from(document.querySelectorAll('[role="option"]'))
        .find(o => (o.innerText || "").trim() === title);
    if (!option) return false;
    const picked = performance.now();
    window.__firstMesh = new Promise(done => {
        const frame = () => {
            const got = read([false, true]);
            const has = test => got.nodes.some(n => n.name.includes("panda_link") && test(n));
            // (the end-point's marker is made after every link's meshes: with it, the whole arm is there)
            if (has(n => n.type === "MeshMessage") && has(n => n.name.endsWith("/end_point"))) {
                const described = Array.from(document.querySelectorAll("p, strong"))
                    .some(el => (el.innerText || "").includes(title));
                done({nodes: got.nodes, status: got.status, described, ms: performance.now() - picked});
            } else requestAnimationFrame(drawn);
        };
        const drawn = () => setTimeout(frame, 0);
        requestAnimationFrame(drawn);
    });
    option.click();
    return true;
}"""


def _end_point(nodes) -> np.ndarray:
    (p,) = [n["position"] for n in nodes if n["name"].endswith("/end_point")]
    return np.asarray(p, float)


def test_a_picked_panda_runs_from_t0_once_its_meshes_are_drawn(page, session):
    title = session.titles[session.names.index(PANDA)]
    wait_until(lambda: page.evaluate(OPEN_DROPDOWN_JS, "Preset"), SLOW_S, "the Preset dropdown opened")
    wait_until(lambda: page.evaluate(PICK_JS, [SCENE_JS, title]), SLOW_S, f"{title!r} picked")
    first = page.evaluate("window.__firstMesh")  # (resolves at the first frame that draws the Panda)
    wait_until(lambda: session.preset_file.name == PANDA, SLOW_S, "the server on the Panda's preset")
    x0 = np.array(session.sim.x0_world)  # X(0): the Panda's end-point at its initial posture, q0
    moved = np.linalg.norm(_end_point(first["nodes"]) - x0)
    assert moved < STILL_M, f"the first frame with the Panda shows its end-point {1e3 * moved:.1f} mm from X(0)"
    assert first["described"], "the Panda's description was not on the page with its first frame"
    print(f"\nthe Panda drawn {first['ms']:.0f} ms after the pick (not asserted: a measure for the reader)")

    def given_way():
        return np.linalg.norm(_end_point(page.evaluate(SCENE_JS, [False, False])["nodes"]) - x0) > GIVEN_WAY_M

    wait_until(given_way, SLOW_S, "the hand giving way to the LED (the run playing after its scene)")
