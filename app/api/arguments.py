"""The API's own arguments checked at the boundary: each check returns the value as the code uses it,
or raises ``UsageError`` naming the argument (one line), so nothing but a ``VbicError`` escapes.

Preset keys are checked where presets are (``scenario``); these are the arguments that are not
preset keys: switches, seconds and rates, output paths, a host to listen on.
"""

from __future__ import annotations

import ipaddress
import math
import numbers
import os
import re

from ..exceptions import UsageError

__all__ = ["flag", "host", "output_path", "positive_seconds", "shown"]

_LABEL = r"[A-Za-z0-9](?:[A-Za-z0-9-]{0,61}[A-Za-z0-9])?"  # one dot-separated part of a host name (RFC 1123)
_HOSTNAME = re.compile(rf"^(?=.{{1,253}}$){_LABEL}(?:\.{_LABEL})*$")


def flag(value: object, name: str) -> bool:
    """A switch: ``True`` or ``False`` (numpy's bools too), nothing that merely looks truthy."""
    if isinstance(value, bool) or type(value).__name__ == "bool_":
        return bool(value)
    raise UsageError(f"{name}: expected True or False, got {shown(value)}")


def positive_seconds(value: object, name: str, unit: str = "s", hi: float = math.inf) -> float:
    """A finite number in (0, hi] (seconds, or a rate in ``unit``), as a float."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise UsageError(f"{name}: expected a number ({unit}), got {shown(value)}")
    try:
        number = float(value)
    except OverflowError:
        number = math.inf
    if not (math.isfinite(number) and 0.0 < number <= hi):
        limit = f"at most {hi:g} {unit}" if math.isfinite(hi) else "finite"
        raise UsageError(f"{name}: expected a number > 0 and {limit}, got {shown(value)}")
    return number


def output_path(value: object, name: str) -> str:
    """A file name to write (str, bytes or a path object), as a str."""
    try:
        path = os.fsdecode(os.fspath(value))
    except TypeError:
        raise UsageError(f"{name}: expected a file name, got {shown(value)}") from None
    if "\x00" in path:
        raise UsageError(f"{name}: a file name cannot hold a NUL character, got {path[:60]!r}")
    return path


def host(value: object) -> str:
    """An address to listen on: an IP address (``"127.0.0.1"``, ``"::"``, ``"0.0.0.0"``) or a host name."""
    if not isinstance(value, str):
        raise UsageError(f"host: expected an address such as '127.0.0.1' or a host name, got {shown(value)}")
    try:
        ipaddress.ip_address(value)
    except ValueError:
        if not _HOSTNAME.match(value):
            raise UsageError(f"host: {value[:60]!r} is neither an IP address nor a host name") from None
    return value


def shown(value: object) -> str:
    """A value as an error message names it: short, one line (a number's repr, else its type)."""
    if value is None or isinstance(value, bool):
        return repr(value)
    if isinstance(value, numbers.Real):
        return f"{value!r:.40}"
    return f"a {type(value).__name__}"
