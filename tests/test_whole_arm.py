"""Whole-arm link spheres (the paper's ref. [15]) against independent planar-arm formulas.

Everything the app computes is checked with ``reference`` (closed-form M, Lagrange h, the
tip and joint positions of a planar serial arm) and finite differences:

- (I − Jᵀ J̄ᵀ) leaves the end-point alone: J J̄ = I, J M⁻¹ (I − Jᵀ J̄ᵀ) = 0 at random postures;
- "nullspace": with the object in link spheres only, Ẍ = eq. 9's at every step (round-off);
- "sum": Ẍ − eq. 9's = J M⁻¹ Σ J_kᵀ F_k, F_k = B (Ẋ_o − Ṗ_k) + K dX_o,k (eqs. 6-8);
- B > 0, static object: the arm comes to rest;
- the ``whole-arm`` preset's story; the ``clearance`` column; bad input → one line, exit 2.
"""

from __future__ import annotations

import tomllib

import numpy as np
import pinocchio as pin
import pytest

from vbic_demo import cli
from vbic_demo.physics.controller import operational_inertia
from vbic_demo.run import simulation
from vbic_demo.run.factory import build_simulation
from vbic_demo.scenario import preset, resources
from vbic_demo.scenario.resources import presets_dir

import reference as ref

L4 = np.array(ref.ROBOTS["planar4"]["L"])
ELBOW = np.array([-0.683 + 0.05, 0.283 + 0.03])  # m from X(0): inside joint 3's sphere, 0.6 m from X(0)


def positions(q, link, fraction, lengths=L4):
    """Point ``fraction`` along link ``link`` (1-based): p_link + fraction L u_link (reference frames)."""
    u, joints, _ = ref._frames(q, lengths)
    return joints[link - 1] + fraction * lengths[link - 1] * u[link - 1]


def jacobian(fn, q, eps=1e-6):
    return np.stack([(fn(q + e) - fn(q - e)) / (2 * eps) for e in np.eye(len(q)) * eps], axis=1)


def tip_acceleration(q, v, a, lengths=L4):
    """Ẍ = Σ L_k (φ̈_k u_k⊥ − φ̇_k² u_k), φ_k = θ_1 + … + θ_k."""
    phi, w, alpha = np.cumsum(q), np.cumsum(v), np.cumsum(a)
    u = np.stack([np.cos(phi), np.sin(phi)], axis=1)
    perp = np.stack([-np.sin(phi), np.cos(phi)], axis=1)
    return (lengths[:, None] * (alpha[:, None] * perp - (w**2)[:, None] * u)).sum(axis=0)


def elbow_case(priority="nullspace", **whole_arm):
    raw = tomllib.loads((presets_dir() / "whole-arm.toml").read_text())
    raw.pop("sweep")
    raw["object"] = {"motion": "step", "position": ELBOW.tolist()}
    raw["whole_arm"].update(priority=priority, **whole_arm)
    return preset.from_dict(raw, "test").base


def recorded_steps(case, steps, monkeypatch):
    """Run ``steps`` control periods; each as (θ, θ̇, τ the plant got, the step's sample)."""
    seen = []
    original = simulation.plant_step

    def spy(robot, state, tau, *args, **kwargs):
        seen.append((state.q.copy(), state.v.copy(), tau.copy()))
        return original(robot, state, tau, *args, **kwargs)

    monkeypatch.setattr(simulation, "plant_step", spy)
    sim = build_simulation(case)
    samples = [sim.step() for _ in range(steps)]
    return [(*s, sample) for s, sample in zip(seen, samples)], sim


def eq9_acceleration(case, q, v, x_d):
    """Eq. 9 outside the end-point's sphere: Ẍ = M_e⁻¹ (−B_e Ẋ − K_e (X − X_d))."""
    ep = case.params.endpoint
    jac = jacobian(lambda s: ref.tip(s, "planar4"), q)
    return np.linalg.solve(ep.M, -ep.B @ (jac @ v) - ep.K @ (ref.tip(q, "planar4") - x_d)), jac


def arm_acceleration(q, v, tau):
    """θ̈ = M⁻¹ (τ − h) and Ẍ, from the reference dynamics."""
    a = np.linalg.solve(ref.mass_matrix(q, "planar4"), tau - ref.bias_torque(q, v, "planar4"))
    return a, tip_acceleration(q, v, a)


def link_forces_torque(case, q, v, x_obj):
    """Σ J_kᵀ F_k from eqs. 6-8 at the preset's points (object at rest: Ẋ_o = 0)."""
    wa = case.params.whole_arm
    tau = np.zeros(len(q))
    for spec in wa.points:
        name, _, frac = spec.partition(":")
        link, fraction = (int(name[len("joint") :]), 0.0) if not frac else (int(name[len("link") :]), float(frac))
        p = positions(q, link, fraction)
        x_r = x_obj - p
        if np.linalg.norm(x_r) >= wa.r:
            continue
        jac = jacobian(lambda s, link=link, fraction=fraction: positions(s, link, fraction), q)
        d_xo = x_r - wa.r * x_r / np.linalg.norm(x_r)
        tau += jac.T @ (wa.B @ (-jac @ v) + wa.K @ d_xo)
    return tau


@pytest.mark.parametrize("robot", ["planar4", "kobelco3"])
def test_dynamically_consistent_projection_identities(robot):
    rng = np.random.default_rng(11)
    lengths = np.array(ref.ROBOTS[robot]["L"])
    n = len(lengths)
    for q in rng.uniform(-np.pi, np.pi, (20, n)):
        m = ref.mass_matrix(q, robot)
        m_inv = np.linalg.inv(m)
        jac = jacobian(lambda s: ref.tip(s, robot), q)
        lam, m_inv_jt, near = operational_inertia(jac, m_inv)
        if near:
            continue
        lam = np.array(lam).reshape(2, 2)
        jbar = m_inv_jt @ lam
        null = np.eye(n) - jac.T @ jbar.T
        assert np.allclose(jac @ jbar, np.eye(2), atol=1e-9)
        assert np.allclose(jac @ m_inv @ null, 0.0, atol=1e-9)  # N-projected torque: no end-point acceleration
        assert np.allclose(null @ null, null, atol=1e-9)
        assert np.linalg.matrix_rank(null, tol=1e-8) == n - 2  # the null space's dimension


def test_point_jacobian_is_the_derivative_of_the_point():
    from vbic_demo.physics import whole_arm
    from vbic_demo.scenario.whole_arm import ArmPoint

    sim = build_simulation(elbow_case())
    rng = np.random.default_rng(3)
    for q in rng.uniform(-np.pi, np.pi, (5, 4)):
        for link, fraction in ((2, 0.0), (2, 0.5), (4, 1.0)):
            (point,) = whole_arm.locate(sim.robot, (ArmPoint(link, fraction),))
            pin.forwardKinematics(sim.robot.model, sim.robot.data, q)
            (p,) = whole_arm.point_positions(sim.robot, (point,))
            assert np.allclose(p, positions(q, link, fraction), atol=1e-12)
            pin.computeJointJacobians(sim.robot.model, sim.robot.data, q)
            jac = whole_arm.point_jacobian(sim.robot, point, p)
            expected = jacobian(lambda s, link=link, fraction=fraction: positions(s, link, fraction), q)
            assert np.allclose(jac, expected, atol=1e-8)


def test_nullspace_priority_keeps_eq9_exactly_at_every_step(monkeypatch):
    case = elbow_case("nullspace")
    steps, sim = recorded_steps(case, 300, monkeypatch)
    x_d = ref.tip(case.q0, "planar4")
    pushed = 0.0
    for q, v, tau, sample in steps:
        assert not sample.inside and any(sample.links.inside)  # the object is in link spheres only
        wanted, jac = eq9_acceleration(case, q, v, x_d)
        _, xdd = arm_acceleration(q, v, tau)
        assert np.allclose(xdd, wanted, atol=1e-7)
        sum_push = jac @ np.linalg.solve(ref.mass_matrix(q, "planar4"), link_forces_torque(case, q, v, ELBOW + x_d))
        pushed = max(pushed, np.linalg.norm(sum_push))
    assert pushed > 0.1  # m/s²: what "sum" would do to the end-point — the test above can fail
    assert np.linalg.norm(steps[-1][1]) > 0.05  # the arm is moving (null-space self-motion)


def test_sum_priority_disturbs_the_endpoint_by_jt_f(monkeypatch):
    case = elbow_case("sum")
    steps, _ = recorded_steps(case, 300, monkeypatch)
    x_d = ref.tip(case.q0, "planar4")
    for q, v, tau, _ in steps[::10]:
        wanted, jac = eq9_acceleration(case, q, v, x_d)
        _, xdd = arm_acceleration(q, v, tau)
        predicted = jac @ np.linalg.solve(ref.mass_matrix(q, "planar4"), link_forces_torque(case, q, v, ELBOW + x_d))
        assert np.linalg.norm(predicted) > 0.1
        assert np.allclose(xdd - wanted, predicted, atol=1e-7)


@pytest.mark.parametrize("priority", ["nullspace", "sum"])
def test_static_object_with_damping_the_arm_comes_to_rest(priority):
    sim = build_simulation(elbow_case(priority))
    energies = []
    for k in range(8000):
        sim.step()
        if k % 100 == 0:
            energies.append(ref.kinetic_energy(sim.joints.q, sim.joints.v, "planar4"))
    assert max(energies) > 1e-3  # J: the link spheres did move the arm
    assert energies[-1] < 1e-6 * max(energies)  # and it came to rest
    assert np.linalg.norm(sim.joints.v) < 1e-3


@pytest.fixture(scope="module")
def story(simulate):
    return [simulate("whole-arm", case=i) for i in range(3)]


def deviation(result):
    x_d = np.array([result.column("x")[0], result.column("y")[0]])  # X_d = X(0)
    return np.max(np.hypot(result.column("x") - x_d[0], result.column("y") - x_d[1]))


def test_whole_arm_preset_story(story):
    nullspace, added, off = story
    assert [r.label for r in story] == ["nullspace", "sum", "off"]
    assert off.column("inside").max() == 0 and nullspace.column("inside").max() == 0  # outside the hand's sphere
    assert off.column("clearance").min() < 0.005  # m: without link spheres the LED reaches the arm
    assert nullspace.column("clearance").min() > off.column("clearance").min() + 0.05  # gained >= 5 cm
    assert added.column("clearance").min() > off.column("clearance").min() + 0.05
    assert deviation(off) < 1e-6  # nothing in the hand's sphere: X = X_d
    assert deviation(nullspace) < 0.001  # m: the hand holds eq. 9
    assert deviation(added) > 0.003  # "sum": the hand is pushed off X_d


def test_clearance_column_is_the_distance_to_links_1_to_3(story):
    result = story[2]  # off: the LED reaches into the arm
    q = np.stack([result.column(f"q{i}") for i in range(1, 5)], axis=1)
    obj = np.stack([result.column("xo"), result.column("yo")], axis=1)
    for k in range(0, len(q), 250):
        _, joints, _ = ref._frames(q[k], L4)
        dist = []
        for a, b in zip(joints[:3], joints[1:4]):
            s = np.clip(np.dot(obj[k] - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0)
            dist.append(np.linalg.norm(obj[k] - a - s * (b - a)))
        assert result.column("clearance")[k] == pytest.approx(min(dist), abs=1e-9)


@pytest.mark.parametrize(
    "override, names",
    [
        ('whole_arm.points=["elbow"]', "elbow"),
        ('whole_arm.points=["link2:1.5"]', "link2:1.5"),
        ("whole_arm.r=0.0", "whole_arm.r"),
        ("whole_arm.r=-0.1", "whole_arm.r"),
        ('whole_arm.priority="both"', "whole_arm.priority"),
        ("whole_arm.M=[1.0,1.0]", "whole_arm.M"),
    ],
)
def test_bad_whole_arm_input_is_one_line_and_exit_2(tmp_path, capsys, override, names):
    code = cli.main(["run", "whole-arm", "--set", override, "--out", str(tmp_path / "x.csv")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and "\n" not in err and names in err
    assert not (tmp_path / "x.csv").exists()


def test_nullspace_on_an_arm_without_room_is_refused(tmp_path, monkeypatch, capsys):
    # A 2-joint arm: the 2-D end-point task takes every degree of freedom.
    robots = tmp_path / "robots"
    robots.mkdir()
    urdf = (resources.robots_dir() / "planar4.urdf").read_text()
    cut = urdf.index('<joint name="joint3"')
    tip = (
        '<joint name="tip_joint" type="fixed"><parent link="link2"/><child link="tip"/>'
        '<origin xyz="0.4 0 0"/></joint><link name="tip"/></robot>'
    )
    (robots / "planar2.urdf").write_text(urdf[:cut] + tip)
    (robots / "planar2.toml").write_text('tip_frame = "tip"\nq0 = [1.0, -1.0]\n')
    monkeypatch.setattr(resources, "robots_dir", lambda: robots)
    raw = tomllib.loads((presets_dir() / "whole-arm.toml").read_text())
    raw.pop("sweep")
    raw.pop("panel", None)  # (arrays of tables: _dump writes plain tables only)
    raw.update(robot="planar2", q0=[1.0, -1.0])
    raw["whole_arm"]["points"] = ["joint2"]
    toml = tmp_path / "two.toml"
    toml.write_text(_dump(raw))
    code = cli.main(["run", str(toml), "--out", str(tmp_path / "x.csv")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and "\n" not in err and "whole_arm.priority" in err and "no null space" in err
    assert (
        cli.main(
            [
                "run",
                str(toml),
                "--set",
                'whole_arm.priority="sum"',
                "--duration",
                "0.01",
                "--out",
                str(tmp_path / "x.csv"),
            ]
        )
        == 0
    )


def test_kobelco3_nullspace_says_its_one_dof_at_load(tmp_path, capsys):
    code = cli.main(
        ["run", "fig9", "--set", "whole_arm.enabled=true", "--duration", "0.01", "--out", str(tmp_path / "x.csv")]
    )
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 0
    assert len(err) == 1 and "1 dof of null space" in err[0]


def _dump(raw: dict) -> str:
    """A tiny TOML writer for the test's preset (tables of scalars and lists)."""
    top = [f"{k} = {_value(v)}" for k, v in raw.items() if not isinstance(v, dict)]
    tables = [
        f"[{k}]\n" + "\n".join(f"{kk} = {_value(vv)}" for kk, vv in v.items())
        for k, v in raw.items()
        if isinstance(v, dict)
    ]
    return "\n".join(top) + "\n\n" + "\n\n".join(tables) + "\n"


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    return repr(v)


def test_whole_arm_reproduce_figure_shows_clearance_and_deviation(story):
    from vbic_demo.run.figure_data import figure_from_runs

    run = figure_from_runs(preset.load("whole-arm"), story)  # the preset's [[panel]]s: clearance, deviation
    clearance, deviation = ({line.label: line.y / 1e3 for line in p.lines if line.role == "case"} for p in run.panels)
    assert [p.kind for p in run.panels] == ["clearance", "deviation"] and len(clearance) == len(deviation) == 3
    assert clearance["off"].min() < 0.005
    assert clearance["nullspace"].min() > clearance["off"].min() + 0.05
    assert deviation["nullspace"].max() < 0.001 < 0.003 < deviation["sum"].max()
    assert b"clearance" in run.csv_bytes.splitlines()[0]


def test_clearance_is_the_distance_to_the_nearest_measured_segment():
    """Point-to-segment distances by hand: beside a segment, past its end (clamped), in 3-D; and the
    status line's ``clearance`` equals the CSV's vectorized ``clearance_series`` on random postures."""
    from vbic_demo.physics.robot import Robot
    from vbic_demo.physics.whole_arm import chain_positions, clearance, clearance_series

    chain = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    assert clearance(chain, (1, 2), (0.5, 0.3)) == pytest.approx(0.3)  # above segment 1
    assert clearance(chain, (1, 2), (2.0, 0.5)) == pytest.approx(1.0)  # beside segment 2
    assert clearance(chain, (1, 2), (-1.0, -1.0)) == pytest.approx(np.sqrt(2.0))  # past P_0: its end
    assert clearance(chain, (2,), (0.5, 0.3)) == pytest.approx(0.5)  # segment 1 not measured
    spatial = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 2.0]])
    assert clearance(spatial, (1,), (3.0, 4.0, 1.0)) == pytest.approx(5.0)
    robot = Robot("planar4")
    rng = np.random.default_rng(11)
    q_rows = robot.q0 + rng.uniform(-1.0, 1.0, (20, robot.nq))
    obj_rows = rng.uniform(-1.0, 1.0, (20, 2))
    links = (1, 2, 3)
    one_by_one = [clearance(chain_positions(robot, q), links, xo) for q, xo in zip(q_rows, obj_rows)]
    assert np.allclose(one_by_one, clearance_series(robot, q_rows, obj_rows, links), atol=1e-12)
