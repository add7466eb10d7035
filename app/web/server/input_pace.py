"""How fast one connection's messages are taken in: paced reading, the newest of each control.

viser handles every message it is given on its one event loop, the loop that also sends every tab's
frames; each accepted one costs a handler, a thread-pool job and a callback (~0.1 ms). A client that
sends 20,000 slider values a second would take that loop whole. So each connection is read at most
``READS_PER_S`` messages a second (checked and refused ones included: ~30 us each, a bounded share of
the loop; the rest wait in the client's socket, and TCP holds its sending), and at most
``INPUTS_PER_S`` accepted ones a second go on to viser (a burst of as many). Past that, an accepted
message waits in a ``Stash`` that keeps only the newest message of each *key* (a control's uuid, a drag
handle's name, the camera), in the order of their newest arrival: the value a control ends on always
arrives, and the ones in between, which nothing would ever show, cost nothing. A browser sends ~60
messages a second per control being moved, the camera's as many.

Pure (no viser): ``wire`` wraps a connection's ``recv`` with these.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import msgspec

__all__ = ["INPUTS_PER_S", "READS_PER_S", "Pace", "Stash", "stash_key"]

INPUTS_PER_S = 300.0  # accepted messages a second one connection passes to viser, at most (a burst of as many)
READS_PER_S = 5_000.0  # messages a second one connection is read at, at most (~15 % of a core: ~30 us each)


class Pace:
    """A token bucket: ``rate`` a second, at most ``rate`` at once."""

    def __init__(self, rate: float, clock: Callable[[], float] = time.monotonic) -> None:
        self.rate, self._clock = rate, clock
        self._tokens, self._at = rate, clock()

    def _refill(self) -> None:
        now = self._clock()
        self._tokens = min(self.rate, self._tokens + (now - self._at) * self.rate)
        self._at = now

    def wait(self) -> float:
        """Seconds until one may be taken (0: now)."""
        self._refill()
        return max(0.0, (1.0 - self._tokens) / self.rate)

    def take(self) -> None:
        self._refill()
        self._tokens -= 1.0


def stash_key(raw: bytes) -> object:
    """What a message replaces when it waits: the waiting one of the same control, handle or kind."""
    mapping = msgspec.msgpack.decode(raw)  # (already checked: a mapping with a known type)
    kind = mapping["type"]
    return kind, mapping.get("uuid", mapping.get("name", mapping.get("event_type")))


class Stash:
    """Messages waiting for their turn: the newest of each key, oldest first."""

    def __init__(self) -> None:
        self._waiting: dict[object, bytes] = {}
        self.replaced = 0  # messages a newer one of the same key replaced

    def __len__(self) -> int:
        return len(self._waiting)

    def put(self, raw: bytes) -> None:
        key = stash_key(raw)
        if self._waiting.pop(key, None) is not None:
            self.replaced += 1
        self._waiting[key] = raw

    def pop(self) -> bytes:
        key = next(iter(self._waiting))
        return self._waiting.pop(key)
