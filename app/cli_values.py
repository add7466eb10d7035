"""The values of ``vbic-demo``'s flags, checked where they enter: each parser names the flag's problem in
one line (argparse adds the flag's name; the CLI exits with status 2, ``cli.py``).
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable, Sequence
from typing import Any

from .exceptions import UsageError

__all__ = ["Parser", "number", "parse_overrides", "pixels", "preset_name"]


class Parser(argparse.ArgumentParser):
    """argparse that raises UsageError (one line, naming the flag) instead of printing usage and exiting."""

    def error(self, message: str):
        raise UsageError(f"{message.removeprefix('argument ')} (see {self.prog} --help)")


def number(lo: float, hi: float, unit: str = "", lo_open: bool = False, whole: bool = False) -> Callable[[str], Any]:
    """An argparse ``type``: a finite int/float in [lo, hi] (``lo_open``: (lo, hi]), else a one-line error."""

    def convert(text: str) -> float | int:
        try:
            value = int(text) if whole else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"'{text}' is not a {'whole ' if whole else ''}number") from None
        if not (math.isfinite(value) and (value > lo if lo_open else value >= lo) and value <= hi):
            raise argparse.ArgumentTypeError(f"must be in {'(' if lo_open else '['}{lo:g}, {hi:g}]{unit}, got {text}")
        return value

    return convert


def preset_name(text: str) -> str:
    from .scenario.resources import preset_names

    names = preset_names()
    if text not in names:
        hint = "; a .toml path works with 'vbic-demo run'" if text.endswith(".toml") else ""
        raise argparse.ArgumentTypeError(f"no preset '{text}' (have: {', '.join(names)}){hint}")
    return text


def parse_overrides(items: Sequence[str]) -> dict[str, Any]:
    """``KEY=VALUE`` with VALUE a TOML value (``virtual.K=[70,70]``); a bare word is a string."""
    from .scenario import toml_file

    overrides = {}
    for item in items:
        key, sep, text = item.partition("=")
        if not sep or not key.strip():
            raise UsageError(f"--set '{item[:60]}': expected KEY=VALUE, e.g. --set virtual.K=[70,70]")
        key = key.strip()
        overrides[key] = toml_file.parse_value(text, lambda problem, key=key: UsageError(f"--set {key}: {problem}"))
    return overrides


def pixels(text: str) -> tuple[int, int]:
    """An argparse ``type``: ``WxH``, each a whole number of pixels in [320, 4096]."""
    w, sep, h = text.lower().partition("x")
    if not (sep and w.strip().isdigit() and h.strip().isdigit()):
        raise argparse.ArgumentTypeError(f"'{text[:40]}' is not WxH, e.g. 1280x800")
    size = int(w), int(h)
    if not all(320 <= v <= 4096 for v in size):
        raise argparse.ArgumentTypeError(f"each of W and H must be in [320, 4096] pixels, got {text[:40]}")
    return size
