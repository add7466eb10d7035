"""TOML from outside is read within limits, a size cap (1 MiB, never read whole) and a nesting
depth cap, each refused in one line naming the file (or the ``--set`` key)."""

import os
import tracemalloc

import pytest

from vbic_demo.exceptions import PresetError
from vbic_demo.scenario import preset, toml_file
from vbic_demo.scenario.resources import presets_dir

FIG9 = (presets_dir() / "fig9.toml").read_text()


def test_a_1_gib_preset_is_refused_without_being_read(tmp_path):
    # It used to be read whole (2.1 GB RSS). A sparse file: 1 GiB long, no disk used.
    path = tmp_path / "huge.toml"
    with open(path, "wb") as f:
        f.truncate(1 << 30)
    tracemalloc.start()
    try:
        with pytest.raises(PresetError, match=r"^huge\.toml: larger than 1 MiB"):
            preset.load(str(path))
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 4 * toml_file.MAX_BYTES  # at most the cap (+1 byte) was read


def test_a_preset_just_under_the_cap_still_loads(tmp_path):
    path = tmp_path / "padded.toml"
    padding = "#" * 1000 + "\n"
    text = FIG9 + padding * ((toml_file.MAX_BYTES - len(FIG9.encode())) // len(padding))
    path.write_text(text)
    assert os.path.getsize(path) <= toml_file.MAX_BYTES
    assert len(preset.load(str(path)).cases) == 3


@pytest.mark.parametrize(
    "text",
    [
        "K = " + "[" * 5000 + "]" * 5000,  # tomllib recursed once per bracket (RecursionError)
        "K = " + "{a = " * 40 + "1" + "}" * 40,  # inline tables
        "a" + ".a" * 40 + " = 1",  # dotted keys nest tables without any bracket
    ],
)
def test_nesting_deeper_than_the_cap_is_refused(tmp_path, text):
    path = tmp_path / "deep.toml"
    path.write_text(FIG9 + "\n[extra]\n" + text + "\n")
    with pytest.raises(PresetError) as caught:
        preset.load(str(path))
    assert str(caught.value).startswith("deep.toml: nested ") and "at most 16" in str(caught.value)


def test_brackets_inside_strings_and_comments_do_not_count():
    text = "title = \"[[[[[[[[[[[[[[[[[[[[\" # ]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]\nx = '''\n{{{{{{{{{{{{{{{{{{{{\n'''\n"
    assert toml_file.nesting_depth(text) == 0
    assert toml_file.parse(text, ValueError)["title"].startswith("[[[")


def test_a_set_value_is_toml_or_a_bare_word():
    fail = ValueError
    assert toml_file.parse_value("[70, 70]", fail) == [70, 70]
    assert toml_file.parse_value("step", fail) == "step"  # --set object.motion=step
    assert toml_file.parse_value("1\nw = 2", fail) == "1\nw = 2"  # not one value: a string, refused later by type
