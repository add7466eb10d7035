"""Nothing non-finite is published: the last check on a frame before it is drawn.

The simulation already stops a diverging run (``Simulation.check_speeds`` every step,
``check_finite`` every frame); this catches anything else that would reach the browser
(an object motion, a trail, a parameter shown as a radius) and names it.
"""

from __future__ import annotations

import math

import numpy as np

from ..scene.scene import SceneFrame

__all__ = ["frame_problem"]


def frame_problem(frame: SceneFrame) -> str | None:
    """None if every number the frame would send is finite, else what is not."""
    for pose in frame.bodies:  # (a few floats each: math, not numpy, 10x cheaper per frame)
        numbers = (pose.yaw, *pose.position, *(() if pose.wxyz is None else pose.wxyz))
        if not all(map(math.isfinite, numbers)):
            return f"the pose of link {pose.name} is not finite"
    points = {
        "end-point": frame.x_ee,
        "object": frame.x_obj,
        "X_d": frame.x_desired,
        "virtual force": frame.f_virtual,
        "sphere radius": (frame.r,),
        "measured object": frame.x_obj_seen or (0.0,),
    }
    for name, values in points.items():
        if not all(math.isfinite(v) for v in values):
            return f"the {name} is not finite ({', '.join(f'{v:g}' for v in values)})"
    if not (np.isfinite(frame.trail_ee).all() and np.isfinite(frame.trail_obj).all()):
        return "a trail is not finite"
    return None
