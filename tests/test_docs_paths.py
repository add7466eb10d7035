"""The documentation points at real things: every file it names exists, every link resolves, every
section of docs/design.md cited anywhere is one of its numbered sections, and the README stays a
short page.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
PAGES = [README, *sorted((ROOT / "docs").rglob("*.md"))]
README_MAX_LINES = 150
SECTION = "\u00a7"

# A repository path as the docs write it: app/web/session.py, tests/reference.py, deploy/x.conf, ...
PATH = re.compile(r"(?<![\w./-])((?:app|tests|deploy|presets|robots|docs|scripts)/[\w./-]*[\w])")
LINK = re.compile(r"\]\(([^)\s]+)\)")  # [text](target)
CITED_SECTION = re.compile(r"design\.md\)?\s+" + SECTION + r"(\d+)")
HEADING = re.compile(r"^## (\d+)\. ", re.M)


def _rel(page: Path) -> str:
    return page.relative_to(ROOT).as_posix()


def named_paths(text: str) -> list[str]:
    """The repository paths a page names (a path with a file extension, or a script under scripts/);
    not a pattern with a placeholder in capitals, such as presets/NAME.toml."""
    found = []
    for match in PATH.finditer(text):
        path = match.group(1)
        placeholder = any(re.fullmatch(r"[A-Z_]{2,}", Path(part).stem) for part in path.split("/")[1:])
        if ("." in Path(path).name or path.startswith("scripts/")) and not placeholder:
            found.append(path)
    return found


@pytest.mark.parametrize("page", PAGES, ids=_rel)
def test_docs_name_only_files_that_exist(page):
    missing = [p for p in named_paths(page.read_text()) if not (ROOT / p).exists()]
    assert not missing, f"{_rel(page)} names files that do not exist: {', '.join(missing)}"


@pytest.mark.parametrize("page", PAGES, ids=_rel)
def test_docs_links_resolve(page):
    broken = []
    for target in LINK.findall(page.read_text()):
        if re.match(r"[a-z]+:", target) or target.startswith("#"):
            continue  # a web address, or an anchor in the same page
        if not (page.parent / target.split("#")[0]).exists():
            broken.append(target)
    assert not broken, f"{_rel(page)} links to missing files: {', '.join(broken)}"


def test_docs_cite_only_sections_design_md_has():
    sections = set(HEADING.findall((ROOT / "docs" / "design.md").read_text()))
    assert {"1", "4", "5", "6"} <= sections  # the law, the preset keys, the CSV, the command line
    cited = []
    files = [README] + [p for folder in ("app", "tests", "presets", "docs") for p in (ROOT / folder).rglob("*")]
    for path in files:
        if path.suffix in (".py", ".md", ".toml"):
            text = path.read_text(errors="replace")
            cited += [(path.relative_to(ROOT).as_posix(), n) for n in CITED_SECTION.findall(text)]
    assert cited, "no citation of docs/design.md found: the pattern is wrong"
    wrong = [f"{where}: {SECTION}{n}" for where, n in cited if n not in sections]
    assert not wrong, "citations of sections docs/design.md does not have: " + ", ".join(wrong)


def test_docs_readme_is_short_and_keeps_its_test_command():
    lines = README.read_text().splitlines()
    assert len(lines) <= README_MAX_LINES, f"README.md has {len(lines)} lines (at most {README_MAX_LINES})"
    assert "scripts/test" in lines, "README.md must give the test command `scripts/test` on a line of its own"
    assert (ROOT / "scripts" / "test").stat().st_mode & 0o111, "scripts/test must be executable"


def test_the_path_search_finds_what_a_page_names():
    text = (
        "see `app/web/session.py`, tests/reference.py and scripts/test; "
        "not presets/*.toml, presets/NAME.toml or robots/<name>.urdf"
    )
    assert named_paths(text) == ["app/web/session.py", "tests/reference.py", "scripts/test"]
