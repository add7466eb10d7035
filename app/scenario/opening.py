"""How the app opens a preset: the sweep case shown first and one "try this" line (``[app]``).

    [app]
    case = "K_o = 100 N/m"   # a sweep label (default: the first case)
    try_this = "Drag the LED into the sphere and hold it: the arm gives way by ..."

The preset's own object motion is what the app starts (``[object] motion``).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..exceptions import PresetError
from .schema import Table


@dataclass(frozen=True)
class Opening:
    """Index of the case shown first, and the hint under the preset's description."""

    case_index: int = 0
    try_this: str = ""


def read_opening(table: object, source: str, labels: list[str]) -> Opening:
    if table is None:
        return Opening()
    t = Table(table, source, "app")
    case = t.take_str("case", labels[0])
    try_this = t.take_str("try_this", "")
    t.finish()
    if case not in labels and len(labels) == 1:  # a file read without its sweep (e.g. a derived case): no choice
        case = labels[0]
    if case not in labels:
        raise PresetError(source, "app.case", f"'{case}' is not a sweep label (have: {', '.join(labels)})")
    return Opening(labels.index(case), " ".join(try_this.split()))
