"""The Panda's meshes as the app draws them (``web.urdf_visuals``, ``web.meshes``).

Loaded from the installed example-robot-data package, welded and decimated: the decimated
parts keep the shape (bounding box within 3 mm, area within 10 %), a URDF visual origin is
honoured (the right finger is the left one turned by π about z, as the URDF's rpy says),
and each link's mesh, placed by Pinocchio's forward kinematics, surrounds that link's joint.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from vbic_demo.exceptions import RobotError
from vbic_demo.scenario import resources
from vbic_demo.web.scene import meshes
from vbic_demo.web.scene.urdf_visuals import link_visuals, mesh_file

from polling import wait_for

PANDA_DIR = "example-robot-data/robots/panda_description"


@pytest.fixture(scope="module")
def panda_urdf():
    import importlib.metadata

    dist = importlib.metadata.distribution("example-robot-data")  # the [panda] extra; part of [test]
    share = dist.locate_file("cmeel.prefix/share")
    return share / PANDA_DIR / "urdf" / "panda.urdf", (share,)


@pytest.fixture(scope="module")
def parts(panda_urdf):
    return meshes.link_meshes(*panda_urdf)


def _area(vertices, faces) -> float:
    v = np.asarray(vertices, float)[faces]
    return 0.5 * float(np.linalg.norm(np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]), axis=1).sum())


def test_package_paths_resolve_and_missing_ones_say_so(panda_urdf, tmp_path):
    urdf, dirs = panda_urdf
    path = mesh_file(f"package://{PANDA_DIR}/meshes/visual/link1.dae", urdf, dirs)
    assert path.is_file() and path.name == "link1.dae"
    with pytest.raises(RobotError, match="no-such-package"):
        mesh_file("package://no-such-package/x.dae", urdf, dirs)
    visuals = link_visuals(urdf, dirs)
    assert [v.shape for v in visuals["panda_link3"]] == ["mesh"]
    assert visuals["panda_rightfinger"][0].origin_rpy == (0.0, 0.0, pytest.approx(np.pi))


def test_decimated_parts_keep_the_shape(panda_urdf, parts):
    urdf, dirs = panda_urdf
    full = meshes.link_parts(link_visuals(urdf, dirs)["panda_link4"], budget=10**9)  # welded, not decimated
    small = parts["panda_link4"]
    assert sum(len(p.faces) for p in full) > 2 * sum(len(p.faces) for p in small)  # it was decimated
    for big, little in zip(full, small):
        assert big.rgb == little.rgb and len(little.faces) <= meshes.FACES_PER_PART
        lo, hi = big.vertices.min(axis=0), big.vertices.max(axis=0)
        assert np.allclose(little.vertices.min(axis=0), lo, atol=3e-3)
        assert np.allclose(little.vertices.max(axis=0), hi, atol=3e-3)
        assert _area(little.vertices, little.faces) == pytest.approx(_area(big.vertices, big.faces), rel=0.10)
        assert little.faces.max() < len(little.vertices)


def test_visual_origin_turns_the_right_finger(parts):
    (left,), (right,) = [sorted(parts[k], key=lambda p: p.rgb)[:1] for k in ("panda_leftfinger", "panda_rightfinger")]
    turned = left.vertices * np.array([-1.0, -1.0, 1.0], np.float32)  # Rz(π): (x, y, z) → (−x, −y, z)
    assert np.allclose(np.sort(turned, axis=0), np.sort(right.vertices, axis=0), atol=1e-6)


def test_each_link_mesh_surrounds_its_joint(panda_urdf, parts):
    """Placed by forward kinematics at the ready posture, link i's mesh contains joint i's origin
    (within 1 cm; links 1-6: link 7 is the flange beyond its joint): the parts are in their link's
    frame, in metres."""
    urdf, _ = panda_urdf
    model = pin.buildModelFromUrdf(str(urdf))
    data = model.createData()
    q = pin.neutral(model)
    q[:7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
    pin.framesForwardKinematics(model, data, q)
    for i in range(1, 7):
        link = f"panda_link{i}"
        placement = data.oMf[model.getFrameId(link)]
        world = np.vstack([p.vertices for p in parts[link]]) @ placement.rotation.T + placement.translation
        joint = data.oMi[model.getJointId(f"panda_joint{i}")].translation
        assert np.all(world.min(axis=0) - 0.01 <= joint) and np.all(joint <= world.max(axis=0) + 0.01), link
        extent = float(np.linalg.norm(world.max(axis=0) - world.min(axis=0)))
        assert 0.1 < extent < 0.6, f"{link}: {extent:.3f} m across (metres, not millimetres)"


def test_loaded_once_per_process(panda_urdf, parts):
    assert meshes.link_meshes(*panda_urdf) is parts


def test_a_server_opening_on_a_planar_arm_loads_the_pandas_meshes_before_any_pick(serve):
    """The catalogue's robots are loaded in the background at the server's start: a Panda picked later
    is drawn from the cache, not loaded on the thread that ticks every tab (1-3 s without frames)."""
    panda = resources.robot("panda")
    with meshes._LOCK:  # (this process's cache emptied: whatever an earlier test loaded)
        meshes._CACHE.clear()
    assert not meshes.loaded(panda.urdf, panda.package_dirs)
    serve("fig4")  # (the direct-drive arm: no meshes of its own)
    assert wait_for(lambda: meshes.loaded(panda.urdf, panda.package_dirs), 60), "the Panda's meshes never loaded"
