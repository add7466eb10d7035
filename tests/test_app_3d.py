"""A 3-D preset in the app over viser's websocket protocol (a headless tab): the panel takes
3-vectors (z sliders, R(phi)'s axis), a drag moves the LED in x, y and z inside the world box its
handle declares, and what is planar only cannot be switched on from the page."""

from __future__ import annotations

import asyncio
import math

import numpy as np
import pytest

from polling import until
from tabs import close, led_target, read_until, tab_and_session

pytestmark = pytest.mark.xdist_group("app_3d")  # one process: the module's server starts once

LABELS = ("K_o z (N/m)", "R(phi) axis", "Eq. 8 kinematics", "K_n (N m/rad)")


@pytest.fixture(scope="module")
def server(serve_module):
    return serve_module("panda_side")


def _scenario(server, steps):
    """Open a tab, run ``steps(tab, session)`` (a coroutine), close the tab; its result."""

    async def go():
        tab, session = await tab_and_session(server, LABELS, timeout=60.0)
        try:
            return await steps(tab, session)
        finally:
            await close(tab)

    return asyncio.run(go())


def test_the_panel_takes_3_vectors_and_the_axis_of_r_phi(server):
    async def steps(tab, session):
        await tab.set_control("Anisotropic (axes apart)", True)
        await tab.set_control("K_o z (N/m)", 300.0)
        await until(lambda: session.sim.params.virtual.K[2, 2] == 300.0, 30)
        await tab.set_control("R(phi) axis", [0.0, 2.0 / 2.0, 0.0])
        await tab.set_control("phi (deg)", 90.0)
        await until(lambda: session.sim.params.virtual.phi_deg == 90.0, 30)
        virtual = session.sim.params.virtual
        await tab.set_control("R(phi) axis", [0.0, 0.0, 0.0])  # no axis: refused, the previous one stays
        await read_until(tab, lambda: tab.notifications, 30)
        return virtual, session.sim.params.virtual, list(tab.notifications)

    virtual, after, notes = _scenario(server, steps)
    assert np.allclose(np.diag(virtual.K), (100.0, 100.0, 300.0))  # panda_side's K_o = 100 on x, y
    # R(90 deg) about +y: x -> -z, z -> x (Rodrigues; a right-handed turn about y)
    assert np.allclose(virtual.rotation, [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]], atol=1e-12)
    assert np.allclose(after.axis, (0.0, 1.0, 0.0))
    assert len(notes) == 1 and "virtual.axis" in notes[0]


def test_a_drag_moves_the_led_in_3d_within_the_handles_box(server):
    async def steps(tab, session):
        x0 = np.array(session.sim.x0_world)
        goal = x0 + (0.05, -0.1, 0.25)
        await tab.drag("/led_gizmo", *goal)
        await until(lambda: led_target(session) is not None, 30)
        await until(lambda: np.allclose(led_target(session), goal), 30)
        (_, _, (lo, hi)) = session.scene.gizmo.translation_limits
        await tab.drag("/led_gizmo", goal[0], goal[1], hi + 1.0)  # above the box
        await read_until(tab, lambda: tab.notifications, 30)
        await tab.read_for(1.1)  # (one notification per control per second)
        await tab.drag("/led_gizmo", goal[0], goal[1], math.nan)
        await read_until(tab, lambda: len(tab.notifications) > 1, 30)
        return goal, led_target(session), list(tab.notifications), session.robot.reach, (lo, hi)

    goal, target, notes, reach, (lo, hi) = _scenario(server, steps)
    assert np.allclose(target, goal)  # the refused drags left it where the good one put it
    assert lo < 0.0 < 1.5 * reach < hi  # the box reaches beyond the arm, above and below its base
    assert len(notes) == 2 and "z = " in notes[0] and "outside" in notes[0] and "not a finite" in notes[1]


def test_planar_only_controls_take_nothing_for_a_3d_robot(server):
    async def steps(tab, session):
        for label, value in (("Eq. 8 kinematics", "exact"), ("Eq. 10 injection", "literal")):
            await tab.set_control(label, value)
        await read_until(tab, lambda: len(tab.notifications) >= 2, 30)
        return session.sim.params.virtual, list(tab.notifications)

    virtual, notes = _scenario(server, steps)
    assert (virtual.kinematics, virtual.injection) == ("constant_a", "eq9")
    assert len(notes) == 2 and all("disabled" in n for n in notes)


def test_the_vision_sensor_folder_sets_a_noisy_3d_sensor(server):
    # panda_side: the LED comes in along y; ±3 mm of noise from the folder, on each of x, y, z
    async def steps(tab, session):
        await tab.set_control("noise (m, +-)", 0.003)
        noisy = lambda: getattr(session.sim.sensor, "spec", None) is not None  # noqa: E731
        assert await read_until(tab, noisy, 60)
        t0, errors = session.sim.t, []

        def gathered():
            s = session.last_sample
            if s is not None and s.t > t0 + 0.1 and (not errors or s.t != errors[-1][0]):
                errors.append((s.t, np.subtract(s.x_obj_seen_world, s.x_obj_world)))
            return len(errors) >= 20

        assert await read_until(tab, gathered, 90)
        return session.sim.sensor.spec.noise, np.array([e for _, e in errors]), list(tab.notifications)

    noise, errors, notes = _scenario(server, steps)
    assert noise == 0.003 and not notes
    assert errors.shape[1] == 3 and np.max(np.abs(errors)) <= 0.003 + 1e-12
    assert (np.abs(errors) > 0.0).any(axis=0).all()  # noise on every axis (z too): the 3-D sensor in force


def test_the_vision_sensor_folder_runs_a_late_relative_camera_on_the_panda(server):
    # measures = "relative", 20 ms late: the law reads X_r, Ẋ_r, Ẍ_r as measured on all three axes (the
    # pure step); the session keeps stepping, says nothing, and shows where it believes the LED is
    async def steps(tab, session):
        await tab.set_control("latency (s)", 0.02)
        await tab.set_control("measures", "relative")
        relative = lambda: getattr(getattr(session.sim.sensor, "spec", None), "measures", None) == "relative"  # noqa: E731
        assert await read_until(tab, relative, 60)
        t0 = session.sim.t
        assert await read_until(tab, lambda: session.last_sample is not None and session.last_sample.t > t0 + 0.3, 90)
        s = session.last_sample
        return session.sim.sensor.spec, np.subtract(s.x_obj_seen_world, s.x_obj_world), list(tab.notifications)

    spec, error, notes = _scenario(server, steps)
    assert (spec.measures, spec.latency) == ("relative", 0.02) and not notes
    assert error.shape == (3,) and np.isfinite(error).all()


def test_switching_between_3d_and_planar_presets(server):
    """panda_z's LED oscillates along z as the preset says (its 3-D direction survives the panel's
    motion controls: X_o − X(0) = (0, 0, −0.25 + 0.2 sin(2π t/2 − π/2)) m); then a planar preset
    draws and steps in 2-D (nothing of the 3-D one left over), and back."""

    async def steps(tab, session):
        seen = []
        for title in ("Panda: an LED oscillating", "Fig. 4", "Panda: an LED approaching"):
            title = next(t for t in session.titles if t.startswith(title))
            old = session.sim
            await tab.set_control("Preset", title)

            def loaded(title=title, old=old):  # a sample of the new simulation (the loop loads in one tick)
                s = session.last_sample
                new = session.sim is not old and session.preset_file.base.title == title
                return new and s is not None and len(s.x_ee_world) == session.dim and s.t > 0.3

            await until(loaded, 60)
            s = session.last_sample
            seen.append((session.dim, session.gui.motion.dropdown.options, s, np.array(session.sim.x0_world)))
        return seen, session.error, list(tab.notifications)

    seen, error, notes = _scenario(server, steps)
    (dim_z, modes_z, s_z, x0_z), (dim_4, modes_4, s_4, _), (dim_s, _, s_s, _) = seen
    assert (dim_z, dim_4, dim_s) == (3, 2, 3) and error is None and not notes
    assert tuple(modes_z) == ("drag", "oscillate") and len(modes_4) > 2  # a 3-D LED: dragged or its own motion
    expected = (0.0, 0.0, -0.25 + 0.2 * math.sin(math.pi * s_z.t - math.pi / 2))
    assert np.allclose(np.array(s_z.x_obj_world) - x0_z, expected, atol=1e-9)
    assert len(s_4.x_ee_world) == 2 and len(s_s.x_ee_world) == 3
