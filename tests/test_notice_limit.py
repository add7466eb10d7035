"""Refused inputs are named to the tab at most once per control per second, the limit held per tab: a client
inventing a new handle name per message gets a bounded number of notices and leaves no table behind.

Counts notices and the limiter's entries (what the tab is shown, what the server holds), never a rate.
"""

from __future__ import annotations

import asyncio
import math
import time

import pytest

from vbic_demo.web.server.notices import MAX_ENTRIES, NOTICE_BURST, NOTICES_PER_S, Notices

from polling import until
from tabs import close, read_until, tab_and_session

DRAGS = 20_000  # malformed drags, each naming a handle of its own (1,500 times MAX_ENTRIES)


class Clock:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def test_one_notice_per_control_per_second_and_a_bounded_budget_per_tab():
    clock = Clock()
    notices = Notices(clock=clock)
    assert notices.tell(1, "K_o") and not notices.tell(1, "K_o")  # once per control ...
    clock.now = 0.999
    assert not notices.tell(1, "K_o")
    clock.now = 1.0
    assert notices.tell(1, "K_o")  # ... per second
    made_up = [notices.tell(1, f"drag of /x{i}") for i in range(1000)]  # names a client made up
    # the tab's budget, whatever the names: NOTICE_BURST at once (1 s refilled the one spent at 0 s)
    assert sum(made_up) == NOTICE_BURST - 1
    assert notices.size() == NOTICE_BURST  # ("K_o" told at 0 s is no longer held at 1 s: told again)
    assert notices.tell(2, "K_o")  # another tab has its own budget
    clock.now = 11.0  # 10 s later: 30 refilled, but a burst is at most NOTICE_BURST
    assert sum(notices.tell(1, f"drag of /y{i}") for i in range(1000)) == NOTICE_BURST
    assert notices.size() <= MAX_ENTRIES + 1
    clock.now = 12.0  # one second on: NOTICES_PER_S more
    assert sum(notices.tell(1, f"drag of /z{i}") for i in range(1000)) == NOTICES_PER_S
    notices.forget(1)
    notices.forget(2)
    assert notices.size() == 0


@pytest.fixture(scope="module")
def server(serve_module):
    return serve_module("fig4")


def test_twenty_thousand_made_up_drags_get_a_few_notices_and_leave_nothing(server):
    async def scenario():
        tab, session = await tab_and_session(server, ("Reset to preset",))
        gate, sizes = server.gate, []
        start = time.perf_counter()
        for i in range(DRAGS):
            await tab.send(
                {
                    "type": "TransformControlsUpdateMessage",
                    "name": f"/made-up-{i}",
                    "wxyz": [1.0, 0.0, 0.0, 0.0],
                    "position": "not a position",
                    "owner": tab.owner,
                }
            )
            if i % 2000 == 0:
                await tab.read_for(0.001)
                sizes.append(gate.notices.size())
        # every drag checked: a good value sent after them comes back (messages are read in order)
        await tab.set_control("K_o (N/m)", 123.0)
        assert await read_until(tab, lambda: session.sim.params.virtual.K[0, 0] == 123.0, 120), "the flood was not read"
        await tab.read_for(0.5)
        elapsed = time.perf_counter() - start
        notes, alive, error = list(tab.notifications), session.alive, session.error
        held_open = gate.notices.size()
        await close(tab)
        left = await until(lambda: gate.notices.size() == 0, 20)
        return notes, sizes, held_open, left, elapsed, alive, error

    notes, sizes, held_open, left, elapsed, alive, error = asyncio.run(scenario())
    bound = NOTICE_BURST + math.ceil(NOTICES_PER_S * elapsed)  # the budget's bound over the flood
    print(f"\n{DRAGS} made-up drags in {elapsed:.1f} s: {len(notes)} notices (bound {bound}); table {max(sizes)}")
    assert 1 <= len(notes) <= bound, notes[:5]
    assert all("drag:" in n and "made-up" not in n for n in notes), notes[:3]  # no name the client made up
    assert max(sizes + [held_open]) <= MAX_ENTRIES  # the limiter's table stays bounded ...
    assert left, "the closed tab's entries stayed"  # ... and goes with the tab
    assert alive and error is None
