"""Real contact beside the virtual sphere: the penalty force, the arm under it, the preset.

Every number here follows from the force law's definition, eq. 9 with F_ext = F_c, a static
balance, energy, or an independent 1-D integration of eq. 9 — never from the app's own output.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from vbic_demo.physics.contact import ContactLoad, contact_force, lightest_task_inertia, substeps_for
from vbic_demo.physics.plant import JointState, plant_step
from vbic_demo.physics.robot import Robot
from vbic_demo.run.simulation import Simulation
from vbic_demo.scenario.contact import ContactParams
from vbic_demo.scenario.objects import PathMotion, StepMotion
from vbic_demo.scenario.params import ControlParams, EndpointImpedance, VirtualImpedance

import reference as ref

K_C, C_C, RHO = 2.0e4, 50.0, 0.05
CONTACT = ContactParams(enabled=True, radius=RHO, stiffness=K_C, damping=C_C)
D2 = lambda a: np.diag([a, a])


@pytest.fixture(scope="module")
def planar4():
    return Robot("planar4")


def params(me=1.0, be=20.0, ke=100.0, mo=0.0, bo=0.0, ko=0.0, x_desired=(0.0, 0.0)) -> ControlParams:
    return ControlParams(
        EndpointImpedance(D2(me), D2(be), D2(ke), np.array(x_desired)), VirtualImpedance(0.3, D2(mo), D2(bo), D2(ko))
    )


# ----- the force law -----


def test_force_is_zero_apart_and_at_touch():
    for gap in (1e-3, 0.0):
        f = contact_force((0.0, 0.0), (3.0, 0.0), (RHO + gap, 0.0), (-3.0, 0.0), CONTACT)
        assert f.force == (0.0, 0.0)


def test_force_only_pushes_along_the_normal():
    """F_c = f n with n = (X − X_o)/|X − X_o| and f ≥ 0, for any approach or separation speed."""
    rng = np.random.default_rng(1)
    for _ in range(500):
        x, x_obj = rng.uniform(-0.04, 0.04, 2), rng.uniform(-0.04, 0.04, 2)
        xdot, xdot_obj = rng.uniform(-5, 5, 2), rng.uniform(-5, 5, 2)
        f = np.array(contact_force(tuple(x), tuple(xdot), tuple(x_obj), tuple(xdot_obj), CONTACT).force)
        n = (x - x_obj) / np.linalg.norm(x - x_obj)
        depth = RHO - np.linalg.norm(x - x_obj)
        assert abs(f[0] * n[1] - f[1] * n[0]) < 1e-9  # along n
        assert f @ n >= 0.0  # never pulls
        assert f @ n <= 2.0 * K_C * max(depth, 0.0) + 1e-9  # damping at most the spring force; 0 apart


def test_force_is_continuous_at_touch_and_linear_at_rest():
    """At rest f = k_c δ exactly; at 2 m/s approach f still → 0 as δ → 0 (no impulse at touch)."""
    for nominal in (1e-3, 1e-5, 1e-8):
        depth = RHO - (RHO - nominal)  # the penetration as floats give it
        at_rest = contact_force((0.0, 0.0), (0.0, 0.0), (RHO - depth, 0.0), (0.0, 0.0), CONTACT).force
        assert at_rest[0] == pytest.approx(-K_C * depth, rel=1e-12) and at_rest[1] == 0.0
        fast = contact_force((0.0, 0.0), (2.0, 0.0), (RHO - depth, 0.0), (0.0, 0.0), CONTACT).force
        assert 0.0 < -fast[0] <= 2.0 * K_C * depth * (1.0 + 1e-12)
    # deep enough that the damping is not limited: f = k_c δ + c_c δ̇
    deep = contact_force((0.0, 0.0), (0.5, 0.0), (RHO - 0.01, 0.0), (0.0, 0.0), CONTACT).force
    assert -deep[0] == pytest.approx(K_C * 0.01 + C_C * 0.5, rel=1e-12)


# ----- the arm in contact -----


def _settle(robot, ctrl, path, seconds):
    x0 = robot.tip_position(robot.q0)
    points = tuple((x0[0] + p[0], x0[1] + p[1]) for p in path)
    sim = Simulation(robot, ctrl, PathMotion(points, 0.1, loop=False), contact=CONTACT)
    for _ in range(int(seconds / sim.dt)):
        sample = sim.step()
    return sim, sample, x0


@pytest.mark.parametrize("ko", [0.0, 5.0])  # K_o (r − d)/(K_e + K_o) < ρ − d: still touching
def test_static_object_pushed_in_gives_the_static_balance(planar4, ko):
    """Object pushed in to d = 0.03 m ahead of X_d and held. Along x, with u the retreat:
    K_e u = k_c (ρ − d − u) + K_o (r − d − u)  ⇒  u = (k_c (ρ − d) + K_o (r − d)) / (K_e + k_c + K_o),
    and at rest the arm's impedance balances the measured contact force: K_e dX = F_c + F_o."""
    d, ke, r = 0.03, 100.0, 0.3
    sim, s, x0 = _settle(planar4, params(ke=ke, mo=0.0, bo=10.0, ko=ko), [(0.15, 0.0), (d, 0.0)], 4.0)
    u = (K_C * (RHO - d) + ko * (r - d)) / (ke + K_C + ko)
    dx = np.array(s.x_ee_world) - np.array(x0)
    assert dx[0] == pytest.approx(-u, abs=2e-6) and abs(dx[1]) < 1e-5
    assert s.f_contact[0] == pytest.approx(-K_C * (RHO - d - u), rel=1e-3)
    assert ke * dx[0] == pytest.approx(s.f_contact[0] + s.f_virtual[0], rel=1e-3)


def _bounce_energy(robot, damping, stiffness=K_C):
    """Free arm (τ = 0, no friction on planar4) thrown at 0.5 m/s at a fixed ball: its kinetic
    energy plus the contact's ½ k_c δ² before and after the bounce (conserved without damping)."""
    cp = ContactParams(enabled=True, radius=RHO, stiffness=stiffness, damping=damping)
    x0, jac = robot.tip_jacobian(robot.q0)
    ball = StepMotion((x0[0] + RHO + 0.01, x0[1]))
    state = JointState(robot.q0.copy(), np.linalg.pinv(jac) @ np.array([0.5, 0.0]))
    before = ref.kinetic_energy(*state, robot.name)
    touched, sub = False, 1
    for _ in range(200):
        x, jac = robot.tip_jacobian(state.q)
        mass = lightest_task_inertia(jac, np.linalg.inv(robot.mass_matrix(state.q)))  # τ = 0: the arm alone
        sub = max(sub, substeps_for(cp, mass, 0.001))
        load = ContactLoad(robot, ball, 0.0, cp)
        state = plant_step(robot, state, np.zeros(robot.nq), 0.001, sub, load=load)
        touched |= load.peak > 0.0
        if touched and load.peak == 0.0:
            break
    assert touched and load.peak == 0.0, "one complete bounce"
    return before, ref.kinetic_energy(*state, robot.name), sub


@pytest.mark.parametrize("stiffness", [K_C, 1.0e6])
def test_plant_conserves_energy_through_an_undamped_bounce(planar4, stiffness):
    """Substeps to ω h ≤ 0.01 keep a stiff bounce's energy to 0.5 % (1e6 N/m: tens of substeps)."""
    before, after, substeps = _bounce_energy(planar4, 0.0, stiffness)
    assert after == pytest.approx(before, rel=5e-3)
    assert substeps >= (4 if stiffness > 1e5 else 1)


def test_contact_damping_dissipates_over_a_bounce(planar4):
    before, after, _ = _bounce_energy(planar4, C_C)
    assert after < 0.95 * before


def _closed_loop_bounce(robot, damping):
    """Under eq. 9 with B_e = 0, X_d 0.1 m ahead, a fixed ball 0.17 m ahead: the end-point swings
    into it at ≈ 1 m/s. E = ½ M_e |Ẋ|² + ½ K_e |dX|² + ½ k_c δ² before and after the first bounce."""
    cp = ContactParams(enabled=True, radius=RHO, stiffness=K_C, damping=damping)
    x0 = robot.tip_position(robot.q0)
    ball = (x0[0] + 0.17, x0[1])
    sim = Simulation(robot, params(be=0.0, x_desired=(0.1, 0.0)), StepMotion(ball), contact=cp)
    x_d = sim.x_desired_world
    energies, forces = [], []
    for _ in range(400):
        sample = sim.step()
        dyn = robot.task_dynamics(*sim.joints)
        (x, y), (vx, vy) = dyn.x_ee_world, dyn.xdot_ee_world
        depth = max(0.0, RHO - math.hypot(x - ball[0], y - ball[1]))
        energies.append(
            0.5 * (vx * vx + vy * vy) + 50.0 * ((x - x_d[0]) ** 2 + (y - x_d[1]) ** 2) + 0.5 * K_C * depth**2
        )
        forces.append(tuple(sample.f_contact) != (0.0, 0.0))  # F_ext the force sensor measured
    on = np.nonzero(forces)[0]
    gaps = np.nonzero(np.diff(on) > 1)[0]
    end = on[gaps[0]] if len(gaps) else on[-1]  # last step of the first bounce
    assert not forces[end + 1], "the bounce is over"
    return energies[on[0] - 1], energies[end + 1]


@pytest.mark.parametrize("damping, gains", [(0.0, True), (5.0, True), (20.0, False), (C_C, False)])
def test_sampled_force_feedback_needs_contact_damping(planar4, damping, gains):
    """F_ext is sampled and held for dt, so on average it lags F_c by dt/2: a negative damping
    k_c dt/2 = 10 N s/m on the end-point eq. 9 makes as light as M_e. Undamped, a bounce gains
    about exp(2πζ) − 1 = 25 % (ζ = (k_c dt/2) / (2√(k_c M_e))); c_c = 5 N s/m (half of k_c dt/2)
    still gains; c_c = 20 N s/m (twice) and the preset's 50 N s/m dissipate: no gain over a bounce."""
    before, after = _closed_loop_bounce(planar4, damping)
    if gains:
        assert after > before
    else:
        assert after < 0.95 * before
    if damping == 0.0:
        zeta = (K_C * 0.001 / 2) / (2 * math.sqrt(K_C * 1.0))
        assert after / before == pytest.approx(math.exp(2 * math.pi * zeta), rel=0.1)


# ----- the contact preset -----


def _eq9_impact(sampled: bool, seconds=2.5, h=1e-5):
    """Eq. 9 along x integrated on its own (M_e ẍ + B_e ẋ + K_e x = F_c, X_d = X(0)) against the preset's
    ball: from 0.5 m ahead to X(0) and back at 0.5 m/s; ``sampled``: ẍ evaluated every 1 ms and held
    (F_ext sampled, as the controller sees it). Returns peak F_c, contact time (s), peak |x|."""
    me, be, ke = 1.0, 20.0, 100.0
    x = v = a = 0.0
    peak_f, contact_t, peak_x = 0.0, 0.0, 0.0
    per_sample = round(0.001 / h)
    for i in range(int(seconds / h)):
        s = (0.5 * i * h) % 1.0
        xo, vo = (0.5 - s, -0.5) if s < 0.5 else (s - 0.5, 0.5)
        depth = RHO - (xo - x)
        f = 0.0
        if depth > 0.0:
            spring = K_C * depth
            f = spring + min(spring, max(-spring, C_C * (v - vo)))  # δ̇ = ẋ − ẋ_o, pushing −x
        if not sampled or i % per_sample == 0:
            a = (-f - be * v - ke * x) / me
        v += a * h
        x += v * h
        peak_f, contact_t, peak_x = max(peak_f, f), contact_t + h * (f > 0.0), max(peak_x, abs(x))
    return peak_f, contact_t, peak_x


def _story(result):
    f = result.column("f_contact")
    x = result.column("x") - result.column("x")[0]
    dt = result.column("t")[1] - result.column("t")[0]
    return f.max(), dt * np.count_nonzero(f), np.abs(x).max()


def test_contact_preset_plain_impedance_is_eq9_on_contact(simulate):
    """Plain impedance: the arm's bump is eq. 9 with F_ext = F_c sampled at 1 ms, integrated on its
    own; and within a few % of continuous eq. 9 (the sampling's k_c dt/2 makes the bump a little harder)."""
    peak_f, contact_t, peak_x = _story(simulate("contact", case=0))
    ref_f, ref_t, ref_x = _eq9_impact(sampled=True)
    assert ref_f > 50.0  # about v √(k_c M_e) = 71 N: an impact
    assert peak_f == pytest.approx(ref_f, rel=0.025)
    assert contact_t == pytest.approx(ref_t, abs=0.003)
    assert peak_x == pytest.approx(ref_x, rel=0.02)
    continuous_f, _, continuous_x = _eq9_impact(sampled=False)
    assert peak_f == pytest.approx(continuous_f, rel=0.06) and peak_x == pytest.approx(continuous_x, rel=0.02)


@pytest.mark.parametrize("case", [1, 2])
def test_contact_preset_virtual_sphere_avoids_the_bump(simulate, case):
    plain = _story(simulate("contact", case=0))[0]
    peak_f, _, peak_x = _story(simulate("contact", case=case))
    assert peak_f <= 0.1 * plain
    assert peak_x > 0.05  # it gave way further than the 5 cm shove, and before contact


def test_csv_has_f_contact_zero_when_off(simulate):
    off = simulate("fig5", duration=0.05)
    assert "f_contact" in off.columns and not off.column("f_contact").any()


# ----- bad input -----


@pytest.mark.parametrize(
    "setting, key",
    [
        ("contact.stiffness=-1", "contact.stiffness"),
        ("contact.radius=0", "contact.radius"),
        ("contact.damping=-5", "contact.damping"),
        ("contact.stiff=3", "contact.stiff"),
    ],
)
def test_bad_contact_input_is_one_line_exit_2(tmp_path, capsys, setting, key):
    from vbic_demo.cli import main

    assert main(["run", "contact", "--set", setting, "--out", str(tmp_path / "x.csv")]) == 2
    stderr = capsys.readouterr().err
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and key in lines[0], stderr
    assert not (tmp_path / "x.csv").exists()


def test_bad_contact_values_refused_by_the_params():
    with pytest.raises(Exception, match="contact.stiffness"):
        ContactParams(enabled=True, radius=RHO, stiffness=-1.0, damping=C_C)
    with pytest.raises(Exception, match="contact.radius"):
        ContactParams(enabled=True, radius=0.0, stiffness=K_C, damping=C_C)


def test_contact_figure_shows_the_bump_per_case(simulate):
    """The preset's figure (its [[panel]]s): |F_c|(t) per case then x(t); the plain case's panel peaks at
    eq. 9's sampled impact force, the virtual-sphere cases stay at or near zero."""
    from vbic_demo.run.figure_data import figure_from_runs
    from vbic_demo.scenario import preset

    results = [simulate("contact", case=i) for i in range(3)]
    run = figure_from_runs(preset.load("contact"), results)
    assert [p.kind for p in run.panels] == ["contact", "time"]
    force = [line.y for line in run.panels[0].lines if line.role == "case"]
    assert len(force) == 3 and force[0].max() == pytest.approx(_eq9_impact(sampled=True)[0], rel=0.025)
    assert max(force[1].max(), force[2].max()) <= 0.1 * force[0].max()
