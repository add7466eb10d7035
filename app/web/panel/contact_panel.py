"""The *Contact* folder, made from ``[contact]``'s declared keys, and its read-out line.

The controls come from ``ContactParams``' key declarations (``table_controls.add_controls``):
enable, radius, stiffness, damping. Callbacks only post ``ValuesEdited("contact")``; the session
reads them back (``read_contact``: ``ContactParams`` refuses what is out of range, naming the
key) and swaps the result into the simulation between steps.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import viser

from ...scenario import keys
from ...scenario.contact import ContactParams
from .events import ValuesEdited
from .table_controls import add_controls, show, values

__all__ = ["ContactControls", "build_contact_folder", "contact_status", "read_contact", "write_contact"]

Post = Callable[[str, object], None]
ContactControls = dict[str, Any]  # field name → handle


def build_contact_folder(gui: viser.GuiApi, post: Post) -> ContactControls:
    with gui.add_folder("Contact", expand_by_default=False):
        gui.add_markdown(
            "A real body on the LED: a penalty contact F_c with the end-effector, felt by the arm "
            "through Jᵀ F_c and measured as F_ext of eq. 9 (an ideal force sensor)."
        )
        return add_controls(gui, ContactParams, post, lambda _: ValuesEdited("contact"))


def read_contact(controls: ContactControls, current: ContactParams) -> ContactParams:
    """``current`` with the folder's values; ParameterError (naming the key) if out of range."""
    return keys.with_gui_values(current, values(controls))


def write_contact(controls: ContactControls, params: ContactParams) -> None:
    show(controls, params)


def contact_status(params: ContactParams, f_contact, peak: float, run_peak: float | None = None) -> str:
    """One read-out line: touching or not, |F_c| now, the peak |F_c| of the last touch and of the run
    (since the reset; over substeps: a later, softer bump must not hide the first)."""
    if not params.enabled:
        return "contact off"
    now = math.hypot(*f_contact)
    state = f"**touching**, |F_c| = {now:.1f} N" if now > 0.0 else "apart"
    run = "" if run_peak is None else f" · peak of the run {max(run_peak, peak):.1f} N"
    return f"contact: {state} · peak of the last touch {peak:.1f} N{run}"
