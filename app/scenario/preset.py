"""Preset files (``presets/*.toml``, docs/design.md §4): load, validate every key, expand sweeps.

A ``Preset`` is one runnable case; a ``PresetFile`` holds the base case and one
case per ``[[sweep]]`` entry (each entry's dotted keys override the file, and
the result is validated again). ``--set`` overrides apply to the raw file
before anything is read. Positions are relative to the initial end-point X(0).
"""

from __future__ import annotations

import copy
import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..exceptions import ParameterError, PresetError
from ..mat2 import FrozenArrays
from . import toml_file
from .contact import ContactParams
from .figure_layout import DEFAULT as DEFAULT_PANELS
from .figure_layout import PanelSpec, read_panels
from .law import Law
from .motions import MOTIONS
from .object_set import read_objects
from .opening import Opening, read_opening
from .params import (
    COMBINES,
    INJECTIONS,
    KINEMATICS,
    AdaptiveGains,
    ControlParams,
    EndpointImpedance,
    NullSpace,
    VirtualImpedance,
)
from .registry import Section
from .resources import default_posture, preset_names, presets_dir, robot_names, task_dim
from .schema import Table
from .sensor import SENSORS
from .sensor_kinds import apply_profile
from .vision import SensorSpec  # (importing vision registers [sensor] model "vision")
from .whole_arm import WholeArm, check_robot, default_points

MAX_DURATION = 3600.0  # s, the key ``duration`` (and ``vbic-demo run --duration``)
# A run keeps every step of every case in memory (~20 floats a step): 4e6 steps is ~0.6 GiB,
# one hour at the default dt = 1 ms. duration/dt over all cases of a file must stay below.
MAX_STEPS = 4_000_000


# Tables without a selector, one class each (fields declared with ``keys.key``): name → class.
# A new table is one class and one entry here; ``Preset.table(name)`` holds it (absent: defaults).
SECTIONS: dict[str, type] = {"contact": ContactParams}


@dataclass(frozen=True)
class Preset(FrozenArrays):
    """One runnable case: robot, posture, timing, control parameters and object."""

    title: str
    figure: str
    description: str
    robot: str
    q0: np.ndarray
    duration: float
    dt: float
    params: ControlParams
    obj: Any  # an entry of motions.MOTIONS (``obj.motion`` names it); ``obj.build(X(0))`` is the Motion
    sensor: Any = SensorSpec()  # an entry of sensor.SENSORS (``sensor.model``); ``sensor.build(dt)``
    label: str = ""
    tables: tuple[tuple[str, Any], ...] = ()  # (name, instance) of every SECTIONS table (picklable, frozen)
    objects: tuple = ()  # objects 1 … n (``[[objects]]``: object_set.ExtraObject); ``obj`` is object 0

    def table(self, name: str) -> Any:
        """What the preset's table ``[name]`` holds (``object``, ``sensor`` and every SECTIONS table)."""
        return {"object": self.obj, "sensor": self.sensor, **dict(self.tables)}[name]


@dataclass(frozen=True)
class PresetFile:
    """A preset file and its sweep cases (one case when it has no ``[[sweep]]``)."""

    name: str
    source: str
    base: Preset
    cases: tuple[Preset, ...]
    panels: tuple[PanelSpec, ...] = DEFAULT_PANELS  # the reproduced figure's layout ([[panel]])
    opening: Opening = Opening()  # the case the app shows first, the "try this" line ([app])


def load(name_or_path: str, overrides: dict[str, Any] | None = None, max_cases: int | None = None) -> PresetFile:
    """Read a preset by name (``presets/NAME.toml``) or path, apply ``overrides``, validate all
    (``max_cases``: refuse more ``[[sweep]]`` cases than that before any case is read)."""
    path = resolve(name_or_path)
    raw = toml_file.read(path, lambda problem: PresetError(path.name, "", problem))
    return from_dict(raw, path.name, path.stem, overrides, max_cases)


def resolve(name_or_path: str) -> Path:
    path = Path(name_or_path)
    try:
        if path.suffix == ".toml":
            if (problem := toml_file.not_a_file(path)) is not None:  # a folder, a FIFO, /dev/zero: say so
                raise PresetError(str(path), "", problem)
            return path
        candidate = presets_dir() / f"{name_or_path}.toml"
        if not candidate.is_file():
            raise PresetError(name_or_path or "''", "", f"no such preset (have: {', '.join(preset_names())})")
    except OSError as err:  # e.g. a name too long for the file system
        raise PresetError(name_or_path[:60], "", f"cannot be opened ({err.strerror})") from None
    return candidate


def from_dict(
    raw: dict, source: str, name: str = "", overrides: dict[str, Any] | None = None, max_cases: int | None = None
) -> PresetFile:
    sweep = raw.get("sweep", [])
    if not isinstance(sweep, list) or not all(isinstance(e, dict) for e in sweep):
        raise PresetError(source, "sweep", "expected [[sweep]] tables")
    if max_cases is not None:
        check_case_count(source, len(sweep), max_cases)
    raw = copy.deepcopy(raw)
    for key, value in (overrides or {}).items():
        set_dotted(raw, key, value, source)
    sweep = raw.pop("sweep", [])
    if not isinstance(sweep, list) or not all(isinstance(e, dict) for e in sweep):
        raise PresetError(source, "sweep", "expected [[sweep]] tables")
    panels = read_panels(raw.pop("panel", None), source)  # file-level: how the figure and app show it
    app = raw.pop("app", None)
    title = Path(source).stem
    base = parse(raw, source, default_title=title)
    _check_panel_axes(panels, base, source)
    cases = []
    for i, entry in enumerate(sweep):
        entry = dict(entry)
        label = entry.pop("label", f"case {i}")
        if not isinstance(label, str):
            raise PresetError(source, f"sweep[{i}].label", "expected a string")
        case_raw = copy.deepcopy(raw)
        for key, value in entry.items():
            set_dotted(case_raw, key, value, f"{source} sweep[{i}]")
        for key, value in (overrides or {}).items():  # --set wins over sweep entries
            set_dotted(case_raw, key, value, source)
        cases.append(parse(case_raw, f"{source} sweep[{i}]", label, default_title=title))
    cases = tuple(cases) or (base,)
    _check_budget(cases, source)
    opening = read_opening(app, source, [c.label for c in cases])
    return PresetFile(name or source, source, base, cases, panels, opening)


def check_case_count(source: str, n: int, max_cases: int) -> None:
    """PresetError naming ``source`` if it has ``n`` > ``max_cases`` cases (what a figure draws)."""
    if n > max_cases:
        problem = f"{n} cases; a figure draws at most {max_cases} (vbic-demo run writes every case's CSV)"
        raise PresetError(source, "sweep", problem)


def _check_panel_axes(panels: tuple[PanelSpec, ...], base: Preset, source: str) -> None:
    """A panel on z needs the robot's 3-D task."""
    for i, spec in enumerate(panels):
        if dict(spec.options).get("axis") == "z" and len(base.params.endpoint.x_desired_offset) < 3:
            raise PresetError(source, f"panel[{i}].axis", f"'z' needs a 3-D robot (robot '{base.robot}' is planar)")


def _check_budget(cases: tuple[Preset, ...], source: str) -> None:
    steps = sum(round(case.duration / case.dt) + 1 for case in cases)
    if steps > MAX_STEPS:
        longest = max(cases, key=lambda case: case.duration / case.dt)
        raise PresetError(
            source,
            "duration",
            f"{len(cases)} case(s) of up to {longest.duration:g} s at dt = "
            f"{longest.dt:g} s are {steps:.3g} steps, over the memory budget of {MAX_STEPS:.0e} "
            "steps: shorten the duration or raise dt",
        )


def set_dotted(raw: dict, key: str, value: Any, source: str) -> None:
    """raw["a"]["b"] = value for key "a.b" (tables created as needed)."""
    parts = key.split(".")
    if len(parts) > toml_file.MAX_DEPTH:
        raise PresetError(source, key[:60], f"more than {toml_file.MAX_DEPTH} dotted parts")
    table = raw
    for part in parts[:-1]:
        table = table.setdefault(part, {})
        if not isinstance(table, dict):
            raise PresetError(source, key, f"'{part}' is not a table")
    table[parts[-1]] = value


def parse(raw: dict, source: str, label: str = "", default_title: str = "") -> Preset:
    """One case from a raw preset table; ``source`` names it in errors, the title defaults to ``default_title``."""
    top = Table(raw, source)
    title = top.take_str("title", default_title or source)
    figure = top.take_str("figure", "")
    description = top.take_str("description", "")
    robot = top.take_str("robot")
    if robot not in robot_names():
        top.fail("robot", f"unknown robot '{robot}' (have: {', '.join(robot_names())})")
    top.dim = task_dim(robot)  # d: every task-space vector and matrix below has d entries per axis
    default_q0 = default_posture(robot)
    q0 = top.take_vector("q0", len(default_q0), list(default_q0))
    duration = top.take_float("duration", lo=0.0, hi=MAX_DURATION, lo_open=True)
    dt = top.take_float("dt", 0.001, lo=1e-5, hi=0.02)
    params = _control(top, source)
    params = _whole_arm(top, robot, params)
    obj = MOTIONS.read(top)
    if obj.motion == "oscillate" and obj.period < 2.0 * dt:  # sampled every dt, a faster one aliases
        top.fail("object.period", f"{obj.period:g} s is shorter than two control periods (2 dt = {2 * dt:g} s)")
    objects = read_objects(top, dt)
    if objects and params.law.kind != "vbic":
        top.fail("objects", f"several objects need law.kind = 'vbic' (eqs. 6-8 per object), not '{params.law.kind}'")
    apply_profile(top)  # [sensor] kind: a real sensor's rate, latency, noise where the preset gives none
    sensor = SENSORS.read(top)
    if params.law.kind != "vbic" and getattr(sensor, "measures", "object") == "relative":
        top.fail("law.kind", f"'{params.law.kind}' needs the object's X_o: a camera with measures = 'object'")
    tables = tuple((name, Section(name, cls).read(top)) for name, cls in SECTIONS.items())
    top.finish()
    if top.dim != 2:
        _refuse_planar_only(top, robot, params, sensor, dict(tables))
    label = label or title
    return Preset(title, figure, description, robot, q0, duration, dt, params, obj, sensor, label, tables, objects)


def _control(top: Table, source: str) -> ControlParams:
    d = top.dim
    ep = top.take_table("endpoint", required=True)
    endpoint = EndpointImpedance(
        ep.take_matrix("M"), ep.take_matrix("B"), ep.take_matrix("K"), ep.take_vector("Xd", d, [0.0] * d)
    )
    ep.finish()
    vt = top.take_table("virtual", required=True)
    ad = vt.take_table("adaptive")
    adaptive = None
    if ad is not None:
        adaptive = AdaptiveGains(ad.take_vector("zeta", d), ad.take_vector("omega_n", d), ad.take_vector("M_max", d))
        ad.finish()
    zero = [0.0] * d
    required = adaptive is None  # eqs. 21-23 replace M, B, K: then they may be omitted
    virtual = VirtualImpedance(
        vt.take_float("r", lo=0.0, hi=5.0, lo_open=True),
        *(vt.take_matrix(k) if required else vt.take_matrix(k, zero) for k in ("M", "B", "K")),
        phi_deg=vt.take_float("phi_deg", 0.0, lo=-360.0, hi=360.0),
        adaptive=adaptive,
        kinematics=vt.take_str("kinematics", "constant_a", choices=KINEMATICS),
        injection=vt.take_str("injection", "eq9", choices=INJECTIONS),
        combine=vt.take_str("combine", "sum", choices=COMBINES),
        axis=vt.take_vector("axis", 3, [0.0, 0.0, 1.0]),
    )
    vt.finish()
    nullspace = Section("nullspace", NullSpace).read(top)
    law = Section("law", Law).read(top)
    try:
        return ControlParams(endpoint, virtual, nullspace, law=law)
    except ParameterError as err:
        raise PresetError(source, err.key, err.problem) from None


# What the 3-D law does not do yet (eq. 8 "exact", eq. 10 literal, contact, link spheres; an imperfect
# sensor it does: ``vision`` works on the task's d axes): (key, the value that is fine, read from the
# case) — any other value is refused for d = 3, naming the key.
PLANAR_ONLY = (
    ("virtual.kinematics", "constant_a", lambda p, sensor, tables: p.virtual.kinematics),
    ("virtual.injection", "eq9", lambda p, sensor, tables: p.virtual.injection),
    ("contact.enabled", False, lambda p, sensor, tables: tables["contact"].enabled),
    ("whole_arm.enabled", False, lambda p, sensor, tables: p.whole_arm.enabled),
)


def _refuse_planar_only(top: Table, robot: str, params: ControlParams, sensor: Any, tables: dict) -> None:
    for key, fine, read in PLANAR_ONLY:
        if read(params, sensor, tables) != fine:
            top.fail(key, f"{read(params, sensor, tables)!r} is planar only for now (robot '{robot}' has a 3-D task)")


def _whole_arm(top: Table, robot: str, params: ControlParams) -> ControlParams:
    """``[whole_arm]`` (link spheres, ref. [15]); absent: off, at the robot's default points."""
    whole_arm = Section("whole_arm", WholeArm).read(top)
    if not whole_arm.points:
        whole_arm = dataclasses.replace(whole_arm, points=default_points(robot))
    try:
        check_robot(robot, whole_arm)
    except ParameterError as err:
        raise PresetError(top.source, err.key, err.problem) from None
    return dataclasses.replace(params, whole_arm=whole_arm)
