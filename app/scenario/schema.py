"""Typed, range-checked reading of one TOML table, naming the dotted key on error.

``Table.take_*`` consume keys; ``finish()`` rejects any key left unread, so an
unknown or misspelt key is an error, not a silent default.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..exceptions import PresetError

REQUIRED = object()


class Table:
    """A view of one TOML table at ``prefix`` (e.g. ``virtual.adaptive``) of the file ``source``.

    ``dim`` is the task dimension d its task-space vectors and matrices have (2: a planar robot,
    3: a spatial one); the preset sets it from its robot, and sub-tables inherit it.
    """

    def __init__(self, data: Any, source: str, prefix: str = "", dim: int = 2) -> None:
        self.source, self.prefix, self.dim = source, prefix, dim
        if not isinstance(data, dict):
            self.fail("", f"expected a table, got {_kind(data)}")
        self.data, self.used = data, set()

    def key(self, name: str) -> str:
        return f"{self.prefix}.{name}" if self.prefix and name else (self.prefix or name)

    def fail(self, name: str, problem: str):
        raise PresetError(self.source, self.key(name), problem)

    def has(self, name: str) -> bool:
        return name in self.data

    def _get(self, name: str, default: Any) -> Any:
        self.used.add(name)
        if name in self.data:
            return self.data[name]
        if default is REQUIRED:
            self.fail(name, "missing (required)")
        return default

    def take_table(self, name: str, required: bool = False) -> Table | None:
        value = self._get(name, REQUIRED if required else None)
        return None if value is None else Table(value, self.source, self.key(name), self.dim)

    def take_str(self, name: str, default: Any = REQUIRED, choices: tuple[str, ...] = ()) -> str:
        value = self._get(name, default)
        if not isinstance(value, str):
            self.fail(name, f"expected a string, got {_kind(value)}")
        if choices and value not in choices:
            self.fail(name, f"'{value}' is not one of {', '.join(choices)}")
        return value

    def take_bool(self, name: str, default: Any = REQUIRED) -> bool:
        value = self._get(name, default)
        if not isinstance(value, bool):
            self.fail(name, f"expected true or false, got {_kind(value)}")
        return value

    def take_float(
        self, name: str, default: Any = REQUIRED, lo: float = -math.inf, hi: float = math.inf, lo_open: bool = False
    ) -> float:
        value = self._get(name, default)
        number = _number(value)
        if number is None:
            self.fail(name, f"expected a number, got {_kind(value)}")
        if number < lo or number > hi or (lo_open and number == lo):
            bound = f"{'>' if lo_open else '>='} {lo:g}" if number <= lo else f"<= {hi:g}"
            self.fail(name, f"{number:g} out of range (must be {bound})")
        return number

    def take_names(self, name: str, default: Any = REQUIRED) -> tuple[str, ...]:
        """A list of strings (names), as a tuple."""
        value = self._get(name, default)
        if not (isinstance(value, (list, tuple)) and all(isinstance(v, str) for v in value)):
            self.fail(name, f'expected a list of names ["a", "b"], got {_show(value)}')
        return tuple(value)

    def take_vector(self, name: str, length: int, default: Any = REQUIRED) -> np.ndarray:
        value = self._get(name, default)
        numbers = [_number(v) for v in value] if isinstance(value, list) else None
        if numbers is None or len(numbers) != length or any(n is None for n in numbers):
            self.fail(name, f"expected a list of {length} numbers{self._note(length)}, got {_show(value)}")
        return np.array(numbers, dtype=float)

    def take_points(self, name: str, default: Any = REQUIRED, dim: int | None = None) -> np.ndarray:
        """At least two points of ``dim`` coordinates each (default: the task's d)."""
        value = self._get(name, default)
        dim = dim or self.dim
        ok = (
            isinstance(value, list)
            and len(value) >= 2
            and all(isinstance(p, list) and len(p) == dim and all(_number(c) is not None for c in p) for p in value)
        )
        if not ok:
            point = "[x, y]" if dim == 2 else "[x, y, z]" if dim == 3 else f"[{dim} numbers]"
            self.fail(name, f"expected at least two points [{point}, ...]{self._note(dim)}, got {_show(value)}")
        return np.array(value, dtype=float)

    def take_matrix(self, name: str, default: Any = REQUIRED, dim: int | None = None) -> np.ndarray:
        """A d×d matrix (d = ``dim``, default the task's) written as its diagonal ``[a, b]`` or in
        full ``[[a, b], [c, d]]`` (d = 3: ``[a, b, c]`` or three rows of three)."""
        value = self._get(name, default)
        n = dim or self.dim
        if isinstance(value, list) and len(value) == n and all(_number(v) is not None for v in value):
            return np.diag(np.array(value, dtype=float))
        if (
            isinstance(value, list)
            and len(value) == n
            and all(
                isinstance(row, list) and len(row) == n and all(_number(v) is not None for v in row) for row in value
            )
        ):
            return np.array(value, dtype=float)
        if n == 2:
            self.fail(name, f"expected [a, b] (diagonal) or [[a, b], [c, d]], got {_show(value)}")
        self.fail(name, f"expected {n} numbers (diagonal) or {n} rows of {n}{self._note(n)}, got {_show(value)}")

    def _note(self, length: int) -> str:
        """Why a task-space entry has 3 numbers: the robot's task is spatial."""
        return " (x, y, z: the robot's task is 3-D)" if length == 3 == self.dim else ""

    def finish(self) -> None:
        unknown = sorted(set(self.data) - self.used)
        if unknown:
            self.fail(unknown[0], "unknown key")


def _number(value: Any) -> float | None:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    number = float(value)
    return number if math.isfinite(number) else None


def _kind(value: Any) -> str:
    return {bool: "a boolean", str: "a string", list: "a list", dict: "a table"}.get(type(value), repr(value))


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."
