"""The panel's sliders as values and back: ``read_values`` gives the dict ``controls.params_from_values``
reads, ``write_values`` shows one, ``show_layout`` the sliders the mode shows (y, z only when
anisotropic; the constant or the adaptive virtual impedance's). ``h`` is the panel's ``gui.GuiHandles``."""

from __future__ import annotations

from . import law_panel, whole_arm_panel
from .table_controls import set_value

__all__ = ["read_values", "show_layout", "write_values"]


def read_values(h) -> dict:
    """The slider state as the dict ``controls.params_from_values`` reads (y follows x unless anisotropic)."""
    values = {key: handle.value for key, handle in h.single_sliders().items()}
    values |= {
        "adaptive": h.adaptive.value,
        "ns_enabled": h.ns_enabled.value,
        "anisotropic": h.anisotropic.value,
        "kinematics": h.kinematics.value,
        "injection": h.injection.value,
    }
    for key, (x, y, z) in h.pairs.items():
        apart = h.anisotropic.value
        values[key] = (x.value, y.value if apart else x.value, z.value if apart else x.value)[: h.dim]
    if h.dim == 3:
        values["axis"] = tuple(float(v) for v in h.axis.value)
    values.update(whole_arm_panel.read(h.whole_arm))
    values.update(law_panel.read(h.law))
    return values


def write_values(h, values: dict) -> None:
    """Show ``values`` in the sliders (widening a range when a preset is beyond it)."""
    for key, handles in h.pairs.items():
        for handle, value in zip(handles, values[key]):
            set_value(handle, value)
    for key, handle in h.single_sliders().items():
        set_value(handle, values[key])
    h.adaptive.value = values["adaptive"]
    h.ns_enabled.value = values["ns_enabled"]
    h.anisotropic.value = values["anisotropic"]
    h.kinematics.value = values["kinematics"]
    h.injection.value = values["injection"]
    h.axis.value = values["axis"]
    whole_arm_panel.write(h.whole_arm, values)
    law_panel.write(h.law, values)
    show_layout(h)


def show_layout(h) -> None:
    """y (and z, in 3-D) sliders only when anisotropic; constant or adaptive sliders by the mode."""
    law_panel.show_kind(h.law)
    adaptive = h.adaptive.value
    for key, (x, *others) in h.pairs.items():
        in_mode = key in ("zeta", "omega_n", "m_max") if adaptive else key not in ("zeta", "omega_n", "m_max")
        x.disabled = not in_mode and key in ("mo", "bo", "ko")
        for i, other in enumerate(others):
            shown = h.anisotropic.value and i + 2 <= h.dim
            if other.visible != shown:
                other.visible = shown
            if not h.anisotropic.value and other.value != x.value:
                other.value = x.value
