"""docs/design.md states the whole contract: every declared preset key, every CSV column, every command
and flag of the command line and every name of the Python API is named in its section, so one added to
the code and not to the contract fails here, naming it.
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

import pytest

from vbic_demo import cli
from vbic_demo.run import runner
from vbic_demo.scenario import keys, preset
from vbic_demo.scenario.law import Law
from vbic_demo.scenario.motions import MOTIONS
from vbic_demo.scenario.params import NullSpace
from vbic_demo.scenario.sensor import SENSORS
from vbic_demo.scenario.whole_arm import WholeArm

CONTRACT_PAGE = Path(__file__).resolve().parent.parent / "docs" / "design.md"


def section(number: int) -> str:
    """The text of docs/design.md's section ``## number.`` up to the next one."""
    text = CONTRACT_PAGE.read_text()
    match = re.search(rf"^## {number}\. .*?(?=^## \d+\. |\Z)", text, re.M | re.S)
    assert match, f"docs/design.md has no section '## {number}.'"
    return match.group(0)


def declared_tables() -> list[tuple[str, type]]:
    """(table, class) for every table whose keys are declared with ``keys.key``."""
    tables = [("object", cls) for cls in MOTIONS.entries.values()]
    tables += [("sensor", cls) for cls in SENSORS.entries.values()]
    tables += [("nullspace", NullSpace), ("whole_arm", WholeArm), ("law", Law), *preset.SECTIONS.items()]
    return tables


@pytest.mark.parametrize("table, cls", declared_tables(), ids=lambda v: v if isinstance(v, str) else v.__name__)
def test_docs_design_names_every_declared_preset_key(table, cls):
    text = section(4)
    assert f"[{table}]" in text, f"docs/design.md §4 does not name the table [{table}]"
    missing = [name for name in keys.keys(cls) if f"`{name}`" not in text and f" {name}`" not in text]
    assert not missing, f"docs/design.md §4 does not name [{table}] keys: {', '.join(missing)}"


def test_docs_design_names_every_selector_value():
    text = section(4)
    for registry in (MOTIONS, SENSORS):
        for name in registry.names:
            assert f'"{name}"' in text, (
                f"docs/design.md §4 does not name {registry.table}.{registry.selector} = {name!r}"
            )


def _csv_header(dim: int, joints: int) -> list[str]:
    base = runner.columns_for(dim, runner.BASE_COLUMNS)
    extra = runner.columns_for(dim, runner.EXTRA_COLUMNS)
    return ["case", "label", *base, *(f"q{i + 1}" for i in range(joints)), *extra]


def test_docs_design_gives_the_csv_header_of_a_planar_run():
    listed = re.search(r"^\s+(case,\S+)$", section(5), re.M)
    assert listed, "docs/design.md §5 has no header line starting 'case,'"
    head, _, tail = listed.group(1).partition(",q1,…,qn,")
    header = _csv_header(2, 0)
    n_base = 2 + len(runner.BASE_COLUMNS)
    assert head.split(",") == header[:n_base] and tail.split(",") == header[n_base:]


def test_docs_design_names_every_3d_column():
    text = section(5)
    extra = set(_csv_header(3, 0)) - set(_csv_header(2, 0))
    missing = sorted(c for c in extra if f"`{c}" not in text and f" {c}," not in text and f" {c}`" not in text)
    assert not missing, f"docs/design.md §5 does not name the 3-D columns {missing}"


def _flags(command: cli.Command) -> list[str]:
    """The long options of one command, from its own ``flags`` declaration."""
    parser = argparse.ArgumentParser(prog=command.name, add_help=False)
    command.flags(parser)
    return sorted(set(re.findall(r"(?<![\w-])--[a-z][\w-]*", parser.format_usage())))


def test_docs_design_names_every_command_and_flag():
    text = section(6)
    for command in cli.COMMANDS:
        assert f"`{command.name}" in text, f"docs/design.md §6 does not name the command {command.name}"
        missing = [flag for flag in _flags(command) if flag not in text]
        assert not missing, f"docs/design.md §6 does not name {command.name}'s flags {missing}"


def test_docs_design_names_every_public_api_name():
    import vbic_demo

    text = section(7)
    missing = [name for name in vbic_demo.__all__ if f"`{name}" not in text]
    assert not missing, f"docs/design.md §7 does not name {missing} of vbic_demo.__all__"
