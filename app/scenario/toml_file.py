"""Reading TOML that comes from outside (preset and robot files, ``--set`` values), within limits.

A file is capped at ``MAX_BYTES`` before it is read (at most that many bytes are ever read, so
a huge file or a device costs nothing), must be UTF-8, and may nest arrays and inline tables
at most ``MAX_DEPTH`` deep (tomllib recurses once per level, so 5000 ``[`` would exhaust the
interpreter's stack). Every problem is one line for the caller's own error type.
"""

from __future__ import annotations

import os
import re
import stat
import tomllib
from collections.abc import Callable
from pathlib import Path
from typing import Any

MAX_BYTES = 1 << 20  # 1 MiB: a preset is ~2 kB, a robot file ~0.5 kB
MAX_DEPTH = 16  # a 3-D matrix in a sweep entry is 4 levels; tables add one per dotted part

Fail = Callable[[str], Exception]

# Strings and comments (whose brackets do not nest), or one bracket/brace.
_TOKENS = re.compile(
    r'"""(?:\\.|[^\\])*?"""|\'\'\'.*?\'\'\'|"(?:\\.|[^"\\\n])*"|\'[^\'\n]*\'|#[^\n]*|[\[\]{}]', re.DOTALL
)


def nesting_depth(text: str) -> int:
    """Deepest nesting of ``[ ]``/``{ }`` outside strings and comments (a table header counts)."""
    depth = deepest = 0
    for match in _TOKENS.finditer(text):
        token = match.group()
        if token in "[{":
            depth += 1
            deepest = max(deepest, depth)
        elif token in "]}":
            depth = max(0, depth - 1)
    return deepest


def data_depth(value: Any) -> int:
    """Nesting depth of parsed TOML (tables and arrays), counted without recursion."""
    deepest, stack = 0, [(value, 1)]
    while stack:
        item, depth = stack.pop()
        children = item.values() if isinstance(item, dict) else item if isinstance(item, list) else None
        if children is not None:
            deepest = max(deepest, depth)
            stack.extend((child, depth + 1) for child in children)
    return deepest


def parse(text: str, fail: Fail) -> dict[str, Any]:
    """``tomllib.loads`` within the depth cap; ``fail(problem)`` is raised for any problem."""
    _check_depth(nesting_depth(text), fail)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise fail(f"not valid TOML ({err})") from None
    except RecursionError:  # a construct the bracket count missed: still one line, not a crash
        raise fail(f"nested too deeply (at most {MAX_DEPTH} levels)") from None
    _check_depth(data_depth(data), fail)  # dotted keys a.b.c... nest tables without brackets
    return data


def not_a_file(path: Path) -> str | None:
    """Why ``path`` is not a regular file to read (``None`` if it is one): what it is instead, through
    a symbolic link to what it points at, e.g. "is a character device (/dev/zero), not a file"."""
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        return "no such file" if not os.path.islink(path) else f"is a broken symbolic link (to {os.readlink(path)})"
    except OSError as err:
        return f"cannot be opened ({err.strerror})"
    if stat.S_ISREG(mode):
        return None
    kinds = (
        (stat.S_ISDIR, "a folder"),
        (stat.S_ISFIFO, "a FIFO (named pipe)"),
        (stat.S_ISSOCK, "a socket"),
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
    )
    kind = next((name for test, name in kinds if test(mode)), "not a regular file")
    target = f" ({os.path.realpath(path)})" if os.path.islink(path) else ""
    return f"is {kind}{target}, not a file"


def read_capped(path: Path, fail: Fail) -> bytes:
    """The bytes of the regular file at ``path``, refused beyond ``MAX_BYTES`` (never read whole)."""
    try:
        if (problem := not_a_file(path)) is not None:
            raise fail(problem)
        with open(path, "rb") as f:
            data = f.read(MAX_BYTES + 1)
    except OSError as err:
        raise fail(f"cannot read ({err.strerror})") from None
    if len(data) > MAX_BYTES:
        raise fail(f"larger than {MAX_BYTES >> 20} MiB (a preset or robot file is a few kB)")
    return data


def read(path: Path, fail: Fail) -> dict[str, Any]:
    """Parse the TOML file at ``path``: a regular file of at most ``MAX_BYTES``, UTF-8."""
    try:
        text = read_capped(path, fail).decode("utf-8")
    except UnicodeDecodeError:
        raise fail("not UTF-8 text (TOML files must be UTF-8)") from None
    return parse(text, fail)


def parse_value(text: str, fail: Fail) -> Any:
    """One TOML value (``[70, 70]``, ``0.5``, ``"step"``); a text that is not one TOML value is
    returned as it is (a bare word: ``--set object.motion=step``)."""
    _check_depth(nesting_depth(text), fail)
    try:
        data = tomllib.loads(f"v = {text}")
    except (tomllib.TOMLDecodeError, RecursionError):
        return text
    if list(data) != ["v"]:
        return text
    _check_depth(data_depth(data["v"]), fail)
    return data["v"]


def _check_depth(depth: int, fail: Fail) -> None:
    if depth > MAX_DEPTH:
        raise fail(f"nested {depth} levels deep (at most {MAX_DEPTH})")
