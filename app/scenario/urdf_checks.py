"""What a URDF may hold beyond being well formed: a size, physical inertias, meshes in its own folder.

Checked when the robot file is read (``robot_file.read``), before Pinocchio or a mesh loader sees
it, each problem one ``RobotError`` line naming the file:

- at most ``MAX_LINKS`` links and ``MAX_JOINTS`` joints (3000 links had run Pinocchio out of memory;
  the shipped arms have 5-13);
- each ``<inertial>`` physical: mass m ≥ 0 (finite), the inertia matrix I about the centre of mass
  symmetric positive definite when m > 0 (zero when m = 0: a frame-only link), and its principal
  moments I₁ ≤ I₂ ≤ I₃ obeying the triangle inequality I₁ + I₂ ≥ I₃ (every body's do: Iₖ = ∫ (r² − xₖ²) dm,
  so I₁ + I₂ − I₃ = 2 ∫ x₃² dm ≥ 0);
- every ``<mesh filename>`` resolving, after symbolic links, to a regular file of at most
  ``MAX_MESH_BYTES`` inside the robot's own folders (``mesh_roots``: the URDF's folder, and the
  ``package://`` roots of its robot file): ``/etc/passwd``, ``../../x`` or a link out are refused.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from ..exceptions import RobotError

__all__ = ["MAX_JOINTS", "MAX_LINKS", "MAX_MESH_BYTES", "check_urdf", "mesh_path", "mesh_roots"]

MAX_LINKS = 64
MAX_JOINTS = 64
MAX_MESH_BYTES = 32 * 2**20  # one mesh file (the Panda's largest COLLADA file is ~2 MB)
TOLERANCE = 1e-9  # relative, of the largest principal moment (the URDF's decimals)


def check_urdf(root: ET.Element, urdf: Path, package_dirs: tuple[Path, ...], fail) -> None:
    """Every check above on the parsed ``root`` of ``urdf``; ``fail(problem)`` makes the RobotError."""
    for kind, cap in (("link", MAX_LINKS), ("joint", MAX_JOINTS)):
        count = len(root.findall(kind))
        if count > cap:
            raise fail(f"{count} <{kind}> elements; a robot may have at most {cap}")
    for link in root.findall("link"):
        inertial = link.find("inertial")
        if inertial is not None:
            _check_inertial(inertial, link.get("name", ""), fail)
    for mesh in root.iter("mesh"):
        if mesh.get("filename"):
            try:
                mesh_path(mesh.get("filename"), urdf, package_dirs)
            except RobotError as err:
                raise fail(str(err).removeprefix(f"{urdf.name}: ")) from None


def _check_inertial(inertial: ET.Element, link: str, fail) -> None:
    mass_element = inertial.find("mass")
    mass = float(mass_element.get("value", "0")) if mass_element is not None else 0.0
    if not mass >= 0.0:
        raise fail(f"link '{link}': mass {mass:g} kg is negative")
    element = inertial.find("inertia")
    names = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    a = {k: float(element.get(k, "0")) for k in names} if element is not None else {}
    inertia = np.array(
        [
            [a.get("ixx", 0.0), a.get("ixy", 0.0), a.get("ixz", 0.0)],
            [a.get("ixy", 0.0), a.get("iyy", 0.0), a.get("iyz", 0.0)],
            [a.get("ixz", 0.0), a.get("iyz", 0.0), a.get("izz", 0.0)],
        ]
    )
    moments = np.linalg.eigvalsh(inertia)  # I1 <= I2 <= I3
    scale = max(float(np.max(np.abs(moments))), 1e-300)
    shown = ", ".join(f"{m:.3g}" for m in moments)
    if mass == 0.0:
        if np.any(np.abs(moments) > 0.0):
            raise fail(f"link '{link}': mass 0 with a non-zero inertia (principal moments {shown} kg m^2)")
        return
    if moments[0] <= TOLERANCE * scale:
        raise fail(f"link '{link}': inertia not positive definite (principal moments {shown} kg m^2)")
    if moments[0] + moments[1] < moments[2] * (1.0 - TOLERANCE):
        raise fail(f"link '{link}': principal moments {shown} kg m^2 break the triangle inequality I1 + I2 >= I3")


def mesh_roots(urdf: Path, package_dirs: tuple[Path, ...] = ()) -> tuple[Path, ...]:
    """The folders a robot's meshes may come from: its ``package://`` roots and the URDF's folder."""
    return tuple(Path(p).resolve() for p in (*package_dirs, urdf.resolve().parent))


def mesh_path(filename: str, urdf: Path, package_dirs: tuple[Path, ...] = ()) -> Path:
    """The file a URDF ``<mesh filename>`` names: ``package://PKG/rest`` (``PKG/`` inside one of
    ``package_dirs``, the robot file's ``[urdf] share``, or beside one of the URDF's folders),
    ``file://``, or relative to the URDF; RobotError unless it is a regular file inside ``mesh_roots``."""
    roots = mesh_roots(urdf, package_dirs)
    if filename.startswith("package://"):
        package, _, rest = filename[len("package://") :].partition("/")
        candidates = [Path(root) / package / rest for root in (*package_dirs, *urdf.resolve().parents)]
    else:
        path = Path(filename[len("file://") :] if filename.startswith("file://") else filename)
        candidates = [path if path.is_absolute() else urdf.parent / path]
    shown = filename[:80]
    for candidate in candidates:
        try:
            real = candidate.resolve()
            inside = any(real.is_relative_to(root) for root in roots)
            if inside and real.is_file():
                if real.stat().st_size > MAX_MESH_BYTES:
                    raise RobotError(f"{urdf.name}: mesh {shown} is over {MAX_MESH_BYTES >> 20} MB")
                return real
            if real.exists() and not inside:
                raise RobotError(f"{urdf.name}: mesh {shown} is outside the robot's folder {roots[-1]}")
        except OSError:  # a name too long, a loop of links
            continue
    package = filename[len("package://") :].partition("/")[0] if filename.startswith("package://") else ""
    hint = f" (is the package '{package}' installed?)" if package else ""
    raise RobotError(f"{urdf.name}: mesh {shown} not found{hint}")
