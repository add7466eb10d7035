"""A new preset's run starts when its scene is on the page, not when the server has sent it.

A Panda's meshes reached the page 1.0-1.3 s after the pick while its run had started at the pick:
its step responses were over before the arm was drawn. So a preset load that builds another arm's
scene (not the page's first: the page is loading as a whole then) holds the run at t = 0
(the session pauses its worker before the reset) and, once the session has drawn its first frame and
ticked again (``FRAMES_FIRST`` ticks from that frame on: a held run's scene is still, so later ticks
draw nothing new; the links are made posed at q0 and the frame poses them too), asks each tab of the
view for a tiny render (viser's ``get_render``, in a thread of its own). The page answers it only
after it has applied every message queued before the request (the new scene, its meshes, the
panel's description, those frames) and drawn a frame with them; when every tab has answered,
the session's next tick (hurried) plays the run, if the user had it playing: not as an input (no
frame is flushed for it). A tab that closes or cannot capture ends its wait at once; one that draws
no frames (a tab in the background) ends it after ``WAIT_S``.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterable

__all__ = ["ASK_PX", "FRAMES_FIRST", "WAIT_S", "SceneWait"]

ASK_PX = 8  # px: the render asked for (its pixels are not looked at: only that the page drew one)
# s a tab may take to answer before its run starts anyway: a tab in the background draws no frame;
# Chromium in software WebGL (3 frames/s, load 13-19 on 2 cores) drew a first Panda pick 4.2 s after it
WAIT_S = 30.0
# ticks from the first frame drawn to the request: the second comes a tick after the first went to the tab's buffer
# (a frame goes out on viser's loop: a request pushed from another thread could overtake a frame just drawn)
FRAMES_FIRST = 2


class SceneWait:
    """The wait for the tabs' first frame of a scene: ``hold`` starts one, ``answered`` ends it."""

    def __init__(self, wake: Callable[[], None]) -> None:
        self._wake = wake  # ticks the session soon (the scheduler's hurry)
        self.token = 0  # the newest wait's number (an older wait's answer is stale)
        self._answer = 0  # the number of the last wait whose tabs have all answered
        self.held = False  # a run is held at t = 0 until its tabs answer
        self._frames = 0  # frames drawn since the hold began
        self._ready = threading.Event()  # set at the FRAMES_FIRST-th: the request may go

    def hold(self, clients: Iterable) -> bool:
        """Start a wait for ``clients``' next frame; False (nothing held) when there is no tab."""
        self.cancel()
        clients = list(clients)
        self.token += 1
        self.held = bool(clients)
        self._frames, self._ready = 0, threading.Event()
        if self.held:
            args = (clients, self.token, self._ready)
            threading.Thread(target=self._ask, args=args, daemon=True, name="scene-wait").start()
        return self.held

    def cancel(self) -> None:
        """No wait (a newer one, or the session stopped): its thread leaves without asking."""
        self.held = False
        self._ready.set()

    def drawn(self, changed: bool = True) -> None:
        """A tick of the session's loop, after its frame's batch (``changed``: the frame drew the scene).
        The count starts at the first frame drawn since the hold; every tick after it counts, drawn or
        not: a run held at t = 0 shows a still scene, and a still scene sends nothing more to draw."""
        if changed or self._frames:
            self._frames += 1
        if self.held and self._frames >= FRAMES_FIRST:
            self._ready.set()

    def _ask(self, clients: list, token: int, ready: threading.Event) -> None:
        ready.wait(WAIT_S)  # (no frames drawn in WAIT_S: a frame withheld as not finite; ask anyway)
        for client in clients:
            if token != self.token or not self.held:  # (cancelled)
                return
            try:  # (the pose given: the user's camera is not read, nor moved)
                client.get_render(ASK_PX, ASK_PX, position=(0.0, 0.0, 2.0), wxyz=(1.0, 0.0, 0.0, 0.0), fov=1.0,
                                  timeout=WAIT_S)  # fmt: skip
            except Exception:  # noqa: BLE001 (closed, no capture, no answer in WAIT_S: this tab's wait is over)
                pass
        self._answer = token  # (one int written here, read by the session's loop)
        self._wake()

    def answered(self) -> bool:
        """True, once, when the newest wait's tabs have all answered: its run may play (the loop's call)."""
        if not self.held or self._answer != self.token:
            return False
        self.held = False
        return True
