"""The *Law* folder: which avoidance law acts (``[law] kind``: vbic, apf, cbf) and its parameters.

Built from ``Law``'s declared keys (``table_controls.add_controls``): the *Law* dropdown, η and ρ₀
(apf), r_min, α₁, α₂ (cbf); only the chosen law's sliders are shown. Callbacks only post
``ValuesEdited("law")`` like every slider; the loop reads the values (``read``) into
``controls.params_from_values``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import viser

from ...scenario.law import Law
from . import table_controls
from .events import Post, ValuesEdited

__all__ = ["LawGui", "build_folder", "read", "show_kind", "write"]

SHOWN = {"vbic": (), "apf": ("eta", "rho0"), "cbf": ("r_min", "alpha1", "alpha2")}  # sliders per kind
NOTES = {
    "vbic": "The paper's law (eqs. 6-9): the virtual sphere r and M_o, B_o, K_o act.",
    "apf": "Khatib's potential U = 1/2 eta (1/rho - 1/rho0)^2, F = -grad U into the same M_e, B_e, K_e. "
    "The circle drawn is rho0.",
    "cbf": "Barrier h = |X - X_o|^2 - r_min^2 >= 0 filters the impedance's Xddot (least change). "
    "The circle drawn is r_min.",
}


@dataclass
class LawGui:
    controls: dict[str, Any]  # field name of Law → its control
    note: viser.GuiMarkdownHandle


def build_folder(gui: viser.GuiApi, post: Post) -> LawGui:
    """The folder: the *Law* dropdown, each law's sliders and a one-line note."""
    with gui.add_folder("Law (beside eq. 9)", expand_by_default=False):
        controls = table_controls.add_controls(gui, Law, post, lambda _: ValuesEdited("law"))
        note = gui.add_markdown(NOTES["vbic"])
    handles = LawGui(controls, note)
    show_kind(handles)
    return handles


def read(h: LawGui) -> dict:
    return {"law": table_controls.values(h.controls)}


def write(h: LawGui, values: dict) -> None:
    for name, value in values["law"].items():
        table_controls.set_value(h.controls[name], value)
    show_kind(h)


def show_kind(h: LawGui) -> None:
    """Only the chosen law's sliders visible, and its note."""
    kind = h.controls["kind"].value
    for name, handle in h.controls.items():
        shown = name == "kind" or name in SHOWN.get(kind, ())
        if handle.visible != shown:
            handle.visible = shown
    h.note.content = NOTES.get(kind, "")
