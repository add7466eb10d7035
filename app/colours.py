"""Every colour the app draws with, in one table: the 3-D scene, the live plots, the figures, the recordings.

The scene's colours are RGB triples of 0-255 ints (what viser takes); the plots' and figures' are
``"#rrggbb"`` strings (what uPlot and matplotlib take); ``rgb_of`` turns one into the other (a figure's
case drawn on the floor in its figure's colour). A thing keeps its colour everywhere it is drawn: the
LED is red in the scene and its line in the plots, F_o magenta as an arrow and as a curve.
"""

from __future__ import annotations

__all__ = [
    "ANALYTIC_LINE",
    "BLUE",
    "CAMERA",
    "CONTACT_BODY",
    "CONTACT_RIM",
    "DESIRED",
    "END_POINT",
    "F_CONTACT",
    "F_VIRTUAL",
    "F_VIRTUAL_LINE",
    "GREEN",
    "HIDDEN_VEIL",
    "LED",
    "LED_GLOW",
    "LED_SEEN",
    "LINK_GREY",
    "LINK_SPHERE_OUT",
    "MEASURED_LINE",
    "NOTICE_WARNING",
    "OBJECT_1",
    "OBJECT_2",
    "OBJECT_3",
    "OBJECT_LINE",
    "ORANGE",
    "PALETTE",
    "PALETTE_NAMES",
    "PLOT_AXES",
    "PROGRESS",
    "PURPLE",
    "RED",
    "SCALE_BAR",
    "SIGHT_HIDDEN",
    "SIGHT_SEEN",
    "SPHERE_IN",
    "SPHERE_OUT",
    "SPRING",
    "TRAIL_EE",
    "rgb_of",
]

# ----- the 3-D scene (RGB, 0-255) -----
LED = (255, 40, 30)  # the object X_o: red (its core, its trail, the dot on its contact body)
LED_GLOW = (255, 120, 80)  # the LED's halo
LED_SEEN = (255, 200, 60)  # where the sensor sees the LED (the ghost; its plot line is MEASURED_LINE)
SPHERE_OUT = (70, 130, 230)  # the virtual sphere with the object outside: blue
SPHERE_IN = (245, 140, 40)  # ... with the object inside: orange (a link's sphere with the object inside too)
LINK_SPHERE_OUT = (120, 120, 200)  # a link's sphere (whole-arm avoidance), the object outside
F_VIRTUAL = (200, 30, 200)  # F_o's arrow: magenta (and a link's force)
F_CONTACT = (0, 120, 140)  # the contact force F_c's arrow: dark cyan
CONTACT_BODY = (150, 150, 160)  # the object's body when contact is on (a disc of the contact radius)
CONTACT_RIM = (70, 70, 80)  # its rim
SPRING = (30, 140, 60)  # the virtual spring from X to X_o while the object is inside: green
DESIRED = (40, 170, 80)  # X_d's marker: green
END_POINT = (30, 30, 30)  # the end-point X
TRAIL_EE = (40, 40, 40)  # the end-point's trail
SCALE_BAR = (20, 20, 20)  # the metre bar on the floor
LINK_GREY = (150, 150, 150)  # a URDF link whose material names no colour
PLOT_AXES = (60, 60, 60)  # a recording's plot axes, drawn in its scene
OBJECT_1, OBJECT_2, OBJECT_3 = (40, 110, 230), (30, 160, 90), (160, 60, 200)  # [[objects]]: blue, green, purple
HIDDEN_VEIL = (235, 235, 235)  # the pale shell over an object the camera does not see (drawn faded)
CAMERA = (20, 20, 20)  # the camera's marker
SIGHT_SEEN = (90, 170, 90)  # a line of sight to an object the camera sees
SIGHT_HIDDEN = (190, 190, 190)  # ... to one it does not

# ----- plots and figures ("#rrggbb") -----
# one colour per case of a figure: matplotlib's tab10, then one more (a figure shows at most this many cases)
PALETTE = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#bcbd22", "#17becf", "#7b4173")
PALETTE_NAMES = ("blue", "orange", "green", "red", "purple", "brown", "pink", "olive", "cyan", "plum")  # for captions
BLUE, ORANGE, GREEN, RED, PURPLE = PALETTE[:5]  # the live plots' series, in the figures' order
OBJECT_LINE = "#555555"  # the object's line in a figure, and its axis
ANALYTIC_LINE = "#000000"  # eq. 14's analytic curve, dashed
F_VIRTUAL_LINE = "#c020c0"  # |F_o|'s curve: F_VIRTUAL's magenta
MEASURED_LINE = "#e0a000"  # the sensor's X_o: LED_SEEN's amber, darker to read on white

# ----- the panel -----
NOTICE_WARNING = "yellow"  # a notification that something was refused or is busy (a Mantine colour name, viser's)
PROGRESS = "blue"  # the Reproduce progress bar (a Mantine colour name)


def rgb_of(hex_colour: str) -> tuple[int, int, int]:
    """``"#rrggbb"`` as (r, g, b), 0-255."""
    return tuple(int(hex_colour[i : i + 2], 16) for i in (1, 3, 5))
