"""A tab's inputs between two ticks, coalesced: the newest of each control, switches debounced, the
time their handling takes bounded.

A browser sends a slider's value up to 60 times a second while it is dragged; a hostile client can
send thousands (20,000 K_o updates in a second froze every other tab for 12 s: the one thread that
ticks every session applied each of them in turn). The session's loop only ever needs the newest:
its handlers read the controls' current values back (``ValuesEdited`` says only which slider moved:
every slider but the Contact folder's is one key).
So an ``Inbox`` holds at most one event per *key* (the control, the button, the client's camera),
in the order of their newest arrival, whatever arrives meanwhile:

- a later event of the same key replaces the earlier one (``MotionEdited`` / ``SensorEdited`` keep
  the chosen entry when the later one only says "a slider moved"); two Play presses cancel out;
- a switch (another preset, another case, Reset: each builds a new simulation, and a new robot's
  scene) is taken at most once per ``SWITCH_EVERY`` s: a sooner one waits, with everything that
  came after it, and a still newer switch replaces it;
- the other handlers of one session may take at most ``INPUT_SHARE`` of the loop's time between
  its drains (a token bucket of ``INPUT_BURST`` s): past it, the rest wait for the next ticks, still
  coalesced. One slow handler leaves a debt of at most ``INPUT_DEBT`` s: the next input waits at
  most INPUT_DEBT / INPUT_SHARE s. (Switches are bounded by their own rate, not by the budget: the
  first switch to the Panda loads its model, 1.5-4.7 s on a busy machine, and must not hold the
  tab's sliders back afterwards.)

So over any stretch of T s one session's inputs take at most INPUT_BURST + INPUT_SHARE · T s of the
loop, plus what single handlers overdraw beyond INPUT_DEBT, plus one switch per SWITCH_EVERY s.
Its memory is bounded by the number of keys (the panel's controls and the tab's clients).
"""

from __future__ import annotations

import dataclasses
import threading
import time
from collections.abc import Callable

from ..panel import events as ev

__all__ = ["INPUT_BURST", "INPUT_DEBT", "INPUT_SHARE", "SWITCH_EVERY", "Inbox"]

SWITCH_EVERY = 0.5  # s: at most one preset, case or Reset switch per this (the newest one pending wins)
INPUT_SHARE = 0.25  # the fraction of the time between drains one session's input handling may take
INPUT_BURST = 0.5  # s of handling a session may take at once (then INPUT_SHARE of the time that passes)
INPUT_DEBT = 0.1  # s: the most one handler's overdraw is carried over (the rest is forgiven)
SWITCHES = (ev.PresetChosen, ev.CaseChosen, ev.ResetPressed)


def key(event: ev.Event) -> object:
    """What an event replaces: the one before it with the same key."""
    kind = type(event)
    if kind is ev.ValuesEdited:  # its handler reads every slider back; the key tells only Contact apart
        return kind, event.key == "contact"
    if kind in (ev.ViewReset, ev.CameraMoved):
        return kind, getattr(event.client, "client_id", id(event.client))
    if kind is ev.DownloadPressed:
        return kind, getattr(event.client, "client_id", id(event.client)), event.what
    if kind is ev.ReproducePressed:
        return kind, event.mine
    if kind is ev.ObjectDragged:  # one per object's handle
        return kind, event.index
    return kind  # one per kind: a preset, a case, a drag, a click, a button


def merged(older: ev.Event, newer: ev.Event) -> ev.Event | None:
    """``newer`` in place of ``older`` (None: both are gone)."""
    kind = type(newer)
    if kind is ev.PlayPressed:
        return None  # a toggle twice: nothing
    if kind in (ev.MotionEdited, ev.ObjectMotionEdited) and newer.mode is None and older.mode is not None:
        return dataclasses.replace(newer, mode=older.mode)
    if kind is ev.SensorEdited and newer.name is None and older.name is not None:
        return dataclasses.replace(newer, name=older.name)
    return newer


class Inbox:
    """The coalesced inputs of one session: ``put`` from any thread, ``drain`` from its loop."""

    def __init__(self, clock: Callable[[], float] = time.perf_counter) -> None:
        self._clock = clock
        self._lock = threading.Lock()
        self._pending: dict[object, ev.Event] = {}  # key → newest event, in order of arrival (dicts keep it)
        self._switched = -SWITCH_EVERY  # when the last switch was taken
        self._budget = INPUT_BURST  # s of handling left (INPUT_SHARE refills it)
        self._refilled = clock()
        self.replaced = 0  # events that a newer one of the same key replaced (for the bench)

    def put(self, event: ev.Event) -> None:
        k = key(event)
        with self._lock:
            older = self._pending.pop(k, None)
            if older is not None:
                self.replaced += 1
                event = merged(older, event)
            if event is not None:
                self._pending[k] = event

    def __len__(self) -> int:
        return len(self._pending)

    def empty(self) -> bool:
        return not self._pending

    def drain(self, handle: Callable[[ev.Event], None]) -> int:
        """``handle`` the pending events in order, while the budget lasts and up to a switch that is not
        due yet (it and what came after it stay); the number handled.

        The budget refills with the time since the last drain ended (handling time refills nothing)."""
        now = self._clock()
        self._budget = min(INPUT_BURST, self._budget + INPUT_SHARE * (now - self._refilled))
        handled = 0
        try:
            while self._budget > 0.0:
                with self._lock:
                    if not self._pending:
                        break
                    k = next(iter(self._pending))
                    event = self._pending[k]
                    switch = isinstance(event, SWITCHES)
                    if switch:
                        if now - self._switched < SWITCH_EVERY:
                            break
                        self._switched = now
                    del self._pending[k]
                start = self._clock()
                try:
                    handle(event)
                finally:
                    now = self._clock()
                    if not switch:  # (a switch is paid for by SWITCH_EVERY)
                        self._budget = max(-INPUT_DEBT, self._budget - (now - start))
                    handled += 1
        finally:
            self._refilled = now
        return handled
