"""The object's body and the contact force F_c in the scene, beside ``scene.py``'s nodes.

When ``[contact]`` is on, the LED carries a ball: drawn as a grey disc with a dark rim and the LED
on top (above the LED's glow), of radius ρ − (the end-point marker's radius), so that the drawn
ball and the drawn end-point touch exactly when the contact force starts. F_c is an arrow of its
own colour (dark cyan) from the end-point, 0.5 cm per N: a 65 N bump is a 33 cm arrow. Nodes are
created once; ``draw_contact`` sends only what changed (call it inside the frame's ``atomic()``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import viser

from ... import colours
from ...scenario.contact import ContactParams

__all__ = [
    "BODY_Z",
    "CONTACT_FORCE_SCALE",
    "ContactHandles",
    "END_POINT_RADIUS",
    "RIM_POINTS",
    "add_contact_nodes",
    "body_radius",
    "draw_contact",
]

BODY_Z = 0.046  # above the LED's glow (radius 0.045), so the body is seen as a solid ball, its LED on top
END_POINT_RADIUS = 0.018  # m: scene.py's end-point marker, the end-effector's drawn ball
CONTACT_FORCE_SCALE = 0.005  # m of arrow per N of F_c
RIM_POINTS = 64  # points on the contact body's rim: round at any zoom, a small message


@dataclass
class ContactHandles:
    body: viser.CylinderHandle
    led_dot: viser.IcosphereHandle
    rim: viser.LineSegmentsHandle
    force: viser.ArrowsHandle
    shown: dict = field(default_factory=dict)  # what the browser has, to send only changes


def body_radius(params: ContactParams) -> float:
    """Drawn radius of the object's ball: ρ minus the end-point marker's, at least half of ρ."""
    return max(params.radius - END_POINT_RADIUS, 0.5 * params.radius)


def add_contact_nodes(scene: viser.SceneApi) -> ContactHandles:
    """The body (a child of the LED's frame ``/led``, so it moves with it) and the F_c arrow, hidden."""
    body = scene.add_cylinder(
        "/led/body", radius=1.0, height=0.004, color=colours.CONTACT_BODY, position=(0.0, 0.0, BODY_Z), visible=False
    )
    led_dot = scene.add_icosphere(
        "/led/body_led", radius=0.012, color=colours.LED, position=(0.0, 0.0, BODY_Z + 0.004), visible=False
    )
    angle = np.linspace(0.0, 2.0 * np.pi, RIM_POINTS)
    circle = np.column_stack([np.cos(angle), np.sin(angle), np.zeros(RIM_POINTS)]).astype(np.float32)
    rim = scene.add_line_segments(
        "/led/rim",
        np.stack([circle[:-1], circle[1:]], axis=1),
        colors=np.array(colours.CONTACT_RIM, np.uint8),
        thickness=3.0,
        thickness_units="screen",
        position=(0.0, 0.0, BODY_Z + 0.003),
        visible=False,
    )
    force = scene.add_arrows(
        "/contact_force",
        np.zeros((1, 2, 3), np.float32),
        colors=colours.F_CONTACT,
        shaft_radius=0.007,
        head_radius=0.017,
        head_length=0.035,
        visible=False,
    )
    return ContactHandles(body, led_dot, rim, force)


def _set(h: ContactHandles, key: str, value, apply) -> None:
    if h.shown.get(key) != value:
        apply(value)
        h.shown[key] = value


def draw_contact(h: ContactHandles, params: ContactParams, x_ee: tuple[float, float], f_contact) -> None:
    """Show the body at its radius while contact is on, and F_c from the end-point while it pushes."""
    on = params.enabled
    _set(h, "on", on, lambda v: [setattr(node, "visible", v) for node in (h.body, h.led_dot, h.rim)])
    if on:
        b = body_radius(params)
        _set(h, "radius", b, lambda v: (setattr(h.body, "scale", (v, v, 1.0)), setattr(h.rim, "scale", v)))
    fx, fy = f_contact
    pushing = on and math.hypot(fx, fy) > 1e-6
    _set(h, "pushing", pushing, lambda v: setattr(h.force, "visible", v))
    if pushing:
        start = (x_ee[0], x_ee[1], BODY_Z + 0.02)
        end = (start[0] + CONTACT_FORCE_SCALE * fx, start[1] + CONTACT_FORCE_SCALE * fy, start[2])
        h.force.points = np.array([[start, end]], np.float32)
