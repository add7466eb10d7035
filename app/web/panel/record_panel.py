"""The panel's *Record* folder: record the next N s of this tab's 3-D scene as a page that plays offline.

A slider (N from 2 to 30 s), a button that posts ``RecordPressed`` with this tab's client and N, and a
line saying how the recording goes (``session/tab_recording.py`` does the rest).
"""

from __future__ import annotations

from dataclasses import dataclass

import viser

from . import events as ev

__all__ = ["MAX_SECONDS", "MIN_SECONDS", "RecordHandles", "build_record_folder"]

MIN_SECONDS, MAX_SECONDS = 2.0, 30.0  # the Record slider's range, s: a motion seen whole, a page that stays small


@dataclass
class RecordHandles:
    seconds: viser.GuiSliderHandle
    button: viser.GuiButtonHandle
    status: viser.GuiMarkdownHandle


def build_record_folder(gui: viser.GuiApi, post: ev.Post) -> RecordHandles:
    with gui.add_folder("Record", expand_by_default=False):
        seconds = gui.add_slider("Record seconds", MIN_SECONDS, MAX_SECONDS, 1.0, 10.0)
        button = gui.add_button(
            "Record",
            icon=viser.Icon.VIDEO,
            hint="The next N s of this tab's 3-D scene, downloaded as one .html page that plays with no server",
        )
        status = gui.add_markdown("")
    button.on_click(lambda e: post(ev.RecordPressed(e.client, float(seconds.value))))
    return RecordHandles(seconds, button, status)
