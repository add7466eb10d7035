"""The one boundary for what a client sends: every websocket message is checked here before viser
(and so any session) sees it.

A message passes only if it is a type this app accepts from a browser, every field has the type
viser's message declares (tuples of the right length, every number finite), and its target
accepts the value: a slider's value is a number inside the slider's [min, max], a checkbox's a
bool, a dropdown's one of its options, a button's ``True``, a disabled control takes nothing, a
drag's position lies inside its gizmo's translation limits, a click's ray has a direction. A
message that fails is dropped whole, with a ``Refusal`` naming the control for the user.

Pure functions over the decoded message; the ``Targets`` passed in find the controls (wire.py
supplies them from the live server).
"""

from __future__ import annotations

import dataclasses
import functools
import math
import types
from typing import Any, Literal, NamedTuple, Protocol, Union, get_args, get_origin, get_type_hints

import msgspec
import viser

from ..viser_ext.messages import vm

__all__ = [
    "ACCEPTED",
    "MAX_COORDINATE",
    "MAX_FRAME_BYTES",
    "MAX_TEXT",
    "Refusal",
    "Targets",
    "check_frame",
    "conformance",
    "control_problem",
    "is_number",
]

MAX_FRAME_BYTES = 64 * 1024  # a browser's control, camera or drag message is < 1 KiB
MAX_COORDINATE = 1e6  # m: no camera, ray or pose coordinate of a sane client is beyond this
MAX_TEXT = 1000  # characters in a text value
ACCEPTED = (
    vm.ViewerCameraMessage,
    vm.ScenePointerMessage,
    vm.TransformControlsUpdateMessage,
    vm.TransformControlsDragStartMessage,
    vm.TransformControlsDragEndMessage,
    vm.GuiUpdateMessage,
    vm.GuiButtonHoldMessage,
    vm.SceneNodeClickMessage,
    vm.GetRenderResponseMessage,  # (a page's answer to a new scene's wait: viser drops one it did not ask for)
)
_BY_NAME = {cls.__name__: cls for cls in ACCEPTED}


class Refusal(NamedTuple):
    """Why a message was dropped: ``control`` as the user knows it, ``problem`` in one line.

    ``tell`` is False for what a correct page may also send (an update to a control just removed).
    """

    control: str
    problem: str
    tell: bool = True

    def __str__(self) -> str:
        return f"{self.control}: {self.problem}"


class Targets(Protocol):
    """Where the controls a message names are found (the sending tab's and the shared ones)."""

    def control(self, uuid: str) -> Any | None: ...

    def gizmo(self, name: str) -> Any | None: ...


def check_frame(raw: object, targets: Targets) -> Refusal | None:
    """None if the websocket frame may go on to viser, else why not."""
    if not isinstance(raw, bytes):
        return Refusal("message", "text frames are not part of viser's protocol")
    if len(raw) > MAX_FRAME_BYTES:
        return Refusal("message", f"{len(raw)} bytes is larger than any control sends ({MAX_FRAME_BYTES})")
    try:
        mapping = msgspec.msgpack.decode(raw)
    except msgspec.DecodeError:
        return Refusal("message", "not valid msgpack")
    if not isinstance(mapping, dict) or not isinstance(mapping.get("type"), str):
        return Refusal("message", "no message type")
    cls = _BY_NAME.get(mapping["type"])
    if cls is None:
        return Refusal("message", f"{mapping['type'][:60]!r} is not accepted by this app")
    fields = {k: v for k, v in mapping.items() if k != "type"}
    problem = _fields_problem(cls, fields)
    if problem is not None:
        return Refusal(_name_of(cls, fields, targets), problem)
    check = _SEMANTIC.get(cls)
    return check(fields, targets) if check else None


def _name_of(cls: type, fields: dict, targets: Targets) -> str:
    """The control a malformed message was aimed at, for the notification."""
    if cls is vm.GuiUpdateMessage and isinstance(fields.get("uuid"), str):
        handle = targets.control(fields["uuid"])
        if handle is not None:
            return handle.label
    if cls is vm.TransformControlsUpdateMessage:  # (a name the tab has, never one the client made up)
        name = fields.get("name")
        return f"drag of {name}" if isinstance(name, str) and targets.gizmo(name) is not None else "drag"
    if cls in (vm.ScenePointerMessage, vm.SceneNodeClickMessage):
        return "click"
    return cls.__name__


# ----- structure: fields as the message dataclass declares them -----
@functools.cache
def _schema(cls: type) -> tuple[dict[str, Any], frozenset[str]]:
    """Field annotations, and the names a message must carry (init fields without a default)."""
    hints = get_type_hints(cls)
    required = frozenset(
        f.name
        for f in dataclasses.fields(cls)
        if f.init and f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
    )
    names = {f.name for f in dataclasses.fields(cls)}
    return {k: v for k, v in hints.items() if k in names}, required


def _fields_problem(cls: type, fields: dict) -> str | None:
    hints, required = _schema(cls)
    missing = required - fields.keys()
    if missing:
        return f"field {sorted(missing)[0]!r} missing"
    for name, value in fields.items():
        if name not in hints:
            return f"unknown field {str(name)[:40]!r}"
        problem = conformance(value, hints[name])
        if problem is not None:
            return f"{name}: {problem}"
    return None


def is_number(value: object) -> bool:
    """A finite real number as JSON/msgpack carries it (bool is not a number here)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def conformance(value: object, annotation: Any) -> str | None:
    """None if ``value`` (decoded msgpack) fits ``annotation``; else the problem. Floats must be finite."""
    if annotation is Any or annotation is object:
        return _finite_tree(value)
    if annotation is float:
        if isinstance(value, float) and not math.isfinite(value):
            return f"{value} is not a finite number"
        return None if is_number(value) else f"expected a number, got {_show(value)}"
    if annotation is int:
        return (
            None
            if isinstance(value, int) and not isinstance(value, bool)
            else f"expected an integer, got {_show(value)}"
        )
    if annotation is bool:
        return None if isinstance(value, bool) else f"expected true/false, got {_show(value)}"
    if annotation is str:
        return (
            None if isinstance(value, str) and len(value) <= MAX_TEXT else f"expected a short text, got {_show(value)}"
        )
    if annotation is bytes:
        return None if isinstance(value, bytes) else f"expected bytes, got {_show(value)}"
    if annotation is type(None):
        return None if value is None else f"expected nothing, got {_show(value)}"
    origin, args = get_origin(annotation), get_args(annotation)
    if origin is Literal:
        return None if value in args else f"expected one of {list(args)}, got {_show(value)}"
    if origin in (Union, types.UnionType):
        problems = [conformance(value, arg) for arg in args]
        return None if any(p is None for p in problems) else next(p for p in problems if p)
    if origin is tuple:
        if not isinstance(value, (list, tuple)):
            return f"expected a list, got {_show(value)}"
        items = args[:1] * len(value) if len(args) == 2 and args[1] is Ellipsis else args
        if len(items) != len(value):
            return f"expected {len(items)} values, got {len(value)}"
        return next((p for v, a in zip(value, items) if (p := conformance(v, a))), None)
    if origin is dict:
        return None if isinstance(value, dict) else f"expected a mapping, got {_show(value)}"
    return _finite_tree(value)  # any other annotation: at least nothing non-finite


def _finite_tree(value: object, depth: int = 0) -> str | None:
    if depth > 8:
        return "nested too deeply"
    if isinstance(value, float) and not math.isfinite(value):
        return f"{value} is not a finite number"
    if isinstance(value, (list, tuple)):
        return next((p for v in value if (p := _finite_tree(v, depth + 1))), None)
    if isinstance(value, dict):
        return next((p for v in value.values() if (p := _finite_tree(v, depth + 1))), None)
    return None


def _show(value: object) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


# ----- meaning: the value against its control -----
def control_problem(handle: Any, value: object) -> str | None:
    """None if ``value`` is one the control itself could produce (type, finite, range, options)."""
    if handle.disabled:
        return "the control is disabled"
    if isinstance(handle, viser.GuiButtonHandle):
        return None if value is True else f"a button sends true, got {_show(value)}"
    if isinstance(handle, viser.GuiCheckboxHandle):
        return None if isinstance(value, bool) else f"expected true/false, got {_show(value)}"
    if isinstance(handle, (viser.GuiDropdownHandle, viser.GuiButtonGroupHandle)):
        return (
            None if isinstance(value, str) and value in handle.options else f"{_show(value)} is not one of the choices"
        )
    if isinstance(handle, viser.GuiTextHandle):
        return (
            None if isinstance(value, str) and len(value) <= MAX_TEXT else f"expected a short text, got {_show(value)}"
        )
    if isinstance(handle, (viser.GuiSliderHandle, viser.GuiNumberHandle)):
        return _number_problem(value, handle.min, handle.max, integral=isinstance(handle.value, int))
    if isinstance(handle, (viser.GuiMultiSliderHandle, viser.GuiVector2Handle, viser.GuiVector3Handle)):
        current = handle.value
        if not isinstance(value, (list, tuple)) or len(value) != len(current):
            return f"expected {len(current)} numbers, got {_show(value)}"
        lo, hi = handle.min, handle.max
        for i, v in enumerate(value):
            low = lo[i] if isinstance(lo, tuple) else lo
            high = hi[i] if isinstance(hi, tuple) else hi
            if problem := _number_problem(v, low, high, integral=False):
                return problem
        return None
    return "this control takes no input from the page"  # uploads, colours: none in this app


def _number_problem(value: object, lo: float | None, hi: float | None, integral: bool) -> str | None:
    if isinstance(value, float) and not math.isfinite(value):
        return f"{value} is not a finite number"
    if not is_number(value):
        return f"expected a number, got {_show(value)}"
    if integral and value != int(value):
        return f"expected a whole number, got {_show(value)}"
    slack = 1e-9 * max(1.0, abs(lo or 0.0), abs(hi or 0.0))
    if (lo is not None and value < lo - slack) or (hi is not None and value > hi + slack):
        return f"{value:g} is outside the range [{lo:g}, {hi:g}]"
    return None


def _gui_update(fields: dict, targets: Targets) -> Refusal | None:
    handle = targets.control(fields["uuid"])
    if handle is None:
        return Refusal("control", "no such control (removed?)", tell=False)
    updates = fields["updates"]
    if set(updates) != {"value"}:
        return Refusal(handle.label, "only the value of a control may be changed")
    problem = control_problem(handle, updates["value"])
    return Refusal(handle.label, problem) if problem else None


def _pose(fields: dict, targets: Targets) -> Refusal | None:
    gizmo = targets.gizmo(fields["name"])
    if gizmo is None:
        return Refusal("drag", "no such handle (removed?)", tell=False)
    label = f"drag of {fields['name']}"
    norm = math.sqrt(sum(c * c for c in fields["wxyz"]))
    if abs(norm - 1.0) > 1e-3:
        return Refusal(label, f"orientation is not a unit quaternion (|q| = {norm:.3g})")
    for axis, value, (lo, hi) in zip("xyz", fields["position"], gizmo.translation_limits):
        if not lo <= value <= hi:
            return Refusal(label, f"{axis} = {value:g} m is outside [{lo:g}, {hi:g}] m")
    return None


def _ray_problem(origin, direction) -> str | None:
    if any(abs(c) > MAX_COORDINATE for c in origin):
        return f"ray origin beyond {MAX_COORDINATE:g} m"
    length = math.sqrt(sum(c * c for c in direction))
    if not 1e-6 < length < MAX_COORDINATE:
        return "ray has no usable direction"
    return None


def _pointer(fields: dict, targets: Targets) -> Refusal | None:
    origin, direction = fields["ray_origin"], fields["ray_direction"]
    if origin is None or direction is None:
        return None if fields["event_type"] == "rect-select" else Refusal("click", "a click needs a ray")
    problem = _ray_problem(origin, direction)
    return Refusal("click", problem) if problem else None


def _node_click(fields: dict, targets: Targets) -> Refusal | None:
    problem = _ray_problem(fields["ray_origin"], fields["ray_direction"])
    return Refusal("click", problem) if problem else None


def _camera(fields: dict, targets: Targets) -> Refusal | None:
    """Lenient (a hidden canvas reports 0 pixels; viser counts a tab as connected on its first camera)."""
    if any(abs(c) > MAX_COORDINATE for c in (*fields["position"], *fields["look_at"])):
        return Refusal("camera", f"position beyond {MAX_COORDINATE:g} m")
    if fields["image_width"] < 0 or fields["image_height"] < 0:
        return Refusal("camera", "negative image size")
    return None


_SEMANTIC = {
    vm.GuiUpdateMessage: _gui_update,
    vm.TransformControlsUpdateMessage: _pose,
    vm.ScenePointerMessage: _pointer,
    vm.SceneNodeClickMessage: _node_click,
    vm.ViewerCameraMessage: _camera,
}
