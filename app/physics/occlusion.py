"""Line of sight: which objects a camera at C sees (the paper's conclusion: "if the object is
occluded by other object, the virtual impedance should be set to the occluding object").

Object k at P_k is *seen* when the segment C → P_k passes no nearer than r_j to every other object
j nearer the camera (|P_j − C| < |P_k − C|), and, with the arm among the occluders, no nearer than
the capsule radius ρ to every link segment A → B:

    dist(P, [C, Q]) = |P − (C + s (Q − C))|,   s = clip((P − C)·(Q − C) / |Q − C|², 0, 1)
    dist([C, Q], [A, B]) = min over s, u ∈ [0, 1] of |C + s (Q − C) − A − u (B − A)|

(the closest points of two segments, clamped: Ericson, *Real-Time Collision Detection*, sec. 5.1.9).
Pure functions of points given as d floats (d = 2 or 3).
"""

from __future__ import annotations

import math

__all__ = ["point_segment_distance", "segment_segment_distance", "seen_flags"]


def _sub(a, b):
    return [p - q for p, q in zip(a, b)]


def _dot(a, b) -> float:
    return sum(p * q for p, q in zip(a, b))


def point_segment_distance(p, c, q) -> float:
    """The distance from the point p to the segment c → q, m."""
    d, w = _sub(q, c), _sub(p, c)
    dd = _dot(d, d)
    s = 0.0 if dd == 0.0 else min(1.0, max(0.0, _dot(w, d) / dd))
    return math.sqrt(sum((wi - s * di) ** 2 for wi, di in zip(w, d)))


def segment_segment_distance(p1, q1, p2, q2) -> float:
    """The least distance between the segments p1 → q1 and p2 → q2, m."""
    d1, d2, r = _sub(q1, p1), _sub(q2, p2), _sub(p1, p2)
    a, e, f = _dot(d1, d1), _dot(d2, d2), _dot(d2, r)
    if a == 0.0 and e == 0.0:
        return math.sqrt(_dot(r, r))
    if a == 0.0:
        s, t = 0.0, min(1.0, max(0.0, f / e))
    else:
        c = _dot(d1, r)
        if e == 0.0:
            s, t = min(1.0, max(0.0, -c / a)), 0.0
        else:
            b = _dot(d1, d2)
            denom = a * e - b * b
            s = min(1.0, max(0.0, (b * f - c * e) / denom)) if denom > 0.0 else 0.0
            t = (b * s + f) / e
            if t < 0.0:
                s, t = min(1.0, max(0.0, -c / a)), 0.0
            elif t > 1.0:
                s, t = min(1.0, max(0.0, (b - c) / a)), 1.0
    gap = [p + s * u - q - t * v for p, u, q, v in zip(p1, d1, p2, d2)]
    return math.sqrt(_dot(gap, gap))


def seen_flags(camera, positions, radii, links=(), link_radius: float = 0.0) -> tuple[bool, ...]:
    """For each object k (``positions`` P_k, ``radii`` r_k): seen from ``camera`` past the other
    objects nearer the camera and the ``links`` (segments (A, B), capsules of ``link_radius``)."""
    reach = [math.dist(camera, p) for p in positions]
    flags = []
    for k, p in enumerate(positions):
        hidden = any(
            j != k and reach[j] < reach[k] and point_segment_distance(q, camera, p) < radii[j]
            for j, q in enumerate(positions)
        )
        if not hidden and links:
            hidden = any(segment_segment_distance(camera, p, a, b) < link_radius for a, b in links)
        flags.append(not hidden)
    return tuple(flags)
