"""A new arm's run is held until its tabs have drawn it (``scene_wait``): the tabs are asked for a render
only after the session drew the new scene's first frame and ticked again, and the run plays once every tab
has answered. A held run's scene is still after that first frame (nothing moves at t = 0), so the ticks
that draw nothing new must count: else the run waited the whole WAIT_S (the other tab's Record test saw
its Panda at t = 0 for 3 s)."""

from __future__ import annotations

import threading

from vbic_demo.web.session.scene_wait import FRAMES_FIRST, SceneWait

from polling import wait_until


class Tab:
    """A tab that answers a render request at once (as a page that has drawn everything queued before it)."""

    def __init__(self) -> None:
        self.asked = threading.Event()

    def get_render(self, *args, **kwargs):
        self.asked.set()
        return b""


def test_a_still_scene_after_its_first_frame_is_asked_for_and_plays():
    woke = threading.Event()
    wait, tab = SceneWait(woke.set), Tab()
    assert wait.hold([tab]) and wait.held
    for _ in range(5):  # ticks before the new scene's first frame is drawn do not count
        wait.drawn(False)
    assert not tab.asked.wait(0.2) and not wait.answered()
    wait.drawn(True)  # the first frame of the new scene
    for _ in range(FRAMES_FIRST - 1):
        wait.drawn(False)  # then the scene is still: ticks that draw nothing
    wait_until(tab.asked.is_set, 10, "the render request to the tab")
    wait_until(woke.is_set, 10, "the session woken by the answer")
    assert wait.answered() and not wait.held
    assert not wait.answered()  # (once)


def test_no_tab_holds_nothing_and_a_newer_hold_cancels_the_older():
    wait = SceneWait(lambda: None)
    assert not wait.hold([])  # nothing to wait for: the run is not held
    first = Tab()
    wait.hold([first])
    second = Tab()
    wait.hold([second])  # a newer switch: the older wait's thread leaves without asking
    wait.drawn(True)
    for _ in range(FRAMES_FIRST):
        wait.drawn(False)
    wait_until(second.asked.is_set, 10, "the newer wait's request")
    wait_until(wait.answered, 10, "the newer wait answered")
    assert not first.asked.is_set()
