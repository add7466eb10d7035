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
