"""The Objects folder over viser's websocket (no browser): add an object, drag its own handle into the
sphere, and the arm settles where the two-object static balance says; the limit of four objects, a bad
index and a non-finite drag refused; removing it leaves the one-object balance.

fig9 (docs/presets.md): X(0) = X_d, K_e = K_o = 400 N/m, r = 0.3 m, the LED 0.2 m along y. Alone it
holds the arm at dX = K_o (d − r) / (K_e + K_o) = (0, −0.05) m; with a second object 0.15 m along −x,
K_e dX = Σ_k K_o dX_o,k (eq. 9 at rest, eq. 8's springs), solved apart from the app in ``reference``.
"""

from __future__ import annotations

import asyncio
import math

import numpy as np

from vbic_demo.bench.sessions import free_port
from vbic_demo.bench.ws_client import HeadlessClient
from vbic_demo.web.panel import events as ev
from vbic_demo.web.panel.motion_modes import DRAG
from vbic_demo.web.server.server import DemoServer

import reference as ref
from polling import until
from tabs import read_until

LED = (0.0, 0.2)  # m from X(0) = X_d
DRAGGED_TO = (-0.15, 0.0)  # m from X(0): object 1, dragged into the sphere
SETTLE_S = 5.0  # s of simulated time after the drag (ζ ≈ 0.7, ω ≈ 5 rad/s: within 0.1 mm by then)
SLOW_S = 90.0  # s for one outcome on a loaded machine


async def _rest_after(tab, session, applied):
    """The newest sample SETTLE_S s of simulated time after the first for which ``applied(sample)`` holds
    (the worker has taken the change in: its command reaches it after the session's own copy)."""
    first = lambda: (s := session.last_sample) is not None and applied(s)  # noqa: E731
    assert await read_until(tab, first, SLOW_S)
    t0 = session.last_sample.t
    rest = lambda: (s := session.last_sample) is not None and s.t >= t0 + SETTLE_S  # noqa: E731
    assert await read_until(tab, rest, SLOW_S)
    return session.last_sample


def test_an_added_object_dragged_into_the_sphere_moves_the_arm_to_the_two_object_balance():
    srv = DemoServer(port=free_port(), preset="fig9")

    async def scenario():
        async with HeadlessClient(srv.port) as tab:
            assert await until(lambda: len(srv.sessions) == 1 and next(iter(srv.sessions.values())).last_sample, 30)
            session = next(iter(srv.sessions.values()))
            x0 = np.array(session.sim.x0_world)
            assert await read_until(tab, lambda: "Add object" in tab.controls, 30.0)
            await tab.set_control("Add object", True)
            assert await read_until(tab, lambda: len(session.sim.objects) == 1, SLOW_S)
            entry = session.objects.entries[0]
            assert entry.mode == DRAG and session.objects.chosen == 1
            start = np.array(session.sim.objects[0].motion.state(session.sim.t).position) - x0
            assert math.hypot(*start) > session.sim.params.virtual.r  # it starts outside the sphere

            await tab.drag("/object_gizmo/1", *(x0 + DRAGGED_TO))
            assert await read_until(
                tab, lambda: np.allclose(session.sim.objects[0].motion.target, x0 + DRAGGED_TO), SLOW_S
            )
            there = lambda s: len(s.objects) == 1 and np.allclose(s.objects[0].position, x0 + DRAGGED_TO, atol=1e-3)  # noqa: E731
            two = await _rest_after(tab, session, there)

            # the limit: two more, then a fifth object refused with a notice; nothing else changes
            for n in (2, 3):
                await tab.set_control("Add object", True)
                assert await read_until(tab, lambda n=n: len(session.sim.objects) == n, SLOW_S)
            await tab.set_control("Add object", True)
            assert await read_until(tab, lambda: any("at most 4 objects" in m for m in tab.notifications), SLOW_S)
            # a bad index (not from the page: its dropdown has only 1 … n) and a non-finite drag
            session.post(ev.ObjectRemoved(7))
            assert await read_until(tab, lambda: any("object 7" in m for m in tab.notifications), SLOW_S)
            await tab.drag("/object_gizmo/2", float("nan"), 0.0)
            await tab.read_for(0.5)
            targets = [o.motion.target for o in session.sim.objects]
            assert len(targets) == 3 and np.isfinite(targets).all()  # the boundary dropped it

            # remove objects 3 and 2 (chosen, then Remove object), then 1: the LED alone again
            for k in (3, 2, 1):
                await tab.set_control("Object", f"{k}: object {k}")
                assert await read_until(tab, lambda k=k: session.objects.chosen == k, SLOW_S)
                await tab.set_control("Remove object", True)
                assert await read_until(tab, lambda k=k: len(session.sim.objects) == k - 1, SLOW_S)
            alone = await _rest_after(tab, session, lambda s: s.objects == ())
        return x0, two, alone

    try:
        x0, two, alone = asyncio.run(scenario())
    finally:
        srv.close()
    expected = ref.several_static_balance((400.0, 400.0), (400.0, 400.0), 0.3, [LED, DRAGGED_TO], "sum")
    assert expected[0] > 0.02 and expected[1] < -0.02  # pushed off both objects: away from −x and from +y
    dx = np.array(two.x_ee_world) - x0
    np.testing.assert_allclose(dx, expected, atol=1e-3)  # m
    np.testing.assert_allclose(two.f_virtual, 400.0 * dx, atol=0.5)  # at rest, eq. 9: F_o = K_e dX (total)
    assert two.inside and two.objects[0].inside
    np.testing.assert_allclose(two.objects[0].position, x0 + DRAGGED_TO, atol=1e-4)
    # without it: the one-object balance K_o (d − r) / (K_e + K_o) along y
    np.testing.assert_allclose(np.array(alone.x_ee_world) - x0, (0.0, 400.0 * (0.2 - 0.3) / 800.0), atol=1e-3)
    assert alone.objects == ()
