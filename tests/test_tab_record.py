"""The app's *Record*: a tab asks for the next 2 s of its scene and gets, as a download, a player page whose
recording turns its arm's URDF links and lasts the 2 s it asked for; another tab, on another preset (another
robot), goes on receiving its frames while the first records (its LED keeps moving: the frame rate it
keeps is the bench's "record under load" line), gets no download, and none of its nodes is in the first
tab's recording (only that tab's scene)."""

from __future__ import annotations

import asyncio
import math
import time
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from vbic_demo.scenario.resources import robot

import recordings
from polling import deadline
from tabs import close, tab_and_session

SECONDS = 2.0


def _links(name: str) -> list[str]:
    return [j.find("child").get("link") for j in ET.parse(robot(name).urdf).getroot().iter("joint")]


def _downloads(tab) -> dict:
    """The tab's file downloads as they arrive: transfer id → {"name", "size", "parts": {index: bytes}}."""
    got: dict = {}

    def observe(m: dict) -> None:
        if m["type"] == "FileTransferStartDownload":
            got[m["transfer_uuid"]] = {"name": m["filename"], "size": m["size_bytes"], "parts": {}}
        elif m["type"] == "FileTransferPart" and m["transfer_uuid"] in got:
            got[m["transfer_uuid"]]["parts"][m["part_index"]] = m["content"]

    tab.on_message.append(observe)
    return got


def _complete(downloads: dict) -> bool:
    return any(sum(map(len, d["parts"].values())) >= d["size"] for d in downloads.values())


def test_record_downloads_this_tabs_next_seconds_and_leaves_the_other_tab_alone(serve):
    srv = serve("fig4")

    async def both(a, b, until, what: str, timeout: float) -> None:
        end = deadline(timeout)
        while not until():
            await asyncio.gather(a.read_for(0.05), b.read_for(0.05))
            assert time.perf_counter() < end, f"timed out waiting for {what}"

    async def scenario():
        a, _ = await tab_and_session(srv, labels=("Record seconds", "Record"))
        b, _ = await tab_and_session(srv, labels=("Record seconds", "Preset"))
        await b.set_control("Preset", "Panda: an LED oscillating through the sphere along z")
        turned_b: list[str] = []
        b.on_message.append(lambda m: m["type"] == "SetOrientationMessage" and turned_b.append(m["name"]))
        led_b: list[int] = []  # tab B's frames that moved its LED (it oscillates: every frame moves it)
        b.on_message.append(lambda m: m["type"] == "SetPositionMessage" and m["name"] == "/led" and led_b.append(1))
        first_link = f"/{_links('planar4')[0]}"
        turned_a: list[str] = []  # (a frame sends a link's turn only when it changed)
        a.on_message.append(lambda m: m["type"] == "SetOrientationMessage" and turned_a.append(m["name"]))
        got_a, got_b = _downloads(a), _downloads(b)
        await both(a, b, lambda: any("panda_link" in n for n in turned_b), "tab B's Panda to move", 60.0)
        await a.set_control("Record seconds", SECONDS)
        # press while tab A's arm gives way: it stands still for ~0.9 s of each 2 s period of Fig. 4 (the LED
        # outside the sphere), and on a loaded machine the tab's 2 s can hold less simulated time than that
        turning = len(turned_a)
        moving = lambda: sum(n.endswith(first_link) for n in turned_a[turning:]) >= 2  # noqa: E731
        await both(a, b, moving, "tab A's arm to turn", 60.0)
        await a.set_control("Record", True)
        b_from = len(led_b)
        await both(a, b, lambda: _complete(got_a), "tab A's download", 120.0)
        await asyncio.gather(close(a), close(b))
        return got_a, got_b, len(led_b) - b_from

    got_a, got_b, b_moved = asyncio.run(scenario())
    (download,) = got_a.values()
    assert download["name"] == "fig4-recording.html"
    page = b"".join(download["parts"][k] for k in sorted(download["parts"])).decode()
    data = recordings.read(recordings.embedded(page))
    # the 2 s asked for, from the press on, each frame shown as long as the tab showed it
    assert data["durationSeconds"] == pytest.approx(SECONDS, abs=1e-3)
    turns = recordings.by_node(data, "SetOrientationMessage")
    for link in _links("planar4")[:4]:
        (node,) = [n for n in turns if n.endswith(f"/{link}")]
        angles = [2.0 * math.atan2(m["wxyz"][3], m["wxyz"][0]) for _, m in turns[node]]
        assert np.ptp(angles) > 1e-3, f"{link} does not turn in the recording"
    # only this tab's scene: no node of tab B's Panda is in it; B went on drawing and got no file
    names = {m["name"] for _, m in data["messages"] if "name" in m}
    assert not any("panda" in n for n in names)
    assert got_b == {}
    # tab B's frames went on moving its LED while A recorded and its page was made (how many it got then is a
    # rate: the bench's "record under load" line measures it)
    assert b_moved >= 2, f"tab B got {b_moved} frames moving its LED while tab A recorded"
