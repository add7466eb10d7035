"""The *Contact* folder (issue 10): a body on the LED, its radius, stiffness and damping; the read-out.

Callbacks only post ``("contact", None)``; the session reads the controls (``read_contact``), builds
``ContactParams`` (which refuses what is out of range, naming the key) and swaps it into the
simulation between steps.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import viser

from ..scenario.contact import ContactParams

Post = Callable[[str, object], None]


@dataclass
class ContactControls:
    enabled: viser.GuiCheckboxHandle
    radius: viser.GuiSliderHandle
    stiffness: viser.GuiSliderHandle
    damping: viser.GuiSliderHandle


def build_contact_folder(gui: viser.GuiApi, post: Post) -> ContactControls:
    with gui.add_folder("Contact", expand_by_default=False):
        gui.add_markdown(
            "A real body on the LED: a penalty contact F_c with the end-effector, felt by the arm "
            "through Jᵀ F_c and measured as F_ext of eq. 9 (an ideal force sensor)."
        )
        enabled = gui.add_checkbox("Contact on", False, hint="The LED carries a ball that can hit the end-effector")
        radius = gui.add_slider(
            "rho (m)", 0.01, 0.3, 0.005, 0.05, hint="object + end-effector radii: they touch at |X - X_o| = rho"
        )
        stiffness = gui.add_slider("k_c (N/m)", 100.0, 1.0e5, 100.0, 2.0e4, hint="contact stiffness")
        damping = gui.add_slider("c_c (N s/m)", 0.0, 500.0, 1.0, 50.0, hint="contact damping along the normal")
    controls = ContactControls(enabled, radius, stiffness, damping)
    for handle in (enabled, radius, stiffness, damping):
        handle.on_update(lambda _: post("contact", None))
    return controls


def read_contact(c: ContactControls) -> ContactParams:
    """ContactParams from the controls; ParameterError (naming the key) if out of range."""
    return ContactParams(bool(c.enabled.value), float(c.radius.value), float(c.stiffness.value), float(c.damping.value))


def write_contact(c: ContactControls, params: ContactParams) -> None:
    """Show ``params`` (widening a slider's range when a preset is beyond it)."""
    c.enabled.value = params.enabled
    for handle, value in ((c.radius, params.radius), (c.stiffness, params.stiffness), (c.damping, params.damping)):
        handle.min, handle.max = min(handle.min, value), max(handle.max, value)
        handle.value = value


def contact_status(params: ContactParams, f_contact, peak: float) -> str:
    """One read-out line: touching or not, |F_c| now and the peak |F_c| of the last touch (over substeps)."""
    if not params.enabled:
        return "contact off"
    now = math.hypot(*f_contact)
    state = f"**touching**, |F_c| = {now:.1f} N" if now > 0.0 else "apart"
    return f"contact: {state} · peak of the last touch {peak:.1f} N"
