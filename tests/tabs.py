"""Headless tabs for the server tests: a tab (viser's websocket protocol, no browser) whose panel has arrived."""

from __future__ import annotations

import time

from vbic_demo.bench.ws_client import HeadlessClient
from vbic_demo.scenario.objects import DraggedObject
from vbic_demo.web.server.server import DemoServer

from polling import deadline, until

PANEL = ("K_n (N m/rad)",)  # a control near the end of the panel: once it is there, the panel is


def led_target(session) -> tuple[float, ...] | None:
    """Where the session's dragged LED is headed (its copy of the object's motion), or None when the LED
    is not in *drag* (it follows a motion of its own)."""
    motion = session.sim.motion
    return tuple(motion.target) if isinstance(motion, DraggedObject) else None


async def open_tab(srv: DemoServer, labels=PANEL, gizmo: bool = True, timeout: float = 20.0) -> HeadlessClient:
    """A connected tab that has the controls labelled ``labels`` and (``gizmo``) the LED's drag gizmo,
    read for up to ``timeout`` s (at least ``polling.HANG_S``: a loaded machine is slow to build a
    session); close it with ``close``."""
    tab = HeadlessClient(srv.port)
    await tab.__aenter__()
    gizmos: set[str] = set()
    tab.on_message.append(lambda m: m["type"] == "TransformControlsMessage" and gizmos.add(m["name"]))
    end = deadline(timeout)
    while not (set(labels) <= set(tab.controls) and (not gizmo or "/led_gizmo" in gizmos)):
        if time.perf_counter() > end:
            break
        await tab.read_for(0.05)
    tab.on_message.pop()
    await tab.read_for(0.2)  # what follows the panel (the values the session writes into it)
    return tab


async def tab_and_session(srv: DemoServer, labels=PANEL, timeout: float = 20.0):
    """``open_tab``, and the session the server made for that tab (one it did not have before)."""
    before = set(srv.sessions)
    tab = await open_tab(srv, labels, timeout=timeout)
    assert await until(lambda: set(srv.sessions) - before, timeout), "no session for the new tab"
    return tab, srv.sessions[max(set(srv.sessions) - before)]


async def read_until(tab: HeadlessClient, predicate, timeout: float = 10.0) -> bool:
    """Read the tab's frames until ``predicate()`` holds, for at most ``timeout`` s (at least
    ``polling.HANG_S``); its last answer."""
    end = deadline(timeout)
    while not predicate():
        if time.perf_counter() > end:
            return bool(predicate())
        await tab.read_for(0.05)
    return True


async def close(tab: HeadlessClient) -> None:
    await tab.__aexit__(None, None, None)


async def only_session(srv: DemoServer, timeout: float = 10.0):
    """The server's one session, once it exists."""
    assert await until(lambda: len(srv.sessions) == 1, timeout), f"{len(srv.sessions)} sessions, expected 1"
    return next(iter(srv.sessions.values()))
