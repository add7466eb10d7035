"""A robot's two files, ``robots/<name>.urdf`` and ``robots/<name>.toml``, validated like presets.

The URDF may instead come from an installed package (``[urdf] package``, ``path``: e.g. the Franka
Panda of ``example-robot-data``); a package that is not installed is one line saying what to install.

Read without Pinocchio: the URDF is parsed as XML for what the TOML must agree with (its moving
joints, hence the length of ``q0``, and its frame names, hence ``tip_frame``). Every problem is
one ``RobotError`` line naming the file and the key, e.g.
``robots/planar4.toml: tip_frame: missing (required)``.
"""

from __future__ import annotations

import importlib.metadata
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..exceptions import PresetError, RobotError
from . import toml_file
from .schema import Table
from .urdf_checks import check_urdf

JOINT_TYPES = ("revolute", "prismatic", "fixed")  # what the simulation integrates: one coordinate a joint
TASK_DIMS = (2, 3)  # the end-point task: planar (x, y) or in space (x, y, z)
# What to install for a robot whose URDF ships in a package (the extra of pyproject.toml).
EXTRAS = {"example-robot-data": "panda"}


@dataclass(frozen=True)
class RobotFile:
    """What the two files say.

    description: one line for people
    tip_frame:   the URDF frame (link or joint) whose origin is the end-point X
    q0:          θ(0), the paper's initial posture, rad, one entry per moving joint (read-only)
    urdf:        path of the URDF, for Pinocchio
    joints:      the moving joints, base to tip (file order), without ``locked``; links: each one's child link
    task_dim:    d, the end-point task's dimension: 2 (planar, x-y) or 3 (in space)
    locked:      moving joints of the URDF held at 0 (a reduced model, e.g. the Panda's fingers)
    package_dirs: where the URDF's ``package://NAME/...`` paths resolve (``NAME/`` inside one of them)
    """

    name: str
    description: str
    tip_frame: str
    q0: np.ndarray
    urdf: Path
    joints: tuple[str, ...] = ()
    links: tuple[str, ...] = ()
    task_dim: int = 2
    locked: tuple[str, ...] = ()
    package_dirs: tuple[Path, ...] = ()


def read(folder: Path, name: str) -> RobotFile:
    """Validate ``folder/<name>.toml`` and its URDF; RobotError naming file and key."""
    path = folder / f"{name}.toml"
    source = f"{folder.name}/{path.name}"
    try:
        top = Table(toml_file.read(path, lambda problem: PresetError(source, "", problem)), source)
        urdf, package_dirs, urdf_source = _urdf_location(top, folder, name)
        joints, frames, links = _urdf_outline(urdf, urdf_source, package_dirs)
        description = top.take_str("description", name)
        task_dim = top.take_float("task_dim", 2.0)
        if task_dim not in TASK_DIMS:
            top.fail("task_dim", f"{task_dim:g} is not one of {', '.join(map(str, TASK_DIMS))}")
        task_dim = int(task_dim)
        tip_frame = top.take_str("tip_frame")
        if tip_frame not in frames:
            top.fail("tip_frame", f"no frame '{tip_frame}' in {urdf.name} (have: {', '.join(frames)})")
        locked = top.take_names("locked_joints", ())
        for joint in locked:
            if joint not in joints:
                top.fail("locked_joints", f"'{joint}' is not a moving joint of {urdf.name} (have: {', '.join(joints)})")
        kept = [i for i, joint in enumerate(joints) if joint not in locked]
        q0 = top.take_vector("q0", len(kept))
        top.finish()
    except PresetError as err:
        raise RobotError(str(err)) from None
    q0.setflags(write=False)
    return RobotFile(
        name,
        description,
        tip_frame,
        q0,
        urdf,
        tuple(joints[i] for i in kept),
        tuple(links[i] for i in kept),
        task_dim,
        locked,
        package_dirs,
    )


def _urdf_location(top: Table, folder: Path, name: str) -> tuple[Path, tuple[Path, ...], str]:
    """(the URDF's path, the ``package://`` roots, how errors name it): ``folder/<name>.urdf``, or
    ``[urdf] package = "...", path = "..." (inside the package's files), share = "..." (the roots)``."""
    table = top.take_table("urdf")
    if table is None:
        return folder / f"{name}.urdf", (), f"{folder.name}/{name}.urdf"
    package, inner, share = table.take_str("package"), table.take_str("path"), table.take_str("share", "")
    table.finish()
    try:
        dist = importlib.metadata.distribution(package)
    except importlib.metadata.PackageNotFoundError:
        extra = EXTRAS.get(package)
        hint = f"pip install 'vbic-demo[{extra}]'" if extra else f"pip install {package}"
        raise RobotError(f"robot '{name}' needs the {package} package: {hint}") from None
    urdf = Path(str(dist.locate_file(inner)))
    if not urdf.is_file():
        table.fail("path", f"no file '{inner}' in the installed {package} {dist.version}")
    roots = (Path(str(dist.locate_file(share))),) if share else ()
    return urdf, roots, f"{package}:{urdf.name}"


def _urdf_outline(
    path: Path, source: str, package_dirs: tuple[Path, ...] = ()
) -> tuple[list[str], list[str], list[str]]:
    """(moving joint names, frame names: links then joints, each moving joint's child link) of a URDF;
    RobotError if unusable.

    Checks what urdfdom (Pinocchio's parser) would refuse, or complain about on stderr: names,
    one tree, limits on moving joints, numbers where numbers go; and ``urdf_checks``: a size,
    physical inertias, meshes inside the robot's folders.
    """

    def fail(problem: str) -> RobotError:
        return RobotError(f"{source}: {problem}")

    data = toml_file.read_capped(path, fail)
    try:
        root = ET.fromstring(data)
    except ET.ParseError as err:
        raise fail(f"not valid XML ({err})") from None
    if root.tag != "robot" or not root.get("name"):
        raise fail("expected a <robot name=...> element")
    _check_numbers(root, fail)
    check_urdf(root, path, package_dirs, fail)
    links = _unique_names(root.findall("link"), "link", fail)
    joints = root.findall("joint")
    joint_names = _unique_names(joints, "joint", fail)
    children = []
    for joint, name in zip(joints, joint_names):
        kind = joint.get("type", "")
        if kind not in JOINT_TYPES:
            raise fail(f"joint '{name}': type '{kind}' is not one of {', '.join(JOINT_TYPES)}")
        if kind != "fixed" and joint.find("limit") is None:
            raise fail(f"joint '{name}': a {kind} joint needs <limit effort=... velocity=...>")
        for end in ("parent", "child"):
            element = joint.find(end)
            if element is None or element.get("link") not in links:
                raise fail(f"joint '{name}': <{end} link=...> must name one of its links")
        children.append(joint.find("child").get("link"))
    roots = [link for link in links if link not in children]
    if len(roots) != 1 or len(set(children)) != len(children):
        raise fail(f"links must form one tree (roots: {', '.join(roots) or 'none'})")
    moving = [i for i, joint in enumerate(joints) if joint.get("type") != "fixed"]
    if not moving:
        raise fail("no moving joint")
    return [joint_names[i] for i in moving], links + joint_names, [children[i] for i in moving]


# Attributes urdfdom reads as numbers: (element, attribute) → how many.
_NUMBERS = {
    "xyz": 3,
    "rpy": 3,
    "size": 3,
    "rgba": 4,
    "value": 1,
    "radius": 1,
    "length": 1,
    "lower": 1,
    "upper": 1,
    "effort": 1,
    "velocity": 1,
    "damping": 1,
    "friction": 1,
    **{f"i{a}": 1 for a in ("xx", "xy", "xz", "yy", "yz", "zz")},
}
_NUMBER_ELEMENTS = ("origin", "axis", "box", "color", "mass", "cylinder", "sphere", "limit", "dynamics", "inertia")


def _check_numbers(root: ET.Element, fail) -> None:
    for element in root.iter():
        if element.tag not in _NUMBER_ELEMENTS:
            continue
        for attribute, text in element.attrib.items():
            count = _NUMBERS.get(attribute)
            if count is None:
                continue
            try:
                numbers = [float(part) for part in text.split()]
            except ValueError:
                numbers = []
            if len(numbers) != count or not all(math.isfinite(n) for n in numbers):
                raise fail(f'<{element.tag} {attribute}="{text[:30]}">: expected {count} finite number(s)')


def _unique_names(elements: list[ET.Element], kind: str, fail) -> list[str]:
    names = [element.get("name", "") for element in elements]
    for name in names:
        if not name or names.count(name) > 1:
            raise fail(f"every <{kind}> needs a name of its own (got '{name}')")
    return names
