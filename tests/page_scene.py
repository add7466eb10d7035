"""The scene as the page holds it: every node the browser has, read from viser's client in one evaluation.

viser's client exposes its scene tree (``window.__viserSceneTree``) and the nodes' poses
(``window.__viserMutable.nodePoseData``) for end-to-end tests. ``scene_nodes(page)`` returns one dict
per node: its ``name``, message ``type``, ``visible`` (the page's effective visibility, parents
included), ``position`` in the world frame (the poses composed along the node's parents), ``text`` and
``font`` of a label, ``points`` of line segments ((N, 3) world points, when asked for) and ``rgb``.
The status text of the panel can be read in the same evaluation (``with_status``), so that what the
status says and what the scene shows are one moment of the page.
"""

from __future__ import annotations

import numpy as np

SCENE_JS = """([withPoints, withStatus]) => {
    const tree = window.__viserSceneTree ? window.__viserSceneTree.getState() : {};
    const poses = (window.__viserMutable || {}).nodePoseData || {};
    const rotate = (q, v) => {  // v rotated by the unit quaternion q = (w, x, y, z)
        const [w, x, y, z] = q, [a, b, c] = v;
        const tx = 2 * (y * c - z * b), ty = 2 * (z * a - x * c), tz = 2 * (x * b - y * a);
        return [a + w * tx + (y * tz - z * ty), b + w * ty + (z * tx - x * tz), c + w * tz + (x * ty - y * tx)];
    };
    const times = (p, q) => [p[0] * q[0] - p[1] * q[1] - p[2] * q[2] - p[3] * q[3],
        p[0] * q[1] + p[1] * q[0] + p[2] * q[3] - p[3] * q[2],
        p[0] * q[2] - p[1] * q[3] + p[2] * q[0] + p[3] * q[1],
        p[0] * q[3] + p[1] * q[2] - p[2] * q[1] + p[3] * q[0]];
    const world = {};
    const pose = name => {  // [position, wxyz] of ``name`` in the world frame
        if (!name) return [[0, 0, 0], [1, 0, 0, 0]];
        if (world[name]) return world[name];
        const parent = pose(name.slice(0, name.lastIndexOf("/")));
        const own = poses[name] || {};
        const p = own.position || tree[name]?.position || [0, 0, 0];
        const q = own.wxyz || tree[name]?.wxyz || [1, 0, 0, 0];
        const r = rotate(parent[1], p);
        return (world[name] = [[parent[0][0] + r[0], parent[0][1] + r[1], parent[0][2] + r[2]], times(parent[1], q)]);
    };
    const nodes = [];
    for (const [name, node] of Object.entries(tree)) {
        if (!name || !node || !node.message) continue;
        const props = node.message.props || {};
        const [position, wxyz] = pose(name);
        const out = {name, type: node.message.type, visible: node.effectiveVisibility !== false, position, wxyz,
            text: props.text ?? null, anchor: props.anchor ?? null,
            font: props.font_size_mode === "scene" ? props.font_scene_height : null,
            rgb: props.color ? Array.from(props.color) : (props.colors && props.colors.length <= 3
                ? Array.from(props.colors) : null)};
        if (withPoints && props.points) {
            let pts = props.points;
            if (!(pts instanceof Float32Array)) pts = new Float32Array(pts.buffer, pts.byteOffset, pts.byteLength / 4);
            const scale = typeof props.scale === "number" ? [props.scale, props.scale, props.scale]
                : (props.scale || [1, 1, 1]);
            const flat = [];
            for (let i = 0; i + 2 < pts.length; i += 3) {
                const r = rotate(wxyz, [pts[i] * scale[0], pts[i + 1] * scale[1], pts[i + 2] * scale[2]]);
                flat.push(position[0] + r[0], position[1] + r[1], position[2] + r[2]);
            }
            out.points = flat;
        }
        nodes.push(out);
    }
    let status = null;
    if (withStatus) {  // the Simulation folder's status: the markdown block that starts with "t = "
        for (const el of document.querySelectorAll("p")) {
            const text = el.innerText || "";
            if (/^t = /.test(text.trim())) { status = text; break; }
        }
    }
    return {nodes, status};
}"""


# At each of the page's animation frames for ``seconds``, once it is drawn: the orange and the blue
# sphere's and the spring's visibility in its scene tree, and the status text in its panel.
SPHERE_AND_STATUS_JS = """seconds => new Promise(done => {
    const out = [], end = performance.now() + 1000 * seconds;
    const statusText = () => {
        for (const el of document.querySelectorAll("p")) {
            const text = el.innerText || "";
            if (/^t = /.test(text.trim())) return text;
        }
        return null;
    };
    const frame = () => {
        const tree = window.__viserSceneTree ? window.__viserSceneTree.getState() : {};
        let orange = null, blue = null, spring = null;
        for (const [name, node] of Object.entries(tree)) {
            // (their parents are always shown: the node's own visibility, which the page draws by)
            if (name.endsWith("/virtual/sphere_in")) orange = node.visibility !== false;
            else if (name.endsWith("/virtual/sphere")) blue = node.visibility !== false;
            else if (name === "/spring") spring = node.visibility !== false;
        }
        const status = statusText();
        if (status !== null && orange !== null) out.push([orange, blue, status, spring]);
        if (performance.now() < end) requestAnimationFrame(drawn); else done(out);
    };
    // read once the frame is drawn: after every callback of the animation frame (the page applies its
    // messages in one of them) and the panel's render that follows them, as the browser paints them
    const drawn = () => setTimeout(frame, 0);
    requestAnimationFrame(drawn);
})"""


def sphere_and_status(page, seconds: float) -> list[tuple[bool, bool, str, bool]]:
    """(orange sphere shown, blue sphere shown, status text, spring shown) at each frame the page drew for
    ``seconds``."""
    return [tuple(r) for r in page.evaluate(SPHERE_AND_STATUS_JS, seconds)]


def read_scene(page, points: bool = False, status: bool = False) -> tuple[dict[str, dict], str | None]:
    """The page's scene nodes by name (``points``: with line segments' world points) and, with ``status``,
    the status text shown at the same moment."""
    got = page.evaluate(SCENE_JS, [points, status])
    nodes = {}
    for node in got["nodes"]:
        if "points" in node:
            node["points"] = np.asarray(node["points"], float).reshape(-1, 3)
        node["position"] = np.asarray(node["position"], float)
        nodes[node["name"]] = node
    return nodes, got["status"]


def scene_nodes(page, points: bool = False) -> dict[str, dict]:
    return read_scene(page, points)[0]
