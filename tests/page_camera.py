"""World points onto the page: where the browser draws a scene point, from the camera it reported.

viser's client reports its camera (pose, vertical field of view, image size) to the server; the
scene's canvas box is read from the page. ``Projector.pixel(p)`` is the page pixel of world point
``p`` (pinhole, OpenCV convention: x right, y down, z forward), ``in_view`` whether it lies inside the
canvas box and in front of the camera.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from viser import transforms as tf

from browser_util import BOX_JS, SCENE_CANVAS


@dataclass(frozen=True)
class Projector:
    """The camera ``cam`` (a viser CameraHandle, read once) and the canvas ``box`` (page px)."""

    rotation: np.ndarray  # world → camera
    position: np.ndarray
    fov: float
    size: tuple[int, int]  # the camera's image (width, height), px
    box: dict

    @classmethod
    def of(cls, page, cam) -> Projector:
        box = page.evaluate(BOX_JS, SCENE_CANVAS)
        rotation = tf.SO3(np.asarray(cam.wxyz)).as_matrix().T
        return cls(rotation, np.asarray(cam.position, float), float(cam.fov), (cam.image_width, cam.image_height), box)

    def camera_point(self, p) -> np.ndarray:
        return self.rotation @ (np.asarray(p, float)[:3] - self.position)

    def pixel(self, p) -> np.ndarray:
        """The page pixel (x, y) of world point ``p`` (a planar (x, y) lies at z = 0)."""
        p = np.asarray(p, float)
        p = np.append(p, 0.0) if len(p) == 2 else p
        pc = self.camera_point(p)
        w, h = self.size
        f = 0.5 * h / math.tan(0.5 * self.fov)
        b = self.box
        return np.array([b["x"] + (0.5 * w + f * pc[0] / pc[2]) * b["width"] / w,
                         b["y"] + (0.5 * h + f * pc[1] / pc[2]) * b["height"] / h])  # fmt: skip

    def metres_per_pixel(self, p) -> float:
        """The size of one page pixel at world point ``p``, m (across the view)."""
        w, h = self.size
        f = 0.5 * h / math.tan(0.5 * self.fov)
        return float(self.camera_point(np.append(p, 0.0) if len(p) == 2 else p)[2]) / f * w / self.box["width"]

    def in_view(self, p, within: dict | None = None) -> bool:
        """``p`` is drawn inside ``within`` (a page box; default the canvas) and in front of the camera."""
        p = np.asarray(p, float)
        if self.camera_point(np.append(p, 0.0) if len(p) == 2 else p)[2] <= 0.0:
            return False
        b = within or self.box
        x, y = self.pixel(p)
        return b["x"] <= x <= b["x"] + b["width"] and b["y"] <= y <= b["y"] + b["height"]
