"""A robot's two files, ``robots/<name>.urdf`` and ``robots/<name>.toml``, validated like presets.

Read without Pinocchio: the URDF is parsed as XML for what the TOML must agree with (its moving
joints, hence the length of ``q0``, and its frame names, hence ``tip_frame``). Every problem is
one ``RobotError`` line naming the file and the key, e.g.
``robots/planar4.toml: tip_frame: missing (required)``.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..exceptions import PresetError, RobotError
from . import toml_file
from .schema import Table

JOINT_TYPES = ("revolute", "prismatic", "fixed")  # what the simulation integrates: one coordinate a joint


@dataclass(frozen=True)
class RobotFile:
    """What the two files say.

    description: one line for people
    tip_frame:   the URDF frame (link or joint) whose origin is the end-point X
    q0:          θ(0), the paper's initial posture, rad, one entry per moving joint (read-only)
    urdf:        path of the URDF, for Pinocchio
    """

    name: str
    description: str
    tip_frame: str
    q0: np.ndarray
    urdf: Path


def read(folder: Path, name: str) -> RobotFile:
    """Validate ``folder/<name>.urdf`` and ``folder/<name>.toml``; RobotError naming file and key."""
    urdf = folder / f"{name}.urdf"
    joints, frames = _urdf_outline(urdf, f"{folder.name}/{urdf.name}")
    path = folder / f"{name}.toml"
    source = f"{folder.name}/{path.name}"
    try:
        top = Table(toml_file.read(path, lambda problem: PresetError(source, "", problem)), source)
        description = top.take_str("description", name)
        tip_frame = top.take_str("tip_frame")
        if tip_frame not in frames:
            top.fail("tip_frame", f"no frame '{tip_frame}' in {urdf.name} (have: {', '.join(frames)})")
        q0 = top.take_vector("q0", len(joints))
        top.finish()
    except PresetError as err:
        raise RobotError(str(err)) from None
    q0.setflags(write=False)
    return RobotFile(name, description, tip_frame, q0, urdf)


def _urdf_outline(path: Path, source: str) -> tuple[list[str], list[str]]:
    """(moving joint names, frame names: links then joints) of a URDF; RobotError if unusable."""
    data = toml_file.read_capped(path, lambda problem: RobotError(f"{source}: {problem}"))
    try:
        root = ET.fromstring(data)
    except ET.ParseError as err:
        raise RobotError(f"{source}: not valid XML ({err})") from None
    if root.tag != "robot":
        raise RobotError(f"{source}: expected a <robot> element, got <{root.tag}>")
    links = [link.get("name", "") for link in root.iter("link")]
    joints = []
    for joint in root.iter("joint"):
        name, kind = joint.get("name", ""), joint.get("type", "")
        if kind not in JOINT_TYPES:
            raise RobotError(f"{source}: joint '{name}': type '{kind}' is not one of {', '.join(JOINT_TYPES)}")
        for end in ("parent", "child"):
            element = joint.find(end)
            if element is None or element.get("link") not in links:
                raise RobotError(f"{source}: joint '{name}': <{end} link=...> must name one of its links")
        joints.append((name, kind))
    moving = [name for name, kind in joints if kind != "fixed"]
    if not moving:
        raise RobotError(f"{source}: no moving joint")
    return moving, links + [name for name, _ in joints]
