"""Which refused inputs a tab is told of: one notice per control per ``NOTIFY_EVERY`` s, keyed on the tab.

A refused message is dropped silently except for one notification naming its control; a malformed drag
arrives at 60 Hz, so each control is named at most once per ``NOTIFY_EVERY`` s. The control's name is
partly the client's (a drag names its handle): a client inventing a new name per message must not get a
notice per message, nor grow a table. So the limit is held per tab, and each tab has a budget of notices:
``NOTICE_BURST`` at once, then ``NOTICES_PER_S`` a second (a token bucket). An entry is kept only while it
still blocks a notice (younger than ``NOTIFY_EVERY``), and the tab's entries go with the tab (``forget``).

Bounds, whatever the client sends, per connected tab: notices over t seconds ≤ NOTICE_BURST +
NOTICES_PER_S · t; entries held ≤ ``MAX_ENTRIES`` = NOTICE_BURST + NOTICES_PER_S · NOTIFY_EVERY (those
told within the last NOTIFY_EVERY s).

Pure (no viser): ``wire`` asks ``tell`` on viser's event loop (one thread: no lock).
"""

from __future__ import annotations

import time
from collections.abc import Callable

__all__ = ["MAX_ENTRIES", "NOTICES_PER_S", "NOTICE_BURST", "NOTIFY_EVERY", "Notices"]

NOTIFY_EVERY = 1.0  # s between two notices about the same control in one tab
NOTICE_BURST = 10  # notices a tab may be given at once (12 controls refused in 3 s are all named)
NOTICES_PER_S = 3.0  # notices a second a tab's budget refills with
MAX_ENTRIES = int(NOTICE_BURST + NOTICES_PER_S * NOTIFY_EVERY)  # per tab, at most


class _Tab:
    __slots__ = ("at", "budget", "told")

    def __init__(self, now: float) -> None:
        self.told: dict[str, float] = {}  # control → when it was named (oldest first)
        self.budget, self.at = float(NOTICE_BURST), now


class Notices:
    """The per-tab limit: ``tell(tab, control)`` says whether to notify, ``forget(tab)`` when it closes."""

    def __init__(self, clock: Callable[[], float] = time.monotonic) -> None:
        self._clock = clock
        self._tabs: dict[int, _Tab] = {}

    def tell(self, tab: int, control: str) -> bool:
        """True (and noted) if tab ``tab`` may be told of ``control`` now."""
        now = self._clock()
        state = self._tabs.get(tab)
        if state is None:
            state = self._tabs[tab] = _Tab(now)
        state.budget = min(float(NOTICE_BURST), state.budget + NOTICES_PER_S * (now - state.at))
        state.at = now
        told = state.told
        while told and now - next(iter(told.values())) >= NOTIFY_EVERY:  # (in order of telling)
            del told[next(iter(told))]
        if control in told or state.budget < 1.0:
            return False
        state.budget -= 1.0
        told[control] = now
        return True

    def forget(self, tab: int) -> None:
        """Drop what is held for tab ``tab`` (it closed)."""
        self._tabs.pop(tab, None)

    def size(self) -> int:
        """Entries held over every tab (at most ``MAX_ENTRIES`` per tab that is connected)."""
        return sum(len(state.told) for state in self._tabs.values())
