"""The arm's look, read from the URDF's ``<visual>`` elements (boxes, cylinders, meshes).

Pure parsing, no viser: each link's visuals with their origin in the link frame
and colour, so the scene draws exactly what the robot's URDF describes. A mesh's
``package://PKG/...`` file name is resolved here (``mesh_file``); loading it is
``meshes.py``'s.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

from ... import colours
from ...exceptions import RobotError
from ...scenario.urdf_checks import mesh_path

__all__ = ["Visual", "link_parents", "link_visuals", "mesh_file"]


@dataclass(frozen=True)
class Visual:
    """One visual: ``shape`` "box" (size = (x, y, z), m), "cylinder" (size = (radius, length)) or
    "mesh" (size = the URDF's scale (sx, sy, sz), ``mesh`` the resolved file).

    origin_xyz, origin_rpy: its pose in the link frame, m and rad (URDF roll-pitch-yaw);
    rgb: 0-255 (a mesh's own materials win over it).
    """

    shape: str
    size: tuple[float, ...]
    origin_xyz: tuple[float, float, float]
    rgb: tuple[int, int, int]
    origin_rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    mesh: Path | None = None


def _floats(text: str | None, default: str) -> tuple[float, ...]:
    return tuple(float(v) for v in (text or default).split())


def mesh_file(filename: str, urdf_path: Path, package_dirs: tuple[Path, ...] = ()) -> Path:
    """The file a URDF ``<mesh filename>`` names (``scenario/urdf_checks.mesh_path``: ``package://``,
    ``file://`` or relative, and only inside the robot's own folders)."""
    return mesh_path(filename, urdf_path, package_dirs)


def _materials(root: ET.Element) -> dict[str, tuple[int, int, int]]:
    out = {}
    for material in root.iter("material"):
        color = material.find("color")
        if material.get("name") and color is not None:
            r, g, b = _floats(color.get("rgba"), "0.5 0.5 0.5 1")[:3]
            out[material.get("name")] = (int(r * 255), int(g * 255), int(b * 255))
    return out


def _visual(visual: ET.Element, materials: dict, urdf_path: Path, package_dirs: tuple, link: str) -> Visual:
    origin = visual.find("origin")
    xyz = _floats(origin.get("xyz") if origin is not None else None, "0 0 0")
    rpy = _floats(origin.get("rpy") if origin is not None else None, "0 0 0")
    material = visual.find("material")
    rgb = materials.get(material.get("name"), colours.LINK_GREY) if material is not None else colours.LINK_GREY
    geometry = visual.find("geometry")
    shape = geometry[0] if geometry is not None and len(geometry) else None
    if shape is not None and shape.tag == "box":
        return Visual("box", _floats(shape.get("size"), "0.1 0.1 0.1"), xyz, rgb, rpy)
    if shape is not None and shape.tag == "cylinder":
        return Visual("cylinder", (float(shape.get("radius")), float(shape.get("length"))), xyz, rgb, rpy)
    if shape is not None and shape.tag == "mesh" and shape.get("filename"):
        scale = _floats(shape.get("scale"), "1 1 1")
        return Visual("mesh", scale, xyz, rgb, rpy, mesh_file(shape.get("filename"), urdf_path, package_dirs))
    raise RobotError(f"{urdf_path.name}: link '{link}': only box, cylinder and mesh visuals are drawn")


def link_visuals(urdf_path: Path, package_dirs: tuple[Path, ...] = ()) -> dict[str, list[Visual]]:
    """Visuals per link name, in URDF order (``package_dirs``: where ``package://`` meshes resolve)."""
    root = ET.parse(urdf_path).getroot()
    materials = _materials(root)
    return {
        link.get("name"): [
            _visual(v, materials, urdf_path, package_dirs, link.get("name")) for v in link.findall("visual")
        ]
        for link in root.findall("link")
    }


def link_parents(urdf_path: Path) -> dict[str, str]:
    """The URDF's tree: each child link's parent link (through its joint, whatever the joint's type)."""
    root = ET.parse(urdf_path).getroot()
    parents = {}
    for joint in root.findall("joint"):
        parent, child = joint.find("parent"), joint.find("child")
        if parent is not None and child is not None:
            parents[child.get("link")] = parent.get("link")
    return parents
