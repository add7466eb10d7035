"""docs/api.md documents every public name, and is what the docstrings say (scripts/api_reference.py)."""

import runpy
from pathlib import Path

import vbic_demo as vb

ROOT = Path(__file__).resolve().parent.parent


def test_docs_api_has_a_section_for_every_public_name():
    page = (ROOT / "docs" / "api.md").read_text()
    for name in vb.__all__:
        assert f"### `vb.{name}`" in page, name


def test_docs_api_page_is_the_docstrings():
    reference = runpy.run_path(str(ROOT / "scripts" / "api_reference.py"))
    assert (ROOT / "docs" / "api.md").read_text() == reference["render"](), "run python scripts/api_reference.py"
