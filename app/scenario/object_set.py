"""Several objects: the ``[[objects]]`` tables, objects 1 … n beside ``[object]`` (object 0).

Each entry is what ``[object]`` is (one ``motion`` of ``motions.MOTIONS`` and its keys, positions
m from X(0)) plus

    radius: the object's physical radius, m (its size for occlusion; default 0.02)
    name:   a label for the app and the docs (default "object k")

Each object inside the virtual sphere has its own dX_o,k (eqs. 6-8 per object); how their forces
join is ``[virtual] combine`` (``"sum"``: F_o = Σ_k F_o,k; ``"nearest"``: only the object nearest
the end-point): docs/design.md §2, and docs/design.md §4 for the keys.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .motions import MOTIONS
from .schema import Table

__all__ = ["DEFAULT_RADIUS", "MAX_EXTRA", "ExtraObject", "read_objects"]

DEFAULT_RADIUS = 0.02  # m
MAX_EXTRA = 7  # objects 1 … 7 (eight in all)


@dataclass(frozen=True)
class ExtraObject:
    """Object k ≥ 1 of a preset: its motion entry (``spec.build(X(0))`` is the Motion), radius, name."""

    spec: Any
    radius: float = DEFAULT_RADIUS
    name: str = ""

    def build(self, x0_world):
        """The world-frame ``Motion`` of this object (as ``[object]``'s, placed at X(0))."""
        return self.spec.build(x0_world)


def read_objects(top: Table, dt: float) -> tuple[ExtraObject, ...]:
    """``[[objects]]`` of a preset's top table, every key checked (PresetError naming ``objects[i].key``)."""
    top.used.add("objects")
    raw = top.data.get("objects", [])
    if not isinstance(raw, list) or not all(isinstance(entry, dict) for entry in raw):
        top.fail("objects", "expected [[objects]] tables (one per extra object)")
    if len(raw) > MAX_EXTRA:
        top.fail("objects", f"{len(raw)} extra objects; at most {MAX_EXTRA}")
    out = []
    for i, entry in enumerate(raw):
        table = Table(dict(entry), top.source, top.key(f"objects[{i}]"), top.dim)
        radius = table.take_float("radius", DEFAULT_RADIUS, lo=0.0, hi=1.0, lo_open=True)
        name = table.take_str("name", f"object {i + 1}")
        spec = MOTIONS.read_table(table)
        if spec.motion == "oscillate" and spec.period < 2.0 * dt:
            table.fail("period", f"{spec.period:g} s is shorter than two control periods (2 dt = {2 * dt:g} s)")
        out.append(ExtraObject(spec, radius, name))
    return tuple(out)
