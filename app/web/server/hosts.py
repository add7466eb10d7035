"""The names this server answers to: every HTTP request's ``Host`` header is checked (DNS rebinding).

A page at ``http://evil.example:8080`` whose name its owner re-points to 127.0.0.1 reaches a local
``vbic-demo`` as the same origin as itself: its ``Origin`` equals its ``Host``, so the origin check
(``origin.py``) passes it. What it cannot choose is a ``Host`` that is one of this server's own names.
So a request (the page, its files, the websocket upgrade) is answered only if its ``Host`` names

- the loopback: ``localhost``, ``127.0.0.1``, ``::1``;
- the address the server was told to listen on (``--host 10.0.0.5``);
- with ``--host 0.0.0.0`` (every interface): the machine's name (``socket.gethostname()``, and its
  fully qualified form) and any address of its own, written as an address (an IP literal that a
  socket can be bound to here: a page under that address *is* this machine);
- the hosts of the ``--allow-origin`` origins (a proxy in front under its public name).

The port is not compared (a proxy may publish another one); names are compared case-insensitively,
without a trailing dot. A decimal or shortened IPv4 (``2130706433``, ``127.1``) is not an address
literal here (browsers accept it, ``ipaddress`` does not): it is a name, and not ours. Anything else
is refused with HTTP 403 before the upgrade (``viser_ext/gate.py`` puts ``request_refusal`` in front
of viser's answer), the reason in one line.
"""

from __future__ import annotations

import contextlib
import ipaddress
import socket

from .origin import DEFAULT_PORTS, host_port

__all__ = ["LOOPBACK", "ServerNames", "is_loopback"]

LOOPBACK = frozenset({"localhost", "127.0.0.1", "::1"})
EVERY_INTERFACE = ("", "0.0.0.0", "::")


def _bare(name: str) -> str:
    return name.strip().lower().removesuffix(".").removeprefix("[").removesuffix("]")


def is_loopback(host: str) -> bool:
    """True if a server bound to ``host`` can be reached from this machine only."""
    name = _bare(host)
    if name == "localhost":
        return True
    try:
        return ipaddress.ip_address(name).is_loopback
    except ValueError:
        return False


def _is_own_address(literal: str) -> bool:
    """True if ``literal`` is an IP address of this machine (a socket can be bound to it)."""
    try:
        address = ipaddress.ip_address(literal)
    except ValueError:
        return False
    if address.is_unspecified or address.is_multicast:
        return False
    family = socket.AF_INET6 if address.version == 6 else socket.AF_INET
    with contextlib.suppress(OSError), socket.socket(family, socket.SOCK_DGRAM) as probe:
        probe.bind((str(address), 0))
        return True
    return False


class ServerNames:
    """The ``Host`` names a server bound to ``bind_host`` answers to (and those of ``allowed`` origins)."""

    def __init__(self, bind_host: str, allowed: frozenset = frozenset()) -> None:
        names = set(LOOPBACK) | {_bare(host) for _, host, _ in allowed}
        self.every_interface = bind_host in EVERY_INTERFACE
        if self.every_interface:
            names |= {_bare(socket.gethostname()), _bare(socket.getfqdn())}
        else:
            names.add(_bare(bind_host))
        self.names = frozenset(n for n in names if n)
        self.refused: list[str] = []  # the reasons of the last 1000 requests refused (for tests)

    def request_refusal(self, headers) -> str | None:
        """``refusal`` of a request's headers, noted in ``refused``."""
        reason = self.refusal(headers.get("Host"))
        if reason is not None:
            self.refused.append(reason)
            del self.refused[:-1000]
        return reason

    def refusal(self, host: str | None) -> str | None:
        """None if a request with this ``Host`` header may be answered, else why not (one line)."""
        if not host:
            return "refused: the request names no Host"
        parsed = host_port(host, DEFAULT_PORTS["http"])
        if parsed is None:
            return f"Host {host[:60]!r} refused: not a host name"
        name = _bare(parsed[0])
        if name in self.names or (self.every_interface and _is_own_address(name)):
            return None
        return f"Host {name[:60]!r} refused: not a name of this server (see --allow-origin)"
