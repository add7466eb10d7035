"""The app's face of the link spheres (``physics.whole_arm``): a *Whole arm* folder and the spheres drawn.

``build_folder`` adds the folder from ``WholeArm``'s declared keys (enable, r, B, K, priority)
and a note; its callbacks only post ``ValuesEdited`` like every slider. ``build_spheres``/``draw_spheres``
create and move one translucent disc + ring per sphere-carrying point (orange while the LED is
inside it) and one arrow per force F_k; the loop calls ``draw_spheres`` inside its one atomic batch per frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import viser

from ...colours import F_VIRTUAL, LINK_SPHERE_OUT, SPHERE_IN
from ...physics.whole_arm import LinkSpheres
from ...scenario.whole_arm import WholeArm, note, redundancy
from . import table_controls
from .events import Post, ValuesEdited

__all__ = [
    "FLATNESS",
    "FORCE_SCALE",
    "RING_POINTS",
    "SphereNodes",
    "WholeArmGui",
    "build_folder",
    "build_spheres",
    "draw_spheres",
    "read",
    "show_note",
    "write",
]

FORCE_SCALE = 0.005  # m of arrow per N of F_k
FLATNESS = 0.05  # a link's sphere squashed into the plane below the LED, as the end-point's (SPHERE_FLATNESS)
RING_POINTS = 64  # points on a link sphere's outline: round at any zoom, a small message


@dataclass
class WholeArmGui:
    controls: dict[str, Any]  # field name of WholeArm → its control (declared on the class's keys)
    note: viser.GuiMarkdownHandle


def build_folder(gui: viser.GuiApi, post: Post) -> WholeArmGui:
    """The folder: one control per declared key of ``WholeArm`` (enable, r, B, K, priority) and a note."""
    with gui.add_folder("Whole arm (link spheres)", expand_by_default=False):
        controls = table_controls.add_controls(gui, WholeArm, post, lambda _: ValuesEdited("whole_arm"))
        text = gui.add_markdown("")
    return WholeArmGui(controls, text)


def read(h: WholeArmGui) -> dict:
    return {"whole_arm": table_controls.values(h.controls)}


def write(h: WholeArmGui, values: dict) -> None:
    for name, value in values["whole_arm"].items():
        table_controls.set_value(h.controls[name], value)


def show_note(h: WholeArmGui, robot: str, whole_arm: WholeArm) -> None:
    """The points, and what the null space allows on this robot."""
    lines = [f"Spheres on: {', '.join(whole_arm.points) or '-'}."]
    room = redundancy(robot)
    if room <= 0:
        lines.append(f"⚠ {robot}: no null space for a 2-D end-point task; only 'sum' can act.")
    elif whole_arm.priority == "nullspace" and (text := note(robot, whole_arm) or "") and whole_arm.enabled:
        lines.append(f"⚠ {text}.")
    else:
        lines.append(f"{robot}: {room} dof of null space for the links (nullspace keeps the hand on eq. 9).")
    h.note.content = "  \n".join(lines)


@dataclass
class SphereNodes:
    frames: list[viser.FrameHandle]
    discs: list[viser.IcosphereHandle]
    rings: list[viser.LineSegmentsHandle]
    arrows: viser.ArrowsHandle
    inside: list[bool]
    shown: list[bool]


def build_spheres(scene: viser.SceneApi, count: int, old: SphereNodes | None = None) -> SphereNodes:
    """``count`` hidden spheres and one arrows node (removing ``old``'s)."""
    if old is not None:
        for node in (*old.frames, old.arrows):
            node.remove()
    angle = np.linspace(0.0, 2.0 * np.pi, RING_POINTS)
    ring = np.column_stack([np.cos(angle), np.sin(angle), np.zeros(RING_POINTS)]).astype(np.float32)
    ring_segments = np.stack([ring[:-1], ring[1:]], axis=1)
    frames, discs, rings = [], [], []
    for k in range(count):
        frames.append(scene.add_frame(f"/link_spheres/{k}", show_axes=False, visible=False))
        discs.append(scene.add_icosphere(f"/link_spheres/{k}/disc", radius=1.0, color=LINK_SPHERE_OUT, opacity=0.12,
                                         position=(0.0, 0.0, -0.02)))  # fmt: skip
        rings.append(scene.add_line_segments(f"/link_spheres/{k}/ring", ring_segments,
                                             colors=np.array(LINK_SPHERE_OUT, np.uint8), thickness=2.0,
                                             thickness_units="screen"))  # fmt: skip
    arrows = scene.add_arrows("/link_forces", np.zeros((1, 2, 3), np.float32), colors=F_VIRTUAL, shaft_radius=0.005,
                              head_radius=0.012, head_length=0.025, visible=False)  # fmt: skip
    return SphereNodes(frames, discs, rings, arrows, [False] * count, [False] * count)


def draw_spheres(nodes: SphereNodes, links: LinkSpheres | None, r: float) -> None:
    """Show the spheres at P_k (None: link spheres off, all hidden) and the arrows of F_k."""
    arrows = []
    for k, frame in enumerate(nodes.frames):
        show = links is not None and k < len(links.positions)
        if show != nodes.shown[k]:
            frame.visible = nodes.shown[k] = show
        if not show:
            continue
        (px, py), inside, (fx, fy) = links.positions[k], links.inside[k], links.forces[k]
        frame.position = (px, py, 0.0)
        nodes.discs[k].scale = (r, r, r * FLATNESS)
        nodes.rings[k].scale = r
        if inside != nodes.inside[k]:
            rgb = SPHERE_IN if inside else LINK_SPHERE_OUT
            nodes.discs[k].color = rgb
            nodes.rings[k].colors = np.array(rgb, np.uint8)
            nodes.inside[k] = inside
        if inside and math.hypot(fx, fy) > 1e-6:
            arrows.append([(px, py, 0.06), (px + FORCE_SCALE * fx, py + FORCE_SCALE * fy, 0.06)])
    nodes.arrows.visible = bool(arrows)
    if arrows:
        nodes.arrows.points = np.array(arrows, np.float32)
