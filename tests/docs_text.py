"""The documentation's text as the tests read it: a preset's row of docs/presets.md, and its numbers.

The docs state measured numbers; the tests that check them against the paper's equations read them
from here, so a number edited in the docs is checked again, and a row that goes missing fails.
"""

from __future__ import annotations

import re
from pathlib import Path

DOCS = Path(__file__).resolve().parent.parent / "docs"
_NUMBER = r"[−+-]?\d+(?:\.\d+)?"


def preset_row(name: str) -> str:
    """The table row of docs/presets.md whose first cell names the preset `name`."""
    for line in (DOCS / "presets.md").read_text().splitlines():
        if line.startswith(f"| `{name}` "):
            return line
    raise AssertionError(f"docs/presets.md has no table row for `{name}`")


def number(text: str) -> float:
    """A number as the docs print it (a typographic minus sign, an explicit plus)."""
    return float(text.replace("−", "-"))


def slashed(text: str, after: str) -> list[float]:
    """The numbers "a / b / c" that follow the words `after` in `text`."""
    match = re.search(re.escape(after) + rf"\s*({_NUMBER}(?:\s*/\s*{_NUMBER})*)", text)
    if match is None:
        raise AssertionError(f"no numbers after {after!r} in: {text}")
    return [number(part) for part in match.group(1).split("/")]
