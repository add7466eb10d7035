"""The Whole arm folder and link spheres in the web app, over viser's websocket (no browser).

Dragging the LED onto the elbow (joint 3) of the whole-arm preset must push the elbow away
(the link spheres act), draw the sphere it is in orange with a force arrow, show the clearance,
and leave the end-point on X_d ("nullspace" priority); the folder's controls reach the controller.
"""

from __future__ import annotations

import asyncio

import numpy as np

from vbic_demo.bench.sessions import free_port
from vbic_demo.bench.ws_client import HeadlessClient
from vbic_demo.web.panel import whole_arm_panel
from vbic_demo.web.server.server import DemoServer

import reference as ref
from polling import until
from tabs import read_until


def elbow(q) -> np.ndarray:
    """Joint 3's position (the end of link 2), from the reference kinematics."""
    return ref._frames(q, ref.ROBOTS["planar4"]["L"])[1][2]


def test_dragging_the_led_onto_the_elbow_pushes_it_away_and_the_hand_stays():
    srv = DemoServer(port=free_port(), preset="whole-arm")

    async def scenario():
        async with HeadlessClient(srv.port) as tab:
            assert await until(lambda: len(srv.sessions) == 1 and next(iter(srv.sessions.values())).last_sample, 10.0)
            session = next(iter(srv.sessions.values()))
            learnt = lambda: tab.owner and {"Priority", "Link spheres on"} <= set(tab.controls)  # noqa: E731
            assert await read_until(tab, learnt, 20.0)  # the tab has the folder's controls and the gizmo
            assert session.sim.params.whole_arm.enabled and session.sim.params.whole_arm.priority == "nullspace"
            start = elbow(session.case.q0)
            await tab.drag("/led_gizmo", *start)  # the LED right onto the elbow

            def on_elbow():  # the newest sample, once it has the LED on the elbow
                s = session.last_sample
                return s if s is not None and np.linalg.norm(np.array(s.x_obj_world) - start) < 0.01 else None

            assert await read_until(tab, on_elbow, 20.0)
            t_on = on_elbow().t
            assert await read_until(tab, lambda: (s := on_elbow()) is not None and s.t >= t_on + 3.0, 30.0)  # 3 s
            assert np.linalg.norm(np.array(session.last_sample.x_obj_world) - start) < 0.01
            sample, nodes = session.last_sample, session.link_spheres
            drawn = (list(nodes.inside), nodes.arrows.visible)  # what the frame showed (the nodes change later)
            status = session.gui.status.content
            # the folder's controls reach the controller
            await tab.set_control("Priority", "sum")
            assert await until(lambda: session.sim.params.whole_arm.priority == "sum", 10.0)
            await tab.set_control("Link spheres on", False)
            assert await until(lambda: not session.sim.params.whole_arm.enabled, 10.0)
            hidden = await read_until(tab, lambda: not any(nodes.shown), 10.0)
        return sample, drawn, status, hidden, np.array(session.sim.x_desired_world), start

    try:
        sample, (orange, arrows), status, hidden, x_d, start = asyncio.run(scenario())
    finally:
        srv.close()
    assert np.linalg.norm(elbow(sample.q) - np.array(sample.x_obj_world)) > 0.05  # m: the elbow gave way
    assert np.hypot(*(np.array(sample.x_ee_world) - x_d)) < 0.001  # the hand holds X_d (eq. 9)
    assert any(sample.links.inside) and any(orange) and arrows  # the sphere drawn orange, with F_k's arrow
    assert "clearance LED ↔ links" in status
    assert hidden  # link spheres off: none drawn


def test_the_note_tells_the_null_space_room_of_each_robot():
    class Note:
        content = ""

    from vbic_demo.scenario.whole_arm import WholeArm

    panel = whole_arm_panel.WholeArmGui({}, Note())
    whole_arm_panel.show_note(panel, "kobelco3", WholeArm(enabled=True, points=("joint2",)))
    assert "1 dof of null space" in panel.note.content
    whole_arm_panel.show_note(panel, "planar4", WholeArm(enabled=True, points=("joint2",)))
    assert "2 dof of null space" in panel.note.content
