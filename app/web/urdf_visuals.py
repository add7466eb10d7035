"""The arm's look, read from the URDF's ``<visual>`` elements (boxes and cylinders).

Pure parsing, no viser: each link's visuals with their origin in the link frame
and colour, so the scene draws exactly what ``robots/<name>.urdf`` describes.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

from ..exceptions import RobotError


@dataclass(frozen=True)
class Visual:
    """One primitive: ``shape`` "box" (size = (x, y, z), m) or "cylinder" (size = (radius, length)).

    origin_xyz: position in the link frame, m; rgb: 0-255.
    """

    shape: str
    size: tuple[float, ...]
    origin_xyz: tuple[float, float, float]
    rgb: tuple[int, int, int]


def _floats(text: str | None, default: str) -> tuple[float, ...]:
    return tuple(float(v) for v in (text or default).split())


def link_visuals(urdf_path: Path) -> dict[str, list[Visual]]:
    """Visual primitives per link name, in URDF order."""
    root = ET.parse(urdf_path).getroot()
    materials = {}
    for material in root.iter("material"):
        color = material.find("color")
        if material.get("name") and color is not None:
            r, g, b = _floats(color.get("rgba"), "0.5 0.5 0.5 1")[:3]
            materials[material.get("name")] = (int(r * 255), int(g * 255), int(b * 255))
    visuals: dict[str, list[Visual]] = {}
    for link in root.findall("link"):
        entries = []
        for visual in link.findall("visual"):
            origin = visual.find("origin")
            xyz = _floats(origin.get("xyz") if origin is not None else None, "0 0 0")
            material = visual.find("material")
            rgb = materials.get(material.get("name"), (150, 150, 150)) if material is not None else (150, 150, 150)
            geometry = visual.find("geometry")
            box = geometry.find("box") if geometry is not None else None
            cylinder = geometry.find("cylinder") if geometry is not None else None
            if box is not None:
                entries.append(Visual("box", _floats(box.get("size"), "0.1 0.1 0.1"), xyz, rgb))
            elif cylinder is not None:
                entries.append(
                    Visual("cylinder", (float(cylinder.get("radius")), float(cylinder.get("length"))), xyz, rgb)
                )
            else:
                raise RobotError(
                    f"{urdf_path.name}: link '{link.get('name')}': only box and cylinder visuals are drawn"
                )
        visuals[link.get("name")] = entries
    return visuals
