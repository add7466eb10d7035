"""Single step on a paused run: the frame that draws the stepped scene carries the status line with the
new t, in the same websocket message (one snapshot: what the scene shows and what the status says).

The status line refreshes on its own every 0.25 s (every 2.5 s while the server thins its frames): a
step's new clock used to wait for that refresh, after the frame that had moved the LED. Fig. 4's LED
oscillates (period 2 s, amplitude 0.3 m), so each control period moves it: its position is the mark of
the frame that shows the step. Nothing here is timed: the order of the messages is what is read.
"""

from __future__ import annotations

import asyncio
import re

from polling import until
from tabs import close, only_session, open_tab, read_until

STEP = "Single step (1 control period)"
STEPS = 3  # steps pressed: at the LED's turning point one period moves it ~1e-7 m, three ~1e-5 m
CLOCK = re.compile(r"^t = +([0-9.]+) s · (\w+)")


def test_a_single_step_shows_its_new_clock_in_the_frame_that_draws_it(serve):
    srv = serve("fig4")

    async def scenario():
        tab = await open_tab(srv)
        session = await only_session(srv)
        seen: list[tuple[int, str, object]] = []  # (websocket message number, "status" | "led", what)

        def observe(message: dict) -> None:
            kind = message["type"]
            text = message.get("updates", {}).get("_markdown") if kind == "GuiUpdateMessage" else None
            if isinstance(text, str) and (clock := CLOCK.match(text)):
                seen.append((tab.frames, "status", (clock.group(1), clock.group(2))))
            if kind == "SetPositionMessage" and message["name"] == "/led":
                seen.append((tab.frames, "led", tuple(message["position"])))

        tab.on_message.append(observe)
        assert await until(lambda: session.last_sample is not None, 60), "the run never stepped"
        await tab.set_control("Pause", True)

        def paused_at_t(after: float = -1.0) -> bool:
            """Paused, past ``after``, and the status has said so at the session's t."""
            t = session.sim.t
            said = any(k == "status" and what == (f"{t:.3f}", "paused") for _, k, what in seen)
            return not session.pacing.playing and t > after and said

        assert await read_until(tab, paused_at_t), "the status never said paused"
        checked = 0
        for _ in range(STEPS):
            before, start = session.sim.t, len(seen)
            last_led = next((what for _, k, what in reversed(seen) if k == "led"), None)
            await tab.set_control(STEP, True)
            assert await read_until(tab, lambda b=before: paused_at_t(b)), "the status never showed the step"
            new = seen[start:]
            status_at = next(n for n, k, what in new if k == "status" and what == (f"{session.sim.t:.3f}", "paused"))
            moved = [n for n, k, what in new if k == "led" and what != last_led]
            if moved:
                checked += 1
                assert moved[0] == status_at, (
                    f"the LED moved in message {moved[0]}, the status said t = {session.sim.t:.3f} s in {status_at}"
                )
        assert checked, "no step moved the LED"
        await close(tab)

    asyncio.run(scenario())
