"""The floor's labels ("X_d", the scale bar's) placed where they cover nothing that matters.

"X_d" had covered the LED and its handle when the LED came near X_d, and the scale bar's label sat on
Fig. 10's LED path. A planar arm's labels are drawn in scene units (``LABEL_HEIGHT`` × the arm's reach
high), so their boxes are known in world metres: text of n characters, height h, is about
``CHAR_WIDTH`` · n · h wide, and lies on the side of its anchor point that its ``anchor`` names. Each
label has candidate places (an offset from its point and an anchor), tried in order each frame: the
first whose box keeps ``CLEARANCE`` from every obstacle (the LED's glow, its handle's two arrows, the
end-point, the trails, the LED's whole opening path) is used; with none clear, the label is hidden.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "CHAR_WIDTH",
    "CLEARANCE",
    "LABEL_HEIGHT",
    "FloorLabel",
    "Place",
    "choose",
    "obstacles",
    "opening_path",
    "text_box",
]

LABEL_HEIGHT = 0.04  # a label's height over the arm's reach (5.6 cm for the 4-link arm)
CHAR_WIDTH = 0.65  # a character's width over the text's height (sans-serif, generous)
CLEARANCE = 0.01  # m kept between a label's box and an obstacle's disc
LED_RADIUS = 0.045  # m: the LED's glow (scene.build_scene)
END_POINT_RADIUS = 0.018  # m
ARROW_RADIUS = 0.012  # m: half the width of a handle's arrow, as drawn
PATH_RADIUS = 0.006  # m: half a trail's width at the opening zoom


@dataclass(frozen=True)
class Place:
    """A candidate place: ``offset`` (m, x, y) from the label's point, and viser's ``anchor`` there."""

    offset: tuple[float, float]
    anchor: str


@dataclass(frozen=True)
class FloorLabel:
    """A label of ``text``, ``height`` m high, on the floor; its ``places`` in order of preference."""

    name: str
    text: str
    height: float
    places: tuple[Place, ...]


def text_box(point, anchor: str, text: str, height: float) -> tuple[float, float, float, float]:
    """(x0, x1, y0, y1), m: the box of ``text`` whose ``anchor`` ("bottom-left", "center-right" ...) is at
    ``point`` (the text lies above a bottom anchor, left of a right one, centred on a centre one)."""
    w, h = CHAR_WIDTH * len(text) * height, height
    vertical, horizontal = anchor.split("-")
    x, y = float(point[0]), float(point[1])
    x0 = {"left": x, "right": x - w, "center": x - 0.5 * w}[horizontal]
    y0 = {"bottom": y, "top": y - h, "center": y - 0.5 * h}[vertical]
    return (x0, x0 + w, y0, y0 + h)


def _clear(box, centres: np.ndarray, radii: np.ndarray) -> bool:
    """No disc (centre, radius) comes within CLEARANCE of ``box``."""
    if len(centres) == 0:
        return True
    x0, x1, y0, y1 = box
    dx = np.maximum(np.maximum(x0 - centres[:, 0], centres[:, 0] - x1), 0.0)
    dy = np.maximum(np.maximum(y0 - centres[:, 1], centres[:, 1] - y1), 0.0)
    return bool(np.all(np.hypot(dx, dy) > radii + CLEARANCE))


def obstacles(x_obj, x_ee, handle_arrow: float, paths=()) -> tuple[np.ndarray, np.ndarray]:
    """The discs a label must not cover, (N, 2) centres and (N,) radii, m: the LED's glow, its handle's
    x and y arrows (``handle_arrow`` m long, from the LED), the end-point and every point of ``paths``."""
    led = np.asarray(x_obj, float)[:2]
    along = np.linspace(0.0, handle_arrow, 11)[:, None]
    arrows = np.vstack([led + along * (1.0, 0.0), led + along * (0.0, 1.0)])
    centres = [led[None, :], arrows, np.asarray(x_ee, float)[None, :2]]
    radii = [[LED_RADIUS], np.full(len(arrows), ARROW_RADIUS), [END_POINT_RADIUS]]
    for path in paths:
        path = np.asarray(path, float)
        if path.ndim == 2 and len(path):
            centres.append(path[:, :2])
            radii.append(np.full(len(path), PATH_RADIUS))
    return np.vstack(centres), np.concatenate([np.asarray(r, float) for r in radii])


def choose(label: FloorLabel, point, discs: tuple[np.ndarray, np.ndarray]) -> Place | None:
    """The first of the label's places (about world ``point``) whose box is clear of ``discs``; None: none."""
    for place in label.places:
        at = (float(point[0]) + place.offset[0], float(point[1]) + place.offset[1])
        if _clear(text_box(at, place.anchor, label.text, label.height), *discs):
            return place
    return None


def opening_path(motion, seconds: float, samples: int = 200) -> np.ndarray:
    """The LED's positions along ``motion`` over its first ``seconds`` (``samples`` of them), m."""
    return np.array([np.asarray(motion.state(t).position, float) for t in np.linspace(0.0, seconds, samples)])
