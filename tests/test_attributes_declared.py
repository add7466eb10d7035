"""Every attribute of a class in ``app/web/`` is declared in its ``__init__``: a reader finds a class's state
in one place.

Read from the source with ``ast``: an attribute a method assigns (``self.x = …``) must be assigned in the
class's ``__init__`` (or ``__post_init__``), annotated in its body, or declared by a base class. A mixin
(``Handlers``, ``Publishing``: halves of ``Session``) has its state declared by the ``__init__`` of the class
that mixes it in.
"""

from __future__ import annotations

import ast
from pathlib import Path

WEB = Path(__file__).resolve().parents[1] / "app" / "web"
INITS = ("__init__", "__post_init__")


def self_stores(function: ast.AST) -> list[tuple[str, int]]:
    """The attributes ``self.<name> = …`` (and ``+=``, tuple targets) assigned in ``function``, with their lines."""
    return [
        (n.attr, n.lineno)
        for n in ast.walk(function)
        if isinstance(n, ast.Attribute)
        and isinstance(n.ctx, ast.Store)
        and isinstance(n.value, ast.Name)
        and n.value.id == "self"
    ]


def classes(paths: list[Path]) -> dict[str, tuple[Path, ast.ClassDef]]:
    found: dict[str, tuple[Path, ast.ClassDef]] = {}
    for path in paths:
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.ClassDef):
                found[node.name] = (path, node)
    return found


def own_declared(cls: ast.ClassDef) -> set[str]:
    """What the class body declares itself: annotations, class attributes, methods, and ``__init__``'s stores."""
    names: set[str] = set()
    for statement in cls.body:
        if isinstance(statement, ast.AnnAssign) and isinstance(statement.target, ast.Name):
            names.add(statement.target.id)
        elif isinstance(statement, ast.Assign):
            names.update(t.id for t in statement.targets if isinstance(t, ast.Name))
        elif isinstance(statement, (ast.FunctionDef, ast.AsyncFunctionDef)):
            names.add(statement.name)
            if statement.name in INITS:
                names.update(name for name, _ in self_stores(statement))
    return names


def base_names(cls: ast.ClassDef) -> list[str]:
    return [b.id if isinstance(b, ast.Name) else b.attr for b in cls.bases if isinstance(b, (ast.Name, ast.Attribute))]


def undeclared(paths: list[Path], root: Path) -> list[str]:
    """``file:line: Class.attr first set in method`` for each attribute set outside ``__init__`` undeclared."""
    table = classes(paths)

    def declared(name: str, seen: frozenset[str] = frozenset()) -> set[str]:
        if name not in table or name in seen:
            return set()
        cls = table[name][1]
        names = own_declared(cls)
        for base in base_names(cls):  # what a base declares
            names |= declared(base, seen | {name})
        for other, (_, sub) in table.items():  # a mixin: what the classes mixing it in declare
            if name in base_names(sub) and other not in seen:
                names |= own_declared(sub)
        return names

    wrong = []
    for name, (path, cls) in table.items():
        names = declared(name)
        for method in cls.body:
            if isinstance(method, (ast.FunctionDef, ast.AsyncFunctionDef)) and method.name not in INITS:
                wrong += [
                    f"{path.relative_to(root)}:{line}: {name}.{attr} first set in {method.name}"
                    for attr, line in self_stores(method)
                    if attr not in names
                ]
    return wrong


def test_every_attribute_in_app_web_is_declared_in_init():
    wrong = undeclared(sorted(WEB.rglob("*.py")), WEB.parent)
    assert not wrong, "attributes first set outside __init__ (declare them there):\n" + "\n".join(wrong)


def test_the_check_finds_an_attribute_first_set_in_a_method(tmp_path):
    source = tmp_path / "m.py"
    source.write_text(
        "class Mixin:\n"
        "    def later(self):\n"
        "        self.shared = 1\n"
        "        self.stray = 2\n"
        "class A(Mixin):\n"
        "    def __init__(self):\n"
        "        self.shared = 0\n"
        "    def reset(self):\n"
        "        self.shared, self.hidden = 1, 2\n"
    )
    found = undeclared([source], tmp_path)
    assert [line.split(": ", 1)[1] for line in found] == [
        "Mixin.stray first set in later",
        "A.hidden first set in reset",
    ]
