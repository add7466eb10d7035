"""The replay's time plot as scene nodes: axes, ticks, labels, a legend, and curves that grow.

``add_plot`` draws a ``PlotLayout`` on a rectangle of the scene (``Placement``: its corner and two
unit vectors, world frame); ``grow`` shows each growing curve up to frame f. A growing curve is sent
in pieces of ``PIECE_FRAMES`` frames, all made at the start, hidden, and each shown when the frames
reach its end; a *head* polyline, redrawn each frame, shows the points since the last piece shown. A
recording of F frames then carries each point about PIECE_FRAMES / 2 + 1 times (not F / 2, as a curve
redrawn whole), and the player's loop and scrub (which hide every node, then replay from t = 0) see
each piece appear at its time.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import viser

from ..colours import PLOT_AXES
from .plot_layout import Curve, PlotLayout

PIECE_FRAMES = 15
TICK = 0.012  # m: a tick's length
CURVE_PX, DASH_PX = 2.5, 1.8  # line widths, screen pixels
LABEL_SCALE = 1.34  # 16 px text: the smallest of viser's 32 px glyph atlas
LIFT = 0.003  # m: the plot above the floor (a planar arm's) or in front of its plane


@dataclass(frozen=True)
class Placement:
    """The plot's rectangle in the world: point (a, b) of the plot is ``origin + a u + b v``."""

    origin: tuple[float, float, float]
    u: tuple[float, float, float]
    v: tuple[float, float, float]

    def world(self, ab: np.ndarray) -> np.ndarray:
        """(N, 2) plot points → (N, 3) world points, float32, lifted by LIFT off the plot's plane."""
        ab = np.asarray(ab, float).reshape(-1, 2)
        normal = np.cross(self.u, self.v)
        o = np.asarray(self.origin) + LIFT * normal
        return (o + np.outer(ab[:, 0], self.u) + np.outer(ab[:, 1], self.v)).astype(np.float32)


@dataclass
class _Growing:
    curve: Curve
    world: np.ndarray  # (N, 3) float32
    head: viser.LineSegmentsHandle
    pieces: list  # piece p: points p·PIECE_FRAMES … (p + 1)·PIECE_FRAMES, hidden until the frames reach its end
    shown: int = 0  # pieces shown


@dataclass
class PlotNodes:
    scene: viser.SceneApi
    growing: list[_Growing] = field(default_factory=list)


def _segments(world: np.ndarray, first: int, dashed: bool) -> np.ndarray:
    """(N, 3) points → their (N − 1, 2, 3) segments; dashed: every other one (counted from point ``first``
    of the whole curve, so that pieces join into one dash pattern). At least one segment."""
    if len(world) < 2:
        world = np.vstack([world, world]) if len(world) else np.zeros((2, 3), np.float32)
    segments = np.stack([world[:-1], world[1:]], axis=1)
    if dashed:
        keep = (np.arange(len(segments)) + first) % 2 == 0
        segments = segments[keep] if keep.any() else segments[:1]
    return np.ascontiguousarray(segments)


def _lines(scene, name: str, world_segments: np.ndarray, rgb, px: float, visible: bool = True):
    return scene.add_line_segments(
        name,
        world_segments,
        colors=np.array(rgb, np.uint8),
        thickness=px,
        thickness_units="screen",
        visible=visible,
    )


def _label(scene, name: str, text: str, at: np.ndarray, anchor: str, scale: float = 1.0) -> None:
    """A label ``scale`` times the plot's text size. (viser draws screen-sized labels from one glyph atlas
    per power-of-two pixel size: the scene's other labels are in the 32 px one, and a label of a
    smaller atlas did not show in the player at all; hence the floor of LABEL_SCALE.)"""
    scene.add_label(
        name, text, position=tuple(float(c) for c in at), anchor=anchor, font_screen_scale=LABEL_SCALE * scale
    )


def add_plot(scene: viser.SceneApi, layout: PlotLayout, at: Placement, name: str = "/plot") -> PlotNodes:
    """Every node of the plot; the growing curves start empty (hidden) and the others show whole."""
    w, h = layout.width, layout.height
    scene.add_frame(name, show_axes=False)  # (the plot's nodes hang on it)
    box = [((0, 0), (w, 0)), ((0, 0), (0, h)), ((0, h), (w, h)), ((w, 0), (w, h))]
    ticks = [((a, 0), (a, -TICK)) for _, a in layout.x_ticks] + [((0, b), (-TICK, b)) for _, b in layout.y_ticks]
    ticks += [((w, b), (w + TICK, b)) for _, b in layout.right_ticks]
    frame = np.array([[at.world(p)[0], at.world(q)[0]] for p, q in box + ticks], np.float32)
    _lines(scene, f"{name}/axes", frame, PLOT_AXES, 1.5)
    for k, (text, a) in enumerate(layout.x_ticks):
        _label(scene, f"{name}/x_tick{k}", text, at.world((a, -2 * TICK))[0], "top-center")
    for k, (text, b) in enumerate(layout.y_ticks):
        _label(scene, f"{name}/y_tick{k}", text, at.world((-2 * TICK, b))[0], "center-right")
    for k, (text, b) in enumerate(layout.right_ticks):
        _label(scene, f"{name}/r_tick{k}", text, at.world((w + 2 * TICK, b))[0], "center-left")
    _label(scene, f"{name}/title", layout.title, at.world((0.5 * w, h + 0.16 * h))[0], "bottom-center", 1.2)
    _label(scene, f"{name}/x_label", layout.x_label, at.world((0.5 * w, -0.16 * h))[0], "top-center")
    _label(scene, f"{name}/y_label", layout.y_label, at.world((0.0, h + 0.02 * h))[0], "bottom-left")
    if layout.right_label:
        right = at.world((w, -0.3 * h))[0]  # a line under the x axis' label, to the right: clear of the y label
        _label(scene, f"{name}/r_label", layout.right_label, right, "top-right")
    nodes = PlotNodes(scene)
    for k, curve in enumerate(layout.curves):
        world = at.world(curve.points)
        px = DASH_PX if curve.dashed else CURVE_PX
        y = h - (0.07 + 0.075 * k) * h  # the legend: a short line and the curve's label, top left inside
        sample = at.world(np.array([(0.03 * w, y), (0.06 * w, y), (0.09 * w, y)]))
        _lines(scene, f"{name}/legend{k}", _segments(sample, 0, curve.dashed), curve.rgb, px)
        _label(scene, f"{name}/legend{k}/text", curve.label, at.world((0.1 * w, y))[0], "center-left")
        if curve.marker:
            cross = at.world(
                curve.points[0] + np.array([(-0.015, -0.015), (0.015, 0.015), (-0.015, 0.015), (0.015, -0.015)])
            )
            _lines(scene, f"{name}/curve{k}", cross.reshape(2, 2, 3), curve.rgb, CURVE_PX)
        elif curve.grows:
            head = _lines(scene, f"{name}/curve{k}/head", _segments(world[:1], 0, False), curve.rgb, px, visible=False)
            pieces = [
                _lines(
                    scene,
                    f"{name}/curve{k}/piece{p}",
                    _segments(world[start : start + PIECE_FRAMES + 1], start, curve.dashed),
                    curve.rgb,
                    px,
                    visible=False,
                )
                for p, start in enumerate(range(0, len(world) - PIECE_FRAMES, PIECE_FRAMES))
            ]
            nodes.growing.append(_Growing(curve, world, head, pieces))
        else:
            _lines(scene, f"{name}/curve{k}", _segments(world, 0, curve.dashed), curve.rgb, px)
    return nodes


def grow(nodes: PlotNodes, frame: int) -> None:
    """Show each growing curve from its first point up to point ``frame`` (call once per frame, in order)."""
    for g in nodes.growing:
        end = min(frame, len(g.world) - 1)
        while g.shown < len(g.pieces) and (g.shown + 1) * PIECE_FRAMES <= end:
            g.pieces[g.shown].visible = True
            g.shown += 1
        start = g.shown * PIECE_FRAMES
        shown = end > start
        if shown:
            g.head.points = _segments(g.world[start : end + 1], start, g.curve.dashed)
        if g.head.visible != shown:
            g.head.visible = shown
