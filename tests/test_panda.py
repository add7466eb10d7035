"""The Franka Panda: a reduced 7-joint model from example-robot-data, its tool point the
end-point, gravity compensated by eqs. 3-5 (g(θ) in τ), and 3-D presets validated in 3-D."""

import math

import numpy as np
import pinocchio as pin
import pytest

from vbic_demo.exceptions import PresetError
from vbic_demo.physics.robot import Robot
from vbic_demo.run.simulation import Simulation
from vbic_demo.scenario import preset
from vbic_demo.scenario.objects import StepMotion

TCP_OFFSET = 0.1034  # m, panda.urdf: panda_hand_tcp_joint's origin along the hand's z


@pytest.fixture(scope="module")
def panda():
    return Robot("panda")


def test_the_panda_is_its_seven_arm_joints_with_the_tip_at_the_hand_tool_point(panda):
    assert (panda.nq, panda.task_dim, panda.gravity_free) == (7, 3, False)
    pin.framesForwardKinematics(panda.model, panda.data, panda.q0)
    hand = panda.data.oMf[panda.model.getFrameId("panda_hand")]
    expected = hand.translation + hand.rotation @ np.array([0.0, 0.0, TCP_OFFSET])
    np.testing.assert_allclose(panda.tip_position(panda.q0), expected, atol=1e-12)
    poses = {p.name: p for p in panda.body_poses(panda.q0)}
    for name in ("panda_link7", "panda_hand"):  # each quaternion is that body's rotation
        w, x, y, z = poses[name].wxyz
        rot = pin.Quaternion(w, x, y, z).toRotationMatrix()
        np.testing.assert_allclose(rot, panda.data.oMf[panda.model.getFrameId(name)].rotation, atol=1e-12)


def _hold(robot: Robot, seconds: float, pure: bool = False) -> float:
    """Largest |X − X(0)| over ``seconds`` at θ(0) with the object far outside the sphere, m (``pure``: the
    Python step, whose ``task_dynamics`` a test may replace; the compiled one reads Pinocchio itself)."""
    params = preset.load("panda_side").cases[0].params
    sim = Simulation(robot, params, StepMotion((5.0, 5.0, 5.0)), dt=0.001)
    if pure:
        sim.compiled = None
    x0 = np.array(sim.x0_world)
    return max(np.linalg.norm(np.subtract(sim.step().x_ee_world, x0)) for _ in range(round(seconds / sim.dt)))


def test_gravity_compensation_holds_the_panda_still_at_q0(panda):
    # eq. 9 with no object and X(0) = X_d: X stays at X_d, so |X − X_d| ≤ 0.1 mm over 5 s (compiled, and pure)
    assert _hold(panda, 5.0) <= 1e-4 and _hold(panda, 1.0, pure=True) <= 1e-4
    # without g(θ) in τ the hand sags: in 0.2 s against K_e it is far beyond 0.1 mm
    uncompensated = Robot("panda")
    dynamics = uncompensated.task_dynamics
    uncompensated.task_dynamics = lambda q, v: dynamics(q, v)._replace(g=None)
    assert _hold(uncompensated, 0.2, pure=True) > 1e-3


def _raw(**changes):
    import tomllib

    from vbic_demo.scenario.resources import presets_dir

    raw = tomllib.loads((presets_dir() / "panda_side.toml").read_text())
    for dotted, value in changes.items():
        preset.set_dotted(raw, dotted.replace("__", "."), value, "test")
    return raw


@pytest.mark.parametrize(
    ("key", "value"),
    [
        ("endpoint.K", [100.0, 100.0]),
        ("endpoint.Xd", [0.0, 0.0]),
        ("virtual.M", [[0.5, 0.0], [0.0, 0.5]]),
        ("object.waypoints", [[0.0, 0.5], [0.0, 0.1]]),
    ],
)
def test_a_2_vector_for_the_3d_robot_is_one_line_naming_the_key(key, value):
    with pytest.raises(PresetError) as err:
        preset.from_dict(_raw(**{key: value}), "panda_side.toml")
    message = str(err.value)
    assert message.startswith(f"panda_side.toml: {key}: expected") and "3" in message and "\n" not in message


def test_a_3_vector_for_a_planar_robot_is_one_line_naming_the_key():
    for key, value in (("object.position", [0.15, 0.0, 0.0]), ("endpoint.M", [1.0, 1.0, 1.0])):
        with pytest.raises(PresetError) as err:
            preset.load("fig5", {key: value})
        assert str(err.value).startswith(f"fig5.toml: {key}: expected") and "\n" not in str(err.value)
    with pytest.raises(PresetError, match=r"^fig5.toml: virtual.axis: a planar robot turns R\(phi\) about z only"):
        preset.load("fig5", {"virtual.axis": [1.0, 0.0, 0.0]})


@pytest.mark.parametrize(
    ("key", "value"),
    [
        ("virtual.kinematics", "exact"),
        ("virtual.injection", "literal"),
        ("contact.enabled", True),
        ("whole_arm.enabled", True),
    ],
)
def test_what_the_3d_law_does_not_do_yet_is_refused_naming_the_key(key, value):
    with pytest.raises(PresetError) as err:
        preset.from_dict(_raw(**{key: value}), "panda_side.toml")
    assert str(err.value).startswith(f"panda_side.toml: {key}: ") and "planar only" in str(err.value)


def test_a_3d_run_writes_the_z_columns_after_their_y_siblings(panda):
    import csv
    import io

    from vbic_demo.run import runner

    result = runner.run_case(preset.load("panda_z").cases[0], duration=0.05)
    buffer = io.StringIO()
    runner.write_csv(buffer, [result])
    rows = list(csv.reader(io.StringIO(buffer.getvalue())))
    groups = ["x,y,z", "xo,yo,zo", "xv,yv,zv", "fo_x,fo_y,fo_z", "mo_x,mo_y,mo_z", "bo_x,bo_y,bo_z", "ko_x,ko_y,ko_z"]
    q = ",".join(f"q{i}" for i in range(1, 8))
    assert (
        ",".join(rows[0]) == f"case,label,t,{','.join(groups)},inside,{q},xo_meas,yo_meas,zo_meas,f_contact,clearance"
    )
    assert len(rows) == 1 + 51
    assert rows[-1][1] == result.label  # the case's label, right after its index
    last = dict(zip(rows[0][2:], map(float, rows[-1][2:])))
    tip = panda.tip_position(np.array([last[f"q{i}"] for i in range(1, 8)]))
    np.testing.assert_allclose([last["x"], last["y"], last["z"]], tip, atol=1e-8)  # X(θ) of the row's own θ
    # the LED: X(0) + centre + A sin(2π t/T − π/2) along z (the preset's oscillation), seen as it is
    z0 = float(rows[1][rows[0].index("z")])
    expected = z0 - 0.25 + 0.2 * math.sin(2 * math.pi * last["t"] / 2.0 - math.pi / 2)
    assert abs(last["zo"] - expected) < 1e-8 and last["zo_meas"] == last["zo"]


def test_without_example_robot_data_a_panda_preset_is_one_line_saying_what_to_install(monkeypatch, tmp_path):
    import importlib.metadata
    import shutil

    from vbic_demo.exceptions import RobotError
    from vbic_demo.scenario import resources

    real = importlib.metadata.distribution

    def missing(name):
        if name == "example-robot-data":
            raise importlib.metadata.PackageNotFoundError(name)
        return real(name)

    monkeypatch.setattr(importlib.metadata, "distribution", missing)
    for path in resources.robots_dir().glob("panda.*"):  # a robots folder of its own: read afresh, not from
        shutil.copy(path, tmp_path)  # the cache the other tests filled
    monkeypatch.setattr(resources, "robots_dir", lambda: tmp_path)
    with pytest.raises(RobotError) as err:
        preset.load("panda_side")
    assert str(err.value) == "robot 'panda' needs the example-robot-data package: pip install 'vbic-demo[panda]'"


def test_the_panda_clearance_column_is_the_distance_to_its_nearest_measured_link(panda):
    """The CSV's vectorized ``clearance_series`` on random 3-D postures equals, row by row, the
    point-to-segment distance to the joint origins Pinocchio's forward kinematics gives, by hand:
    min over links i of |w − s d|, d = P_i − P_{i−1}, w = X_o − P_{i−1}, s = clip(w·d / d·d, 0, 1)."""
    from vbic_demo.physics.whole_arm import chain_positions, clearance_series

    rng = np.random.default_rng(5)
    q_rows = panda.q0 + rng.uniform(-0.8, 0.8, (25, panda.nq))
    obj_rows = rng.uniform(-0.8, 0.8, (25, 3))
    links = tuple(range(1, panda.nq))
    by_hand = []
    for q, xo in zip(q_rows, obj_rows):
        chain = chain_positions(panda, q)
        gaps = []
        for i in links:
            d, w = chain[i] - chain[i - 1], xo - chain[i - 1]
            s = min(1.0, max(0.0, float(w @ d) / float(d @ d))) if d @ d > 0 else 0.0
            gaps.append(float(np.linalg.norm(w - s * d)))
        by_hand.append(min(gaps))
    assert np.allclose(clearance_series(panda, q_rows, obj_rows, links), by_hand, atol=1e-12)
