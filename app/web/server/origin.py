"""Who may open the websocket: the page's own origin (and those the teacher lists), never a foreign page.

A browser sends ``Origin`` with every websocket handshake; any page open in the user's browser
can try to connect to a local ``vbic-demo``. Same origin means the Origin's host and port equal
the request's ``Host`` header, so a class reaching the teacher's machine by its LAN address or
name still works. ``--allow-origin`` adds exact origins (e.g. ``https://demo.example.org``
behind a proxy). A client that sends no Origin is not a browser page (scripts, the tests'
headless tab): nothing a foreign page could use.
"""

from __future__ import annotations

from urllib.parse import urlsplit

from ...exceptions import UsageError

__all__ = ["DEFAULT_PORTS", "host_port", "normalize_origin", "origin_refusal", "parse_allowed"]

DEFAULT_PORTS = {"http": 80, "https": 443, "ws": 80, "wss": 443}


def host_port(netloc: str, default_port: int) -> tuple[str, int] | None:
    """('host', port) of 'host[:port]' / '[v6][:port]', lower-cased; None if unreadable."""
    try:
        parts = urlsplit(f"//{netloc}")
        host, port = parts.hostname, parts.port
    except ValueError:
        return None
    if not host:
        return None
    return host.lower(), port if port is not None else default_port


def normalize_origin(origin: str) -> tuple[str, str, int] | None:
    """(scheme, host, port) of an Origin value such as 'http://10.0.0.5:8080'; None if it is not one."""
    try:
        parts = urlsplit(origin.strip())
    except ValueError:
        return None
    scheme = parts.scheme.lower()
    if scheme not in DEFAULT_PORTS or parts.path not in ("", "/") or parts.query or parts.username:
        return None
    where = host_port(parts.netloc, DEFAULT_PORTS[scheme])
    return (scheme, *where) if where else None


def parse_allowed(entries: tuple[str, ...] | list[str]) -> frozenset[tuple[str, str, int]]:
    """``--allow-origin`` values → normalized origins; UsageError naming a bad one."""
    out = set()
    for entry in entries:
        origin = normalize_origin(entry)
        if origin is None:
            raise UsageError(f"--allow-origin {entry!r}: expected an origin such as http://host:port")
        out.add(origin)
    return frozenset(out)


def origin_refusal(origin: str | None, host: str | None, allowed: frozenset = frozenset()) -> str | None:
    """None if the handshake may proceed, else the close reason (one line, fits a close frame)."""
    if origin is None:
        return None  # not a browser page
    parsed = normalize_origin(origin)
    if parsed is None:
        return f"origin {origin[:60]!r} refused: not a web origin"
    if parsed in allowed:
        return None
    scheme, o_host, o_port = parsed
    own = host_port(host or "", DEFAULT_PORTS["https" if scheme in ("https", "wss") else "http"])
    if own is not None and (o_host, o_port) == own:
        return None
    return f"origin {origin[:60]} refused: not this server's page (see --allow-origin)"
