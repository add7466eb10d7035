"""Preset files (docs/design.md §4): the shipped ones load and match the paper's set-ups (docs/design.md §3);
every invalid key is refused with one line naming the file and the dotted key."""

import copy
import math
import tomllib

import numpy as np
import pytest

from vbic_demo.exceptions import PresetError
from vbic_demo.scenario import preset
from vbic_demo.scenario.resources import presets_dir

SHIPPED = sorted(p.name for p in presets_dir().glob("*.toml"))


def test_the_five_figures_are_shipped():
    assert {"fig4.toml", "fig5.toml", "fig6.toml", "fig9.toml", "fig10.toml"} <= set(SHIPPED)


@pytest.mark.parametrize("file_name", SHIPPED)
def test_every_shipped_preset_loads_with_one_case_per_sweep_entry(file_name):
    raw = tomllib.loads((presets_dir() / file_name).read_text())
    loaded = preset.load(file_name.removesuffix(".toml"))
    assert len(loaded.cases) == max(1, len(raw.get("sweep", [])))
    assert loaded.base.title == raw.get("title", file_name.removesuffix(".toml"))


def diag(m) -> list[float]:
    return [float(m[0, 0]), float(m[1, 1])]


# docs/design.md §3, the paper's figure set-ups: robot, θ(0), dt, M_e/B_e/K_e, r, and the swept parameter.
FIGURES = {
    "fig4": ("planar4", [math.pi / 2, -math.pi / 4, -math.pi / 4, -math.pi / 4], 0.001, (1, 20, 100), 0.3),
    "fig5": ("planar4", [math.pi / 2, -math.pi / 4, -math.pi / 4, -math.pi / 4], 0.001, (1, 20, 100), 0.3),
    "fig6": ("planar4", [math.pi / 2, -math.pi / 4, -math.pi / 4, -math.pi / 4], 0.001, (1, 20, 100), 0.3),
    "fig9": ("kobelco3", [0.8, -1.02, -1.49], 0.0026, (25, 200, 400), 0.3),
    "fig10": ("kobelco3", [0.8, -1.02, -1.49], 0.0026, (25, 200, 400), 0.2),
}


@pytest.mark.parametrize("name", sorted(FIGURES))
def test_shipped_preset_is_the_papers_setup(name):
    robot, q0, dt, (m_e, b_e, k_e), r = FIGURES[name]
    for case in preset.load(name).cases:
        assert case.robot == robot
        np.testing.assert_allclose(case.q0, q0, atol=1e-7)
        assert case.dt == dt
        ep = case.params.endpoint
        assert (diag(ep.M), diag(ep.B), diag(ep.K)) == ([m_e] * 2, [b_e] * 2, [k_e] * 2)
        assert case.params.virtual.r == r


def test_shipped_sweeps_are_the_papers_curves():
    v = lambda name: [c.params.virtual for c in preset.load(name).cases]
    assert [diag(x.K)[0] for x in v("fig4")] == [0, 50, 100]
    assert all(diag(x.M) == [0.5, 0.5] and diag(x.B) == [10, 10] for x in v("fig4"))
    assert all(diag(x.M) == [0.5, 0.5] and diag(x.B) == [10, 10] and diag(x.K) == [50, 50] for x in v("fig5"))
    assert len({x.phi_deg for x in v("fig5")}) >= 3  # "several φ"
    assert [list(x.adaptive.m_max) for x in v("fig6")] == [[0.5, 0.5], [1.0, 1.0], [1.5, 1.5]]
    assert all(list(x.adaptive.zeta) == [1, 1] and list(x.adaptive.omega_n) == [10, 10] for x in v("fig6"))
    assert [diag(x.B)[0] for x in v("fig9")] == [20, 100, 200]
    assert all(diag(x.M) == [4, 4] and diag(x.K) == [400, 400] for x in v("fig9"))
    assert all(diag(x.M) == [4, 4] and diag(x.B) == [80, 80] and diag(x.K) == [400, 400] for x in v("fig10"))
    fig9_obj = preset.load("fig9").base.obj
    assert fig9_obj.motion == "step" and list(fig9_obj.position) == [0.0, 0.2]  # 0.2 m along y
    fig4_obj = preset.load("fig4").base.obj
    assert (fig4_obj.motion, fig4_obj.amplitude, fig4_obj.period) == ("oscillate", 0.3, 2.0)
    assert list(fig4_obj.direction) == [1.0, 0.0]


# ---------------------------------------------------------------- validation

BASE = {
    "robot": "planar4",
    "duration": 1.0,
    "endpoint": {"M": [1.0, 1.0], "B": [20.0, 20.0], "K": [100.0, 100.0]},
    "virtual": {"r": 0.3, "M": [0.5, 0.5], "B": [10.0, 10.0], "K": [50.0, 50.0]},
    "object": {"motion": "step", "position": [0.15, 0.0]},
}
ADAPTIVE = {"zeta": [1.0, 1.0], "omega_n": [10.0, 10.0], "M_max": [0.5, 0.5]}
DELETE = object()


def edited(changes: dict) -> dict:
    raw = copy.deepcopy(BASE)
    for key, value in changes.items():
        *tables, last = key.split(".")
        table = raw
        for part in tables:
            table = table.setdefault(part, {})
        if value is DELETE:
            del table[last]
        else:
            table[last] = value
    return raw


def test_the_base_of_the_bad_files_is_valid():
    assert len(preset.from_dict(BASE, "bad.toml").cases) == 1


BAD = [
    # unknown keys, at every level
    ({"colour": "red"}, "colour"),
    ({"endpoint.Kd": [1.0, 1.0]}, "endpoint.Kd"),
    ({"object.size": 0.1}, "object.size"),
    ({"virtual.adaptive": dict(ADAPTIVE, zetta=[1.0, 1.0])}, "virtual.adaptive.zetta"),
    ({"nullspace.dampin": 5.0}, "nullspace.dampin"),
    ({"sweep": [{"label": "a", "virtual.Kx": [1.0, 1.0]}]}, "virtual.Kx"),
    ({"sweep": [{"label": "a", "bogus": 1.0}]}, "bogus"),
    # wrong type: a string or a boolean for a number
    ({"duration": "3"}, "duration"),
    ({"virtual.r": "0.3"}, "virtual.r"),
    ({"dt": True}, "dt"),
    ({"endpoint.K": [True, 100.0]}, "endpoint.K"),
    ({"endpoint.B": ["a", 20.0]}, "endpoint.B"),
    ({"sweep": [{"label": "a", "virtual.r": "x"}]}, "virtual.r"),
    ({"nullspace.enabled": 1}, "nullspace.enabled"),
    # wrong shape
    ({"endpoint.M": [1.0, 1.0, 1.0]}, "endpoint.M"),
    ({"virtual.K": [[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]]}, "virtual.K"),
    ({"virtual.B": [[1.0, 0.0], [0.0]]}, "virtual.B"),
    ({"q0": [0.0, 0.0, 0.0]}, "q0"),
    ({"object.position": [0.15]}, "object.position"),
    ({"endpoint": 5}, "endpoint"),
    ({"sweep": [1]}, "sweep"),
    # out of range
    ({"virtual.r": -0.3}, "virtual.r"),
    ({"virtual.r": 0.0}, "virtual.r"),
    ({"dt": 0.0}, "dt"),
    ({"duration": 0.0}, "duration"),
    ({"nullspace.damping": -1.0}, "nullspace.damping"),
    # robot
    ({"robot": DELETE}, "robot"),
    ({"robot": "puma560"}, "robot"),
    # required tables and fields
    ({"object": DELETE}, "object"),
    ({"endpoint": DELETE}, "endpoint"),
    ({"virtual.K": DELETE}, "virtual.K"),
    ({"object.motion": DELETE}, "object.motion"),
    ({"object.motion": "teleport"}, "object.motion"),
    ({"object.position": DELETE}, "object.position"),
    ({"object": {"motion": "oscillate", "period": 2.0}}, "object.amplitude"),
    ({"object": {"motion": "path", "speed": 0.1}}, "object.waypoints"),
    # a field the motion does not use
    ({"object.amplitude": 0.3}, "object.amplitude"),
    ({"object": {"motion": "oscillate", "amplitude": 0.3, "period": 2.0, "position": [0.1, 0.0]}}, "object.position"),
    # the control law cannot use it (eq. 9 needs M_e > 0; eq. 14 needs M_e + R(φ) M_o > 0)
    ({"endpoint.M": [1.0, -1.0]}, "endpoint.M"),
    ({"endpoint.M": [[1.0, 2.0], [2.0, 1.0]]}, "endpoint.M"),  # eigenvalues 3, −1
    ({"virtual.M": [-1.0, -1.0]}, "virtual.M"),  # M_e + M_o = 0
    ({"virtual.M": [1.0, 1.0], "virtual.phi_deg": 180.0}, "virtual.M"),  # R(180°) M_o = −M_e
    ({"virtual.adaptive": dict(ADAPTIVE, M_max=[-1.0, 0.5])}, "virtual.adaptive"),  # eq. 23: M_o < 0
    # eq. 23 reaches M_o = M_max at the centre: R(180°) diag(1.5) makes M_e + M_o = −0.5 kg there
    ({"virtual.adaptive": dict(ADAPTIVE, M_max=[1.5, 1.5]), "virtual.phi_deg": 180.0}, "virtual.adaptive.M_max"),
]


@pytest.mark.parametrize("changes, key", BAD, ids=[f"{k}-{i}" for i, (_, k) in enumerate(BAD)])
def test_invalid_preset_names_file_and_key(changes, key):
    with pytest.raises(PresetError) as info:
        preset.from_dict(edited(changes), "bad.toml")
    message = str(info.value)
    assert message.startswith("bad.toml")
    assert f": {key}: " in message
    assert "\n" not in message


def test_invalid_sweep_entry_names_the_entry():
    raw = edited({"sweep": [{"label": "ok"}, {"label": "b", "virtual.Kx": [1.0, 1.0]}]})
    with pytest.raises(PresetError, match=r"^bad\.toml sweep\[1\]: virtual\.Kx: "):
        preset.from_dict(raw, "bad.toml")


def test_override_is_validated_like_the_file():
    with pytest.raises(PresetError, match=r"^fig9\.toml: virtual\.K: "):
        preset.load("fig9", {"virtual.K": "abc"})


def test_override_wins_over_every_sweep_entry():
    # docs/design.md §6: --set applies to every sweep case, also to a key the sweep itself varies.
    cases = preset.load("fig9", {"virtual.B": [50.0, 50.0]}).cases
    assert len(cases) == 3
    assert all(diag(c.params.virtual.B) == [50.0, 50.0] for c in cases)


VALID_TOML = (
    'robot = "planar4"\nduration = 1.0\n'
    "[endpoint]\nM = [1.0, 1.0]\nB = [20.0, 20.0]\nK = [100.0, 100.0]\n"
    "[virtual]\nr = 0.3\nM = [0.5, 0.5]\nB = [10.0, 10.0]\nK = [50.0, 50.0]\n"
    '[object]\nmotion = "step"\nposition = [0.15, 0.0]\n'
)


@pytest.mark.parametrize("file_name", ["mine.toml", "my preset.toml"])
def test_title_defaults_to_the_file_name(tmp_path, file_name):
    # docs/design.md §4: optional `title`, default the file name: its stem, as for the shipped files.
    path = tmp_path / file_name
    path.write_text(VALID_TOML + '[[sweep]]\nlabel = "one"\n')
    loaded = preset.load(str(path))
    stem = file_name.removesuffix(".toml")
    assert loaded.base.title == stem
    assert [case.title for case in loaded.cases] == [stem]


def test_file_that_is_not_utf8_is_named(tmp_path):
    # TOML is UTF-8; a Latin-1 file is an invalid preset, to be refused like any other (PresetError).
    path = tmp_path / "latin.toml"
    path.write_bytes(('title = "caf\u00e9"\n' + VALID_TOML).encode("latin-1"))
    with pytest.raises(PresetError, match=r"^latin\.toml"):
        preset.load(str(path))


def test_bad_file_on_disk_is_named(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text(VALID_TOML + "speeed = 2\n")  # lands in [object]
    with pytest.raises(PresetError, match=r"^mine\.toml: object\.speeed: unknown key"):
        preset.load(str(path))


def test_file_that_is_not_toml_is_named(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text("robot = planar4 = \n")
    with pytest.raises(PresetError, match=r"^broken\.toml: "):
        preset.load(str(path))
