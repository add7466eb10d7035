"""A drag that arrives after a switch to an arm of another dimension (the planar arm's 2-D LED, the
Panda's 3-D one) is dropped at the session: no physics worker hears of it, none dies, the tab goes on.

Found by trying the app as a hostile client: switching Fig. 4 ↔ Panda and dragging at once, 5 rounds,
killed a physics worker (a 3-D target in a 2-D LED's filter: ValueError in its wake-up) and with it
every tab pinned to that worker."""

from __future__ import annotations

import asyncio
from pathlib import Path

from vbic_demo.bench.ws_client import HeadlessClient
from vbic_demo.web.live import physics_link

from tabs import read_until

FRAMES = 5  # frames the tab must get after the switches


def test_switching_between_planar_and_3d_arms_while_dragging_leaves_every_worker_alive(serve, capfd):
    srv = serve("fig4")

    async def main():
        async with HeadlessClient(srv.port) as tab:
            options: dict = {}

            def note(m):
                if m["type"] == "GuiDropdownMessage" and m["props"].get("label") == "Preset":
                    options.setdefault("titles", m["props"]["options"])

            tab.on_message.append(note)
            while "titles" not in options or not tab.owner:
                await tab.read_for(0.2)
            planar = next(t for t in options["titles"] if t.startswith("Fig. 4"))
            spatial = next(t for t in options["titles"] if t.startswith("Panda"))
            for i in range(6):
                await tab.set_control("Preset", spatial if i % 2 == 0 else planar)
                for x in (0.30, 0.31, 0.32):  # before the new scene: the drags come from the old one
                    await tab.send(
                        {
                            "type": "TransformControlsUpdateMessage",
                            "name": "/led_gizmo",
                            "wxyz": [1.0, 0.0, 0.0, 0.0],
                            "position": [x, 0.1, 0.05],
                            "owner": tab.owner,
                        }
                    )
                await tab.read_for(0.5)
            # the tab goes on: its frames keep coming (however slowly a loaded machine sends them; a tab
            # whose worker died gets none, and the deadline only ends a hang)
            before = tab.frames
            await read_until(tab, lambda: tab.frames >= before + FRAMES, timeout=120.0)
            return tab.frames - before

    frames = asyncio.run(main())
    assert all(_running(pid) for pid in physics_link.pool().pids()), "a physics worker died"
    assert frames >= FRAMES, f"the tab got {frames} frames after the switches, then none for 120 s"
    err = capfd.readouterr().err
    assert "physics worker" not in err, err[-2000:]


def _running(pid: int) -> bool:
    """Process ``pid`` exists and has not exited (a dead child is a zombie until reaped: state Z)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rpartition(")")[2].split()[0] not in ("Z", "X")
