"""Robot files: ``robots/<name>.toml`` and its URDF validated like presets, one line naming
the file and the key; the CLI reports it with status 2, never a traceback."""

import shutil

import pytest

from vbic_demo.cli import main
from vbic_demo.exceptions import RobotError
from vbic_demo.physics import robot as robot_module
from vbic_demo.scenario import resources, robot_file
from vbic_demo.scenario.resources import robots_dir

TOML = (robots_dir() / "planar4.toml").read_text()
URDF = (robots_dir() / "planar4.urdf").read_text()
Q0 = "q0 = [1.5707963267948966, -0.7853981633974483, -0.7853981633974483, -0.7853981633974483]"


@pytest.fixture
def robots(tmp_path):
    folder = tmp_path / "robots"
    folder.mkdir()
    for path in robots_dir().iterdir():
        shutil.copy(path, folder / path.name)
    return folder


def test_the_shipped_robots_read_as_their_urdf_says(robots):
    # planar4: 4 revolute joints, tip frame "tip"; kobelco3: 3 (Sec. V); θ(0) as the TOML gives it.
    planar, kobelco = robot_file.read(robots, "planar4"), robot_file.read(robots, "kobelco3")
    assert (planar.tip_frame, len(planar.q0), kobelco.tip_frame, len(kobelco.q0)) == ("tip", 4, "tip", 3)
    assert not planar.q0.flags.writeable


BROKEN = {
    "tip_frame missing": (
        "toml",
        TOML.replace('tip_frame = "tip"\n', ""),
        "robots/planar4.toml: tip_frame: missing (required)",
    ),
    "unknown frame": (
        "toml",
        TOML.replace('tip_frame = "tip"', 'tip_frame = "hand"'),
        "robots/planar4.toml: tip_frame: no frame 'hand' in planar4.urdf (have: base, link1",
    ),
    "q0 too short": (
        "toml",
        TOML.replace(Q0, "q0 = [0.1, 0.2, 0.3]"),
        "robots/planar4.toml: q0: expected a list of 4 numbers, got [0.1, 0.2, 0.3]",
    ),
    "q0 not numbers": ("toml", TOML.replace(Q0, 'q0 = ["a", 0, 0, 0]'), "robots/planar4.toml: q0: expected a list"),
    "unknown key": ("toml", TOML + "tip_frames = 1\n", "robots/planar4.toml: tip_frames: unknown key"),
    "not TOML": ("toml", "tip_frame = = 1\n", "robots/planar4.toml: not valid TOML"),
    "not XML": ("urdf", "<robot name='x'>", "robots/planar4.urdf: not valid XML"),
    "unknown joint type": (
        "urdf",
        URDF.replace('"joint4" type="revolute"', '"joint4" type="ball"'),
        "robots/planar4.urdf: joint 'joint4': type 'ball' is not one of revolute, prismatic, fixed",
    ),
    "two roots": (
        "urdf",
        URDF.replace('<child link="link4"/>', '<child link="link3"/>'),
        "robots/planar4.urdf: links must form one tree (roots: base, link4)",
    ),
    "moving joint without limits": (
        "urdf",
        URDF.replace('<limit lower="-6.2832" upper="6.2832" effort="1000" velocity="100"/>', "", 1),
        "robots/planar4.urdf: joint 'joint1': a revolute joint needs <limit",
    ),
    "a mass that is not a number": (
        "urdf",
        URDF.replace('<mass value="', '<mass value="x', 1),
        "robots/planar4.urdf: <mass value=",
    ),
    "dangling joint": (
        "urdf",
        URDF.replace('<child link="link4"/>', '<child link="link9"/>'),
        "robots/planar4.urdf: joint 'joint4': <child link=...> must name one of its links",
    ),
}


@pytest.mark.parametrize(("which", "text", "message"), BROKEN.values(), ids=BROKEN.keys())
def test_a_broken_robot_file_is_one_line_naming_file_and_key(robots, which, text, message):
    assert text not in (TOML, URDF)  # the edit did change the file
    (robots / f"planar4.{which}").write_text(text)
    with pytest.raises(RobotError) as caught:
        robot_file.read(robots, "planar4")
    assert str(caught.value).startswith(message) and "\n" not in str(caught.value)


@pytest.mark.parametrize("which", ["toml", "urdf"])
def test_a_missing_file_is_named(robots, which):
    (robots / f"planar4.{which}").unlink()
    with pytest.raises(RobotError, match=rf"^robots/planar4\.{which}: no such file$"):
        robot_file.read(robots, "planar4")


def test_the_cli_names_the_robot_file_with_status_2(robots, monkeypatch, tmp_path, capsys):
    # A robot TOML without tip_frame was once a KeyError traceback.
    (robots / "planar4.toml").write_text(TOML.replace('tip_frame = "tip"\n', ""))
    monkeypatch.setattr(resources, "robots_dir", lambda: robots)
    monkeypatch.chdir(tmp_path)
    assert main(["run", "fig4", "--out", "X.csv"]) == 2
    assert capsys.readouterr().err == "vbic-demo: error: robots/planar4.toml: tip_frame: missing (required)\n"
    assert not (tmp_path / "X.csv").exists()


def test_pinocchio_reads_what_the_outline_read(robots, monkeypatch):
    # The XML outline (no Pinocchio) and Pinocchio's model agree on nq and the tip frame.
    monkeypatch.setattr(resources, "robots_dir", lambda: robots)
    for name in ("planar4", "kobelco3"):
        arm = robot_module.Robot(name)
        assert arm.nq == len(robot_file.read(robots, name).q0)
        assert arm.model.frames[arm.tip_frame_id].name == "tip"


# A robot file's size, inertias and meshes (app/scenario/urdf_checks.py): refused when it is read.
LINK1_INERTIA = '<inertia ixx="0.8" ixy="0" ixz="0" iyy="0.8" iyz="0" izz="0.8"/>'
BOX = '<geometry><box size="0.4 0.04 0.02"/></geometry>'


def _mesh(filename: str) -> str:
    return URDF.replace(BOX, f'<geometry><mesh filename="{filename}"/></geometry>', 1)


NON_PHYSICAL = {
    "a negative mass": (
        URDF.replace('<mass value="3.75"/>', '<mass value="-3.75"/>', 1),
        "robots/planar4.urdf: link 'link1': mass -3.75 kg is negative",
    ),
    "an inertia with a negative principal moment": (
        URDF.replace(LINK1_INERTIA, '<inertia ixx="0.8" ixy="0" ixz="0" iyy="0.8" iyz="0" izz="-0.1"/>', 1),
        "robots/planar4.urdf: link 'link1': inertia not positive definite (principal moments -0.1, 0.8, 0.8",
    ),
    "an inertia with a zero principal moment": (  # a product of inertia as large as the moments: a singular I
        URDF.replace(LINK1_INERTIA, '<inertia ixx="0.8" ixy="0.8" ixz="0" iyy="0.8" iyz="0" izz="0.8"/>', 1),
        "robots/planar4.urdf: link 'link1': inertia not positive definite (principal moments 0, 0.8, 1.6",
    ),
    "moments that break the triangle inequality": (  # 0.1 + 0.1 < 0.8: no body has them
        URDF.replace(LINK1_INERTIA, '<inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.8"/>', 1),
        "robots/planar4.urdf: link 'link1': principal moments 0.1, 0.1, 0.8 kg m^2 break the triangle inequality",
    ),
    "a massless link with inertia": (
        URDF.replace('<mass value="3.75"/>', '<mass value="0"/>', 1),
        "robots/planar4.urdf: link 'link1': mass 0 with a non-zero inertia",
    ),
}


@pytest.mark.parametrize(("text", "message"), NON_PHYSICAL.values(), ids=NON_PHYSICAL.keys())
def test_a_non_physical_inertia_is_refused_at_load(robots, text, message):
    (robots / "planar4.urdf").write_text(text)
    with pytest.raises(RobotError) as caught:
        robot_file.read(robots, "planar4")
    assert str(caught.value).startswith(message) and "\n" not in str(caught.value)


def test_a_rod_of_radius_a_is_a_body_and_one_of_radius_zero_is_not(robots):
    """A solid rod of mass m, length l along x, radius a: I = diag(m a²/2, m (3a² + l²)/12, same), I1 + I2 ≥ I3.
    At a = 0 (a line) I1 = 0: singular, refused as not positive definite; at a = 1 cm it is read."""
    m, length = 2.0, 0.5
    for a, refused in ((0.0, True), (0.01, False)):
        side = m * (3 * a * a + length * length) / 12.0
        inertia = f'<inertia ixx="{m * a * a / 2}" ixy="0" ixz="0" iyy="{side}" iyz="0" izz="{side}"/>'
        (robots / "planar4.urdf").write_text(URDF.replace(LINK1_INERTIA, inertia))
        if refused:
            with pytest.raises(RobotError, match="link 'link1': inertia not positive definite"):
                robot_file.read(robots, "planar4")
        else:
            assert len(robot_file.read(robots, "planar4").joints) == 4


@pytest.mark.parametrize(
    "filename",
    ["/etc/passwd", "file:///etc/passwd", "../../../../../../../../etc/passwd", "package://etc/passwd"],
)
def test_a_mesh_outside_the_robots_folder_is_refused_at_load(robots, filename):
    (robots / "planar4.urdf").write_text(_mesh(filename))
    with pytest.raises(RobotError) as caught:
        robot_file.read(robots, "planar4")
    assert str(caught.value) == (
        f"robots/planar4.urdf: mesh {filename} is outside the robot's folder {robots.resolve()}"
    )


def test_a_link_out_of_the_robots_folder_is_refused_and_a_mesh_inside_it_is_fine(robots):
    (robots / "part.stl").symlink_to("/etc/passwd")
    (robots / "planar4.urdf").write_text(_mesh("part.stl"))
    with pytest.raises(RobotError, match=r"^robots/planar4\.urdf: mesh part\.stl is outside the robot's folder"):
        robot_file.read(robots, "planar4")
    (robots / "part.stl").unlink()
    (robots / "meshes").mkdir()
    (robots / "meshes" / "part.stl").write_text("solid part\nendsolid part\n")
    (robots / "planar4.urdf").write_text(_mesh("meshes/part.stl"))
    assert robot_file.read(robots, "planar4").joints  # inside the folder: read


def _chain(links: int, joints: int | None = None) -> str:
    """A planar chain URDF of ``links`` links (one revolute joint between each two), or ``joints`` joints."""
    body = ['<link name="base"/>']
    body += [
        f'<link name="l{i}"><inertial><mass value="0.1"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" '
        'izz="1e-3"/></inertial></link>'
        for i in range(1, links)
    ]
    n = links - 1 if joints is None else joints
    body += [
        f'<joint name="j{i}" type="revolute"><parent link="{"base" if i == 1 else f"l{i - 1}"}"/>'
        f'<child link="l{min(i, links - 1)}"/><axis xyz="0 0 1"/><limit effort="10" velocity="10"/></joint>'
        for i in range(1, n + 1)
    ]
    return '<robot name="chain">' + "".join(body) + "</robot>"


def test_a_robot_with_too_many_links_or_joints_is_one_line(robots):
    from vbic_demo.scenario.urdf_checks import MAX_JOINTS, MAX_LINKS

    big = _chain(3000)  # ~0.6 MB, as the hostile client's file: it ran Pinocchio out of memory
    assert len(big) < 1_000_000
    (robots / "planar4.urdf").write_text(big)
    with pytest.raises(RobotError) as caught:
        robot_file.read(robots, "planar4")
    assert str(caught.value) == f"robots/planar4.urdf: 3000 <link> elements; a robot may have at most {MAX_LINKS}"
    (robots / "planar4.urdf").write_text(_chain(MAX_LINKS - 4, joints=MAX_JOINTS + 1))
    with pytest.raises(RobotError) as caught:
        robot_file.read(robots, "planar4")
    assert (
        str(caught.value)
        == f"robots/planar4.urdf: {MAX_JOINTS + 1} <joint> elements; a robot may have at most {MAX_JOINTS}"
    )
    (robots / "planar4.urdf").write_text(_chain(MAX_LINKS))  # at the cap: read
    (robots / "planar4.toml").write_text(f'tip_frame = "l{MAX_LINKS - 1}"\nq0 = {[0.0] * (MAX_LINKS - 1)}\n')
    assert len(robot_file.read(robots, "planar4").joints) == MAX_LINKS - 1


def test_a_mesh_at_etc_passwd_is_one_line_for_the_cli_and_the_server_serves_the_rest(
    robots, monkeypatch, tmp_path, capfd, serve
):
    """The hostile robot file (a planar4 whose mesh is /etc/passwd): ``run`` exits 2 with one line;
    the server leaves the presets on that robot out (one warning line each), and a tab on another
    preset gets its panel and a simulation that steps; no traceback anywhere."""
    import asyncio

    from polling import until
    from tabs import close, open_tab

    (robots / "planar4.urdf").write_text(_mesh("/etc/passwd"))
    monkeypatch.setattr(resources, "robots_dir", lambda: robots)
    monkeypatch.chdir(tmp_path)
    assert main(["run", "fig4", "--out", "X.csv"]) == 2
    line = f"robots/planar4.urdf: mesh /etc/passwd is outside the robot's folder {robots.resolve()}"
    assert capfd.readouterr().err == f"vbic-demo: error: {line}\n"
    srv = serve("fig9")  # the KOBELCO arm's preset
    assert "fig9" in srv.names and "fig4" not in srv.names

    async def scenario():
        tab = await open_tab(srv, gizmo=False)
        assert await until(lambda: srv.sessions, 30.0)
        (session,) = srv.sessions.values()
        stepped = await until(lambda: session.last_sample is not None and session.sim.t > 0.2, 60.0)
        await close(tab)
        return stepped, session.error

    assert asyncio.run(scenario()) == (True, None)
    out, err = capfd.readouterr()
    assert "Traceback" not in out + err
    assert f"warning: preset fig4 left out: {line}" in out.splitlines()
