"""Every tuning constant of the web app says why it has its value, in a comment beside it.

A tuning constant is a module-level UPPER_CASE name bound to a number (or a tuple of numbers) in
``app/web/``; its comment is on its line or on the line just above. The measurements that chose the
values are in docs/performance.md, whose table names each of the scheduler's and the worker's.
"""

from __future__ import annotations

import ast
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
WEB = REPO / "app" / "web"


def _numeric(node: ast.AST) -> bool:
    if isinstance(node, ast.Constant):
        return isinstance(node.value, (int, float)) and not isinstance(node.value, bool)
    if isinstance(node, ast.UnaryOp):
        return _numeric(node.operand)
    if isinstance(node, ast.BinOp):
        return _numeric(node.left) and _numeric(node.right)
    if isinstance(node, ast.Tuple):
        return all(_numeric(e) for e in node.elts)
    return False


def tuning_constants(source: str) -> list[tuple[list[str], int, bool]]:
    """(names, line, has a comment) for each module-level UPPER_CASE numeric assignment in ``source``."""
    lines = source.splitlines()
    found = []
    for statement in ast.parse(source).body:
        if not isinstance(statement, ast.Assign) or not _numeric(statement.value):
            continue
        names = [n.id for t in statement.targets for n in ast.walk(t) if isinstance(n, ast.Name)]
        if names and all(n.isupper() for n in names):
            line = statement.lineno
            above = lines[line - 2].strip() if line > 1 else ""
            found.append((names, line, "#" in lines[line - 1] or above.startswith("#")))
    return found


def test_every_tuning_constant_in_app_web_has_its_why():
    bare = [
        f"{path.relative_to(REPO)}:{line}: {', '.join(names)}"
        for path in sorted(WEB.rglob("*.py"))
        for names, line, commented in tuning_constants(path.read_text())
        if not commented
    ]
    assert not bare, "tuning constants without a comment saying why:\n" + "\n".join(bare)


def test_the_check_tells_a_bare_constant_from_a_commented_one():
    source = "A = 1.0  # why\n# why B\nB = 2\nC, D = 0.5, 3\nE = 'text'\nf = 4\nG = -1e-3\n"
    assert [(names, commented) for names, _, commented in tuning_constants(source)] == [
        (["A"], True),
        (["B"], True),
        (["C", "D"], False),
        (["G"], False),
    ]


def test_docs_performance_names_each_live_tuning_constant():
    """The scheduler's and the worker's constants each have a row of measurements in docs/performance.md."""
    from vbic_demo.web.live import scheduler, worker

    text = (REPO / "docs" / "performance.md").read_text()
    names = [n for module in (scheduler, worker) for n in vars(module) if n.isupper() and not n.startswith("_")]
    chosen = [n for n in names if isinstance(getattr(scheduler, n, getattr(worker, n, None)), (int, float))]
    missing = [n for n in chosen if f"`{n}`" not in text]
    assert not missing, f"docs/performance.md has no row for {missing}"
