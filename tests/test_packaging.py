"""A plain ``pip install .`` (not editable) carries the robots and presets inside the package."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def test_plain_install_finds_robots_and_presets_from_another_directory(tmp_path):
    # built from a copy of what the wheel is made of, so setuptools' build/ lands in tmp_path;
    # with this environment's setuptools (the test extra's), not a freshly downloaded one
    source = tmp_path / "source"
    for name in ("app", "robots", "presets"):
        shutil.copytree(REPO / name, source / name, ignore=shutil.ignore_patterns("__pycache__"))
    for name in ("pyproject.toml", "setup.py", "README.md"):
        shutil.copy(REPO / name, source / name)
    target = tmp_path / "site"
    install = [sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--no-build-isolation"]
    subprocess.run([*install, "--target", str(target), str(source)], check=True, capture_output=True)
    probe = (
        "import sys; sys.path.insert(0, sys.argv[1]); "
        "from vbic_demo.scenario.resources import robots_dir, presets_dir, robot_names, preset_names; "
        "print(robots_dir()); print(presets_dir()); print(robot_names()); print(preset_names())"
    )
    out = subprocess.run(
        [sys.executable, "-c", probe, str(target)], cwd=tmp_path, check=True, capture_output=True, text=True
    ).stdout.splitlines()
    assert Path(out[0]) == target / "vbic_demo" / "robots"
    assert Path(out[1]) == target / "vbic_demo" / "presets"
    assert out[2] == "['kobelco3', 'panda', 'planar4']"  # panda: its URDF from the example-robot-data package
    assert {"fig4", "fig5", "fig6", "fig9", "fig10"} <= set(eval(out[3]))
    assert not (target / "app").exists(), "the wheel must not install a top-level 'app' package"
