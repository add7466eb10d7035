"""The repository cites only itself: no design file, sibling folder or tracker number from outside it.

Code, tests, presets, robots, docs and scripts cite ``docs/design.md`` (by its numbered sections) or the
paper's equation numbers; a reader who has only this repository can follow every reference.
"""

import re
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FOLDERS = ("app", "tests", "presets", "robots", "docs", "scripts", "deploy", ".ci")
FILES = ("README.md", "pyproject.toml")
SECTION = "\u00a7"  # the section sign, spelled out so this file does not match its own search

# Each pattern is written so that it does not match its own source text.
OUTSIDE = {
    "the outside design file": re.compile(r"\bD[E]SIGN\b"),
    "a sibling folder": re.compile(r"\.\.[/\\]shared|/work[/]"),
    "a tracker number": re.compile(r"\b[Ii]ssues?\s*#?[0-9]|\bPR\s*#[0-9]|(?<![\w/])#[0-9]+\b(?=\))"),
}
# A section sign is fine as docs/design.md's own section: "docs/design.md §4", or inside that file.
OWN_SECTION = re.compile(r"design\.md\)?\s+" + SECTION + r"[0-9]")  # also a link: [..](docs/design.md) §4


def _tracked() -> list[Path]:
    """The files git tracks under FOLDERS and FILES (every file there when git is not at hand)."""
    try:
        out = subprocess.run(
            ["git", "ls-files", "-z", "--", *FOLDERS, *FILES], cwd=ROOT, capture_output=True, check=True
        ).stdout
        names = [n for n in out.decode().split("\0") if n]
    except (OSError, subprocess.CalledProcessError):
        names = []
    if names:
        return [ROOT / n for n in names if (ROOT / n).is_file()]
    found = [ROOT / f for f in FILES if (ROOT / f).is_file()]
    for folder in FOLDERS:
        found += [p for p in (ROOT / folder).rglob("*") if p.is_file() and "__pycache__" not in p.parts]
    return found


def _text(path: Path) -> str | None:
    try:
        return path.read_bytes().decode("utf-8")
    except UnicodeDecodeError:
        return None  # a binary file (PNG, mesh)


def outside_references(path: Path, text: str) -> list[str]:
    """Every line of ``text`` that cites something outside the repository, as "file:line: what: text"."""
    rel = path.relative_to(ROOT).as_posix()
    found = []
    for n, line in enumerate(text.splitlines(), 1):
        for what, pattern in OUTSIDE.items():
            if pattern.search(line):
                found.append(f"{rel}:{n}: {what}: {line.strip()}")
        if rel != "docs/design.md" and line.count(SECTION) > len(OWN_SECTION.findall(line)):
            found.append(f"{rel}:{n}: a section sign not of docs/design.md: {line.strip()}")
    return found


def test_no_file_cites_anything_outside_the_repository():
    files = _tracked()
    assert any(p.name == "README.md" for p in files) and any(p.suffix == ".py" for p in files)
    found = []
    for path in files:
        text = _text(path)
        if text is not None:
            found += outside_references(path, text)
    assert not found, "references outside the repository:\n" + "\n".join(found)


def test_the_search_names_the_file_and_line_of_each_kind_of_reference():
    # Each kind the test must catch, built from pieces so this file itself stays clean.
    design, sign = "DES" + "IGN", SECTION
    lines = [
        f"x = 1  # as in {design} {sign}2",
        "see ../" + "shared/notes.md",
        "fixed in is" + "sue 10",
        f"a bare section sign: {sign}4",
        f"fine: docs/design.md {sign}4, [design.md](design.md) {sign}2 and eq. 14",
    ]
    got = outside_references(ROOT / "app" / "example.py", "\n".join(lines))
    assert [g.split(":")[:2] for g in got] == [["app/example.py", str(n)] for n in (1, 1, 2, 3, 4)]
