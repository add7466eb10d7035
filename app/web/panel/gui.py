"""The control panel of one view: folders of sliders, buttons and read-outs.

``build_gui`` creates every control and returns a ``GuiHandles``; each
callback only posts an event (``events.py``) to the session's queue. The loop
reads slider values and writes them back (``write_values``) — never a callback.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import viser

from ... import colours
from ...scenario.motions import MOTIONS
from ...scenario.params import INJECTIONS, KINEMATICS
from ...scenario.preset import Preset
from ...scenario.sensor import SENSORS
from . import events as ev
from . import law_panel, motion_modes, whole_arm_panel
from .contact_panel import ContactControls, build_contact_folder
from .controls import ADAPTIVE_SLIDERS, ENDPOINT_SLIDERS, PAIRED, VIRTUAL_SLIDERS, Slider
from .events import Post
from .figure_view import FigureView, build_figure_view
from .motion_modes import DRAG
from .objects_folder import ObjectsGui, build_objects_folder
from .plots import LivePlots
from .record_panel import RecordHandles, build_record_folder
from .reproduce import EMPTY_TITLE, MAX_PANELS, TIME_ASPECT
from .slider_values import read_values, show_layout, write_values
from .table_controls import RegistryPanel

__all__ = ["EDITED", "FigureHandles", "GuiHandles", "SCENE_KEY", "build_gui", "mark_edited", "read_values",
           "show_case", "show_description", "show_dim", "show_layout", "show_preset", "write_values"]  # fmt: skip

SCENE_KEY = "  \n".join(
    (
        "**Scene key** (grid: 0.1 m cells)",
        "black dot: end-point X · green disc: X_d, where the end-point rests",
        "red: the LED (object); its thin see-through arrows are its drag handle, not the world axes",
        "blue disc: the virtual sphere of radius r (Law apf: rho0; cbf: r_min), orange while the LED is inside",
        "green zigzag: the virtual spring-damper dX_o, from the sphere's surface (r a) to the LED",
        "magenta arrow: the virtual force F_o (1 cm per N) · trails: end-point (black), LED (red), last 3 s",
        "after *Reproduce* on Figs. 5, 10: the cases' end-point paths, one colour each",
    )
)


@dataclass
class FigureHandles:
    """The reproduced figure's part of the panel (see reproduce.py)."""

    try_this: viser.GuiMarkdownHandle
    reproduce_mine: viser.GuiButtonHandle
    caption: viser.GuiMarkdownHandle
    plots: list[viser.GuiUplotHandle]
    analytic: viser.GuiCheckboxHandle
    download_png: viser.GuiButtonHandle
    view: FigureView | None = None  # the large view and the text size (figure_view)


@dataclass
class GuiHandles:
    preset: viser.GuiDropdownHandle
    description: viser.GuiMarkdownHandle
    case: viser.GuiDropdownHandle
    reproduce: viser.GuiButtonHandle
    progress: viser.GuiProgressBarHandle
    figure: FigureHandles
    download: viser.GuiButtonHandle
    motion: RegistryPanel  # "drag" or an entry of MOTIONS, with each motion's controls
    sensor: RegistryPanel  # an entry of SENSORS, with its controls
    anisotropic: viser.GuiCheckboxHandle
    pairs: dict[str, tuple[viser.GuiSliderHandle, ...]]  # x, y, z sliders of each diagonal (z: a 3-D task)
    r: viser.GuiSliderHandle
    phi_deg: viser.GuiSliderHandle
    adaptive: viser.GuiCheckboxHandle
    ns_enabled: viser.GuiCheckboxHandle
    dn: viser.GuiSliderHandle
    kn: viser.GuiSliderHandle
    play: viser.GuiButtonHandle
    single_step: viser.GuiButtonHandle
    reset: viser.GuiButtonHandle
    speed: viser.GuiSliderHandle
    reset_view: viser.GuiButtonHandle
    orbit: viser.GuiCheckboxHandle
    status: viser.GuiMarkdownHandle
    readout: viser.GuiMarkdownHandle
    plots: LivePlots
    kinematics: viser.GuiDropdownHandle  # [virtual] kinematics (eq. 8 reading)
    injection: viser.GuiDropdownHandle  # [virtual] injection (eq. 10 reading)
    whole_arm: whole_arm_panel.WholeArmGui | None = None
    law: law_panel.LawGui | None = None  # the Law folder ([law]: vbic, apf, cbf)
    contact: ContactControls | None = None  # the Contact folder
    axis: viser.GuiVector3Handle | None = None  # R(phi)'s axis, a 3-D task only
    record: RecordHandles | None = None  # the Record folder (record_panel.py)
    objects: ObjectsGui | None = None  # the Objects folder (objects_folder.py): objects 1 … n
    dim: int = 2  # the shown preset's task dimension: 3 shows the z sliders and the axis

    def single_sliders(self) -> dict[str, viser.GuiSliderHandle]:
        """The sliders without an x/y pair, by their key in the values dict (``controls``)."""
        return {"r": self.r, "phi_deg": self.phi_deg, "dn": self.dn, "kn": self.kn}


def _pair(gui: viser.GuiApi, s: Slider, post: Post) -> tuple[viser.GuiSliderHandle, ...]:
    """The x slider, and y, z (shown when anisotropic; z for a 3-D task only)."""
    x = gui.add_slider(s.label, s.lo, s.hi, s.step, s.lo, hint=f"{s.label} (x; y, z too unless anisotropic)")
    handles = [x]
    for axis in "yz":
        handles.append(
            gui.add_slider(
                s.label.replace(" (", f" {axis} ("),
                s.lo,
                s.hi,
                s.step,
                s.lo,
                visible=False,
                hint=f"{s.label} along {axis}",
            )
        )
    for handle in handles:
        handle.on_update(lambda _: post(ev.ValuesEdited(s.key)))
    return tuple(handles)


def _slider(gui, label, lo, hi, step, value, post: Post, hint: str) -> viser.GuiSliderHandle:
    handle = gui.add_slider(label, lo, hi, step, value, hint=hint)
    handle.on_update(lambda _: post(ev.ValuesEdited(label)))
    return handle


def build_gui(gui: viser.GuiApi, preset_titles: list[str], post: Post, title: str | None = None) -> GuiHandles:
    """Every folder of the panel, the preset dropdown at ``title``; events go to ``post(event)``."""
    with gui.add_folder("Paper figure"):
        preset = gui.add_dropdown("Preset", preset_titles, initial_value=title or preset_titles[0])
        description = gui.add_markdown("")
        case = gui.add_dropdown("Sweep case", ["-"])
        try_this = gui.add_markdown("")
        reproduce = gui.add_button(
            "Reproduce figure", icon=viser.Icon.PLAYER_PLAY, hint="Run every sweep case headless and overlay the curves"
        )
        mine_hint = "The preset's cases plus one more: the sliders as they are now"
        reproduce_mine = gui.add_button("Reproduce with my settings", icon=viser.Icon.USER, hint=mine_hint)
        progress = gui.add_progress_bar(0.0, visible=False, animated=True, color=colours.PROGRESS)  # (labelled below)
        caption = gui.add_markdown("")
        plots = [
            gui.add_uplot(
                (np.zeros(2), np.zeros(2)),
                ({"label": "t (s)"}, {"label": "-"}),
                title=EMPTY_TITLE,
                aspect=TIME_ASPECT,
                scales={"x": {"time": False, "range": (0.0, 1.0)}},
                visible=False,
            )
            for _ in range(MAX_PANELS)
        ]
        analytic = gui.add_checkbox(
            "Show eq. 14 (dashed)", True, hint="eq. 14's analytic step response, where it applies"
        )
        download = gui.add_button("Download CSV", icon=viser.Icon.DOWNLOAD, disabled=True)
        download_png = gui.add_button("Download PNG", icon=viser.Icon.PHOTO, disabled=True)
        view = build_figure_view(gui, post, MAX_PANELS)  # (a larger view of it, and the text size)
    figure = FigureHandles(try_this, reproduce_mine, caption, plots, analytic, download_png, view)
    reproduce_mine.on_click(lambda _: post(ev.ReproducePressed(mine=True)))
    analytic.on_update(lambda _: post(ev.FigureStyleEdited()))
    download_png.on_click(lambda e: post(ev.DownloadPressed(e.client, "png")))
    preset.on_update(lambda e: post(ev.PresetChosen(e.target.value)))
    case.on_update(lambda e: post(ev.CaseChosen(e.target.value)))
    reproduce.on_click(lambda _: post(ev.ReproducePressed()))
    download.on_click(lambda e: post(ev.DownloadPressed(e.client)))

    with gui.add_folder("Simulation"):
        status = gui.add_markdown("")
        play = gui.add_button("Pause", icon=viser.Icon.PLAYER_PAUSE)
        single_step = gui.add_button("Single step (1 control period)", icon=viser.Icon.PLAYER_TRACK_NEXT)
        reset = gui.add_button("Reset to preset", icon=viser.Icon.REFRESH)
        speed = gui.add_slider("Speed (x real time)", 0.1, 2.0, 0.1, 1.0)
        reset_view = gui.add_button("Reset view", icon=viser.Icon.CAMERA)
        orbit = gui.add_checkbox(
            "Orbit (free camera)", False, hint="Unticked: a planar arm stays top-down (pan, zoom); a 3-D one resets"
        )
        gui.add_markdown(SCENE_KEY)
    orbit.on_update(lambda e: post(ev.ViewReset(e.client)) if not e.target.value else None)
    play.on_click(lambda _: post(ev.PlayPressed()))
    single_step.on_click(lambda _: post(ev.SingleStepPressed()))
    reset.on_click(lambda _: post(ev.ResetPressed()))
    speed.on_update(lambda _: post(ev.SpeedEdited()))
    reset_view.on_click(lambda e: post(ev.ViewReset(e.client)))

    with gui.add_folder("Object (LED)"):
        gui.add_markdown("Drag the LED's arrows, or click the floor to place it (a step input).")
        motion = RegistryPanel.add(gui, MOTIONS, "Motion", post, ev.MotionEdited, extra=(DRAG,))
    objects = build_objects_folder(gui, post)
    with gui.add_folder("Vision sensor", expand_by_default=False):
        gui.add_markdown(
            "What the controller sees of the LED (the paper's PSD camera: +-3 mm, 2.6 ms); "
            "the pale ghost LED is the measurement."
        )
        sensor = RegistryPanel.add(gui, SENSORS, "Sensor model", post, ev.SensorEdited)
    with gui.add_folder("Readings of eqs. 8, 10", expand_by_default=False):
        kinematics = gui.add_dropdown(
            "Eq. 8 kinematics",
            KINEMATICS,
            initial_value="constant_a",
            hint="exact: a's own derivatives, (M_e + M_o Q) Xddot = ...",
        )
        injection = gui.add_dropdown(
            "Eq. 10 injection", INJECTIONS, initial_value="eq9", hint="literal: tau_o = J^T F_o as printed"
        )
    kinematics.on_update(lambda _: post(ev.ValuesEdited("kinematics")))
    injection.on_update(lambda _: post(ev.ValuesEdited("injection")))

    law = law_panel.build_folder(gui, post)
    with gui.add_folder("Analysis (eq. 14)"):
        readout = gui.add_markdown("")

    pairs = {}
    with gui.add_folder("End-point impedance (eq. 2)"):
        anisotropic = gui.add_checkbox(
            "Anisotropic (axes apart)", False, hint="Unticked, each y (and z) value follows its x value"
        )
        anisotropic.on_update(lambda _: post(ev.ValuesEdited("anisotropic")))
        for s in ENDPOINT_SLIDERS:
            pairs[s.key] = _pair(gui, s, post)
    with gui.add_folder("Virtual impedance (eqs. 6-8)"):
        r = _slider(gui, "r (m)", 0.02, 0.8, 0.01, 0.3, post, "radius of the virtual sphere")
        phi_deg = _slider(gui, "phi (deg)", -180.0, 180.0, 1.0, 0.0, post, "R(phi) turns the virtual force (Fig. 5)")
        axis = gui.add_vector3(
            "R(phi) axis",
            (0.0, 0.0, 1.0),
            min=(-1.0, -1.0, -1.0),
            max=(1.0, 1.0, 1.0),
            step=0.05,
            visible=False,
            hint="3-D: the axis R(phi) turns the virtual force about (any length, not 0)",
        )
        axis.on_update(lambda _: post(ev.ValuesEdited("axis")))
        for s in VIRTUAL_SLIDERS:
            pairs[s.key] = _pair(gui, s, post)
    with gui.add_folder("Adaptive impedance (eqs. 21-23)", expand_by_default=False):
        adaptive = gui.add_checkbox("Adaptive (replaces M_o, B_o, K_o)", False)
        adaptive.on_update(lambda _: post(ev.ValuesEdited("adaptive")))
        for s in ADAPTIVE_SLIDERS:
            pairs[s.key] = _pair(gui, s, post)
    with gui.add_folder("Null space", expand_by_default=False):
        ns_enabled = gui.add_checkbox(
            "Null-space damping on", True, hint="Off = the paper's law exactly (posture drifts)"
        )
        ns_enabled.on_update(lambda _: post(ev.ValuesEdited("ns_enabled")))
        dn = _slider(gui, "D_n (N m s/rad)", 0.0, 50.0, 0.5, 5.0, post, "null-space joint damping")
        kn = _slider(gui, "K_n (N m/rad)", 0.0, 200.0, 1.0, 0.0, post, "null-space stiffness towards q0")
    whole_arm = whole_arm_panel.build_folder(gui, post)
    contact = build_contact_folder(gui, post)
    record = build_record_folder(gui, post)
    with gui.add_folder("Live plots (last 10 s)"):
        plots = LivePlots.build(gui)
    assert set(pairs) == {s.key for s in PAIRED}
    return GuiHandles(
        preset,
        description,
        case,
        reproduce,
        progress,
        figure,
        download,
        motion,
        sensor,
        anisotropic,
        pairs,
        r,
        phi_deg,
        adaptive,
        ns_enabled,
        dn,
        kn,
        play,
        single_step,
        reset,
        speed,
        reset_view,
        orbit,
        status,
        readout,
        plots,
        kinematics,
        injection,
        whole_arm,
        contact=contact,
        axis=axis,
        law=law,
        record=record,
        objects=objects,
    )


def show_preset(
    h: GuiHandles, title: str, case: Preset, case_labels: list[str], motion_mode: str, try_this: str = ""
) -> None:
    """The preset's title, description, "try this" line, sweep cases and object motion (sliders: ``write_values``)."""
    h.preset.value = title
    show_dim(h, len(case.params.endpoint.M), case.obj.motion)
    show_description(h, case)
    h.figure.try_this.content = f"**Try this:** {try_this}" if try_this else ""
    h.figure.try_this.visible = bool(try_this)
    h.case.options = case_labels
    h.case.value = case.label
    h.case.visible = len(case_labels) > 1
    h.motion.dropdown.value = motion_mode
    h.motion.show_entry(motion_mode)
    h.motion.show_values(case.obj)
    h.sensor.dropdown.value = case.sensor.model
    h.sensor.show_entry(case.sensor.model)
    h.sensor.show_values(case.sensor)


def show_description(h: GuiHandles, case: Preset) -> None:
    """The preset's title and description at the top of the panel."""
    text = f"**{case.title}**\n\n{' '.join(case.description.split())}"
    if h.description.content != text:
        h.description.content = text


def show_dim(h: GuiHandles, dim: int, own_motion: str) -> None:
    """A 3-D task: the axis shown; the LED dragged or in the preset's own motion (the others' shipped
    examples are planar), without its planar-only controls; what is planar only (eq. 8/10 readings,
    contact, link spheres: ``preset.PLANAR_ONLY``) disabled, so the boundary refuses it from the page
    too."""
    h.dim = dim
    h.axis.visible = dim == 3
    h.axis.disabled = dim != 3
    h.motion.planar = dim == 2
    options = motion_modes.modes() if dim == 2 else (DRAG, own_motion)
    if tuple(h.motion.dropdown.options) != options:
        h.motion.dropdown.options = options
    planar_only = [h.kinematics, h.injection, h.contact["enabled"]]  # (the sensor's controls work in 3-D)
    for handle in (*planar_only, h.whole_arm.controls["enabled"]):
        if handle.disabled != (dim == 3):
            handle.disabled = dim == 3


EDITED = "(edited: the sliders differ from every case)"


def mark_edited(h: GuiHandles, case_labels: list[str]) -> None:
    """Say in the case dropdown that the sliders no longer show a preset case."""
    if h.case.value != EDITED:
        h.case.options = [*case_labels, EDITED]
        h.case.value = EDITED
        h.case.visible = True


def show_case(h: GuiHandles, case_labels: list[str], label: str) -> None:
    """The case dropdown on ``label`` (the sliders equal that case), without the "(edited...)" entry."""
    if list(h.case.options) != case_labels:
        h.case.options = case_labels
    h.case.value = label
