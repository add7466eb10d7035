"""A URDF's mesh visuals as small triangle arrays, loaded once per process and shared by every tab.

``link_meshes(urdf_path)`` reads each link's mesh files (COLLADA or STL, with trimesh;
COLLADA through pycollada), places them by their ``<visual><origin>`` and scale in
the link frame, joins the parts of one colour, welds duplicate vertices and
decimates each colour to at most ``FACES_PER_PART`` triangles (quadric error,
fast-simplification). The result is cached: a class of thirty tabs loads the
Panda's 11 MB of COLLADA once, and each tab's scene only sends the arrays.
"""

from __future__ import annotations

import threading
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...exceptions import RobotError
from .urdf_visuals import Visual, link_visuals

__all__ = [
    "FACES_PER_PART",
    "MeshPart",
    "decimate",
    "link_meshes",
    "link_parts",
    "loaded",
    "preload",
    "rpy_matrix",
    "weld",
]

FACES_PER_PART = 2000  # triangles per (link, colour) after decimation: ~40k for the whole Panda


@dataclass(frozen=True)
class MeshPart:
    """One colour of one link: ``vertices`` (N, 3) float32 in the link frame, m; ``faces`` (M, 3) uint32; rgb 0-255."""

    vertices: np.ndarray
    faces: np.ndarray
    rgb: tuple[int, int, int]


def rpy_matrix(rpy) -> np.ndarray:
    """URDF roll-pitch-yaw → rotation matrix, R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def _colour_of(geometry, fallback: tuple[int, int, int]) -> tuple[int, int, int]:
    """The part's base colour (a COLLADA material's diffuse colour), else the URDF's."""
    visual = geometry.visual
    material = getattr(visual, "material", None)
    factor = getattr(material, "baseColorFactor", None)
    if factor is not None:
        return tuple(int(c) for c in np.asarray(factor)[:3])
    colours = getattr(visual, "face_colors", None)
    if getattr(visual, "kind", None) in ("face", "vertex") and colours is not None and len(colours):
        return tuple(int(c) for c in np.median(colours[:, :3], axis=0))
    return fallback


def _read(visual: Visual) -> dict[tuple[int, int, int], list[tuple[np.ndarray, np.ndarray]]]:
    """The file's triangles by colour, in the link frame (origin and scale applied)."""
    import trimesh  # (viser's dependency; COLLADA needs pycollada)

    try:
        scene = trimesh.load(str(visual.mesh), force="scene")
    except Exception as err:  # trimesh raises many kinds for a file it cannot read
        raise RobotError(f"mesh {visual.mesh.name}: cannot be read ({type(err).__name__}: {err})") from None
    place = np.eye(4)
    place[:3, :3] = rpy_matrix(visual.origin_rpy) * np.asarray(visual.size, float)  # scale, then rotate
    place[:3, 3] = visual.origin_xyz
    parts: dict[tuple[int, int, int], list] = {}
    for node in scene.graph.nodes_geometry:
        transform, name = scene.graph[node]
        geometry = scene.geometry[name]
        if not hasattr(geometry, "faces") or len(geometry.faces) == 0:
            continue
        full = place @ transform
        vertices = np.asarray(geometry.vertices, float) @ full[:3, :3].T + full[:3, 3]
        parts.setdefault(_colour_of(geometry, visual.rgb), []).append((vertices, np.asarray(geometry.faces)))
    return parts


def weld(vertices: np.ndarray, faces: np.ndarray, tol: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
    """One vertex per position (within ``tol`` m): COLLADA repeats a vertex for each face corner."""
    keys = np.round(vertices / tol).astype(np.int64)
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    faces = inverse.reshape(-1)[faces]
    keep = (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])
    return vertices[first], faces[keep]


def decimate(vertices: np.ndarray, faces: np.ndarray, budget: int) -> tuple[np.ndarray, np.ndarray]:
    """At most about ``budget`` triangles (quadric decimation); a smaller mesh unchanged."""
    if len(faces) <= budget:
        return vertices, faces
    import fast_simplification

    v, f = fast_simplification.simplify(
        vertices.astype(np.float32), faces.astype(np.int32), target_reduction=1.0 - budget / len(faces)
    )
    return np.asarray(v, float), np.asarray(f)


def link_parts(visuals: list[Visual], budget: int) -> tuple[MeshPart, ...]:
    by_colour: dict[tuple[int, int, int], list] = {}
    for visual in visuals:
        if visual.shape == "mesh":
            for rgb, pieces in _read(visual).items():
                by_colour.setdefault(rgb, []).extend(pieces)
    parts = []
    for rgb, pieces in by_colour.items():
        offsets = np.cumsum([0] + [len(v) for v, _ in pieces[:-1]])
        vertices = np.vstack([v for v, _ in pieces])
        faces = np.vstack([f + o for (_, f), o in zip(pieces, offsets)])
        vertices, faces = decimate(*weld(vertices, faces), budget)
        parts.append(MeshPart(vertices.astype(np.float32), faces.astype(np.uint32), rgb))
    return tuple(parts)


_CACHE: dict[tuple, dict[str, tuple[MeshPart, ...]]] = {}
_LOCK = threading.Lock()  # tabs connect on several threads: the first loads, the others wait for it


def preload(robots: Iterable[tuple[Path, tuple[Path, ...]]]) -> None:
    """Start loading robots' meshes (``(urdf_path, package_dirs)`` each, in this order) in one
    background thread: the server's opening robot first, then every other robot its presets name.
    A tab then finds them loaded, or waits on the same load; a pick of the Panda later does not load
    its meshes on the thread that ticks every tab (1-3 s with each tab's frames stopped). Mesh-free
    URDFs are skipped."""
    todo = []
    for urdf_path, package_dirs in robots:
        visuals = link_visuals(Path(urdf_path), tuple(package_dirs))
        if any(v.shape == "mesh" for entries in visuals.values() for v in entries):
            todo.append((urdf_path, tuple(package_dirs)))
    if todo:
        threading.Thread(target=_preload, args=(todo,), daemon=True, name="mesh-preload").start()


def _preload(robots: list[tuple[Path, tuple[Path, ...]]]) -> None:
    for urdf_path, package_dirs in robots:
        try:
            link_meshes(urdf_path, package_dirs)
        except Exception:  # noqa: BLE001 (nothing cached: the first tab that draws the arm loads again, and says why)
            pass


def loaded(urdf_path: Path, package_dirs: tuple[Path, ...] = (), budget: int = FACES_PER_PART) -> bool:
    """The robot's meshes are in this process's cache (``link_meshes`` answers at once)."""
    with _LOCK:
        return (Path(urdf_path).resolve(), tuple(package_dirs), budget) in _CACHE


def link_meshes(
    urdf_path: Path, package_dirs: tuple[Path, ...] = (), budget: int = FACES_PER_PART
) -> dict[str, tuple[MeshPart, ...]]:
    """Every link's mesh parts (links without mesh visuals: none), loaded once per process."""
    key = (Path(urdf_path).resolve(), tuple(package_dirs), budget)
    with _LOCK:
        if key not in _CACHE:
            visuals = link_visuals(key[0], key[1])
            _CACHE[key] = {link: link_parts(v, budget) for link, v in visuals.items()}
        return _CACHE[key]
