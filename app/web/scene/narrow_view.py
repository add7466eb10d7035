"""A narrow view (a phone held upright): the panel collapsed, the camera fitted to what matters.

On a 393×727 phone the panel's bottom sheet covered 60 % of the screen and the LED or the end-point
sat under it. A view whose canvas is narrow (``is_narrow``: under ``NARROW_PX`` wide, or taller than
wide) opens with the panel minimized (its bar stays at the bottom) and a camera that frames the
arm's base, the virtual sphere about X(0) and the LED's opening motion in the canvas above that bar.

The pinhole camera sees, at distance D along its axis, a half-height D tan(fov/2) and a half-width
D tan(fov/2) w/h (fov: the vertical field of view; w/h: the canvas's aspect). ``fit_camera`` takes
the smallest D at which the points' box (plus ``MARGIN``) fits both, in the canvas's upper
1 − ``BAR_SHARE`` (the minimized panel's bar below it).
"""

from __future__ import annotations

import math

import numpy as np

from .view import VIEW_3D, CameraAim

__all__ = ["BAR_SHARE", "FRAME_SECONDS", "MARGIN", "NARROW_PX", "fit_camera", "frame_points", "is_narrow"]

NARROW_PX = 600  # px: a canvas narrower than this is a phone's (or a narrow window's)
BAR_SHARE = 0.18  # of the canvas's height kept clear at the bottom: the minimized panel's bar
FRAME_SECONDS = 2.0  # s of the LED's opening motion that is framed (Fig. 4's period)
MARGIN = 1.15  # the fitted box is this much larger than the points' (the LED's glow, the sphere's rim)


def is_narrow(width: int, height: int) -> bool:
    """A canvas of ``width`` × ``height`` px (0: not reported yet) is narrow: a phone upright."""
    return width > 0 and height > 0 and (width < NARROW_PX or width < 0.9 * height)


def frame_points(x0, r: float, motion) -> np.ndarray:
    """What is framed, world m: the arm's base, the virtual sphere of radius ``r`` about X(0) = ``x0``
    (its extreme points along each axis) and the LED along ``motion`` over its first FRAME_SECONDS."""
    x0 = np.asarray(x0, float)
    axes = np.eye(len(x0))
    sphere = [x0 + r * e for e in np.vstack([axes, -axes])]
    led = [np.asarray(motion.state(t).position, float) for t in np.linspace(0.0, FRAME_SECONDS, 21)]
    return np.array([np.zeros(len(x0)), x0, *sphere, *led])


def fit_camera(points, fov: float, aspect: float, three_d: bool) -> CameraAim:
    """The camera that shows every world point of ``points`` (N, 2 or 3; m) in a canvas of ``aspect``
    (w/h) and vertical field of view ``fov`` (rad): top-down for a planar arm, along ``VIEW_3D`` for a
    3-D one; the points in the canvas's upper 1 − BAR_SHARE."""
    pts = np.asarray(points, float)
    pts = np.column_stack([pts, np.zeros(len(pts))]) if pts.shape[1] == 2 else pts
    tan_v = math.tan(0.5 * fov) * (1.0 - BAR_SHARE)  # (the usable height's half-angle, about its middle)
    tan_h = math.tan(0.5 * fov) * aspect
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    centre = 0.5 * (lo + hi)
    if three_d:  # the points' bounding sphere in the narrower of the two angles
        radius = MARGIN * float(np.max(np.linalg.norm(pts - centre, axis=1)))
        distance = radius / math.sin(math.atan(min(tan_v, tan_h)))
        direction = np.array(VIEW_3D) / np.linalg.norm(VIEW_3D)
        return CameraAim(tuple((centre + distance * direction).tolist()), tuple(centre.tolist()))
    half = MARGIN * 0.5 * (hi - lo)[:2]
    height = max(half[0] / tan_h, half[1] / tan_v, 0.3)
    # the box's middle sits BAR_SHARE/2 of the canvas above the canvas's middle: look that far below it
    look = (float(centre[0]), float(centre[1] - BAR_SHARE * height * math.tan(0.5 * fov)), 0.0)
    return CameraAim((look[0], look[1] - 0.02 * height, height), look)
