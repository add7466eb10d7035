"""The import graph of ``app/``: layers and rooms import one way only, and nothing has an import cycle.

Read from the source with ``ast`` (every ``import`` and ``from … import``, at module level or inside a
function), so a lazy import counts as much as a top-level one. The direction (an arrow is "imports"):

    cli (with cli_values, cli_kit, cli_signals), api → record → bench → web → run → physics → scenario → base
    web: server → session → panel → scene → live → viser_ext

``panel``, ``scene`` and ``live`` are siblings under ``session``; the order among them fixes the only way
they may lean on each other (the panel's read-outs name the live pacing's window, nothing runs back).
``live`` imports no viser at all, not even through another module: its worker processes never load it.
"""

from __future__ import annotations

import ast
from collections.abc import Iterator
from pathlib import Path

APP = Path(__file__).resolve().parents[1] / "app"
ROOT = "vbic_demo"

# top to bottom: a module may import its own layer or one below it
LAYERS = (
    ("cli", "cli_values", "cli_kit", "cli_signals", "__main__", "api"),
    ("record",),
    ("bench",),
    ("web",),
    ("run",),
    ("physics",),
    ("scenario",),
    ("exceptions", "mat2", "matn", "colours"),
)
ROOMS = ("server", "session", "panel", "scene", "live", "viser_ext")


def module_name(path: Path) -> str:
    parts = [ROOT, *path.relative_to(APP).with_suffix("").parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {module_name(p): p for p in sorted(APP.rglob("*.py"))}


def imports(name: str) -> Iterator[str]:
    """Every module ``name`` imports: ``vbic_demo`` ones resolved to a module of MODULES, others as written."""
    path = MODULES[name]
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            yield from (alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                base = ".".join([*anchor, *([base] if base else [])])
            for alias in node.names:  # "from . import x": x may be a module
                yield f"{base}.{alias.name}" if f"{base}.{alias.name}" in MODULES else base


GRAPH = {name: sorted(set(imports(name))) for name in MODULES}


def internal(name: str) -> list[str]:
    return [m for m in GRAPH[name] if m in MODULES]


def unit(name: str, depth: int) -> str:
    """The layer (depth 1) or web room (depth 2) of a module: ``vbic_demo.web.live.worker`` → ``live``."""
    parts = name.split(".")
    return parts[depth] if len(parts) > depth else ""


def layer_rank(name: str) -> int:
    return next(i for i, layer in enumerate(LAYERS) if unit(name, 1) in layer)


def test_every_module_is_in_a_layer_and_every_web_module_in_a_room():
    assert {unit(m, 1) for m in MODULES} - {""} <= {u for layer in LAYERS for u in layer}
    web = [m for m in MODULES if unit(m, 1) == "web" and m != f"{ROOT}.web"]
    assert web, "no web modules found"
    assert {unit(m, 2) for m in web} == set(ROOMS), "every room exists and nothing lies outside one"
    for room in ROOMS:
        doc = ast.get_docstring(ast.parse(MODULES[f"{ROOT}.web.{room}"].read_text()))
        assert doc and "\n" not in doc.strip(), f"web/{room}/__init__.py: a one-line docstring of its purpose"


def test_layers_import_downward_only():
    wrong = [
        f"{name} imports {dep}"
        for name in MODULES
        if unit(name, 1)
        for dep in internal(name)
        if unit(dep, 1) and layer_rank(dep) < layer_rank(name)
    ]
    assert not wrong, "an import runs back up the layers:\n" + "\n".join(wrong)


def test_web_rooms_import_in_their_order():
    web = [m for m in MODULES if unit(m, 1) == "web"]
    wrong = [
        f"{name} imports {dep}"
        for name in web
        for dep in internal(name)
        if unit(dep, 1) == "web" and unit(name, 2) and ROOMS.index(unit(dep, 2)) < ROOMS.index(unit(name, 2))
    ]
    assert not wrong, "an import runs back up the rooms (" + " → ".join(ROOMS) + "):\n" + "\n".join(wrong)


def test_live_loads_no_viser_even_indirectly():
    live = [m for m in MODULES if unit(m, 1) == "web" and unit(m, 2) == "live"]
    assert live
    for start in live:
        seen, todo = set(), [start]
        while todo:
            name = todo.pop()
            if name in seen:
                continue
            seen.add(name)
            viser = [m for m in GRAPH[name] if m == "viser" or m.startswith("viser.")]
            assert not viser, f"{start} loads viser through {name}"
            todo.extend(internal(name))


def cycle_from(graph: dict[str, list[str]]) -> list[str] | None:
    """One cycle of ``graph`` (as a path back to its start), or None: a depth-first search."""
    state: dict[str, int] = {}  # 1 on the current path, 2 done
    path: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        path.append(node)
        for nxt in graph[node]:
            if state.get(nxt) == 1:
                return path[path.index(nxt) :] + [nxt]
            if nxt not in state and (found := visit(nxt)):
                return found
        path.pop()
        state[node] = 2
        return None

    for node in graph:
        if node not in state and (found := visit(node)):
            return found
    return None


def test_cycle_search_finds_a_cycle():
    assert cycle_from({"a": ["b"], "b": ["c"], "c": ["a"], "d": []}) == ["a", "b", "c", "a"]
    assert cycle_from({"a": ["b"], "b": [], "c": ["a", "b"]}) is None


def test_app_has_no_import_cycle():
    """No cycle anywhere in ``app/``, not even through a lazy import (e.g. ``run/compiled_step`` reads a
    ``Simulation`` it is handed and imports nothing of ``run/simulation``; ``api/runs`` draws its figure
    without ``api/figure``, which imports it; the CLI's SIGTERM guard is a module of its own)."""
    cycle = cycle_from({m: internal(m) for m in MODULES})
    assert cycle is None, "an import cycle: " + " → ".join(cycle)


MAX_LINES = 400  # one concept per module: past this, a module holds two


def test_no_module_in_app_is_over_400_lines():
    long = {str(p.relative_to(APP)): n for p in MODULES.values() if (n := len(p.read_text().splitlines())) > MAX_LINES}
    assert not long, f"modules over {MAX_LINES} lines (split them by concept): {long}"


def _top_level_names(tree: ast.Module) -> set[str]:
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)) and node in tree.body:
            names.add(node.name)
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            names.update((a.asname or a.name).split(".")[0] for a in node.names)
        elif isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
            names.add(node.id)
    return names


def test_every_web_and_bench_module_says_what_it_exports():
    """Each module of web/ and bench/ has an ``__all__`` (its public names, for a reader and a type checker),
    and every name in it is one the module defines or imports."""
    wrong = []
    for name, path in MODULES.items():
        if unit(name, 1) not in ("web", "bench") or path.name == "__init__.py":
            continue
        tree = ast.parse(path.read_text(), str(path))
        exported = [
            ast.literal_eval(node.value)
            for node in tree.body
            if isinstance(node, ast.Assign) and any(getattr(t, "id", "") == "__all__" for t in node.targets)
        ]
        if not exported:
            wrong.append(f"{name}: no __all__")
        elif unknown := set(exported[0]) - _top_level_names(tree):
            wrong.append(f"{name}: __all__ names what it does not have: {sorted(unknown)}")
    assert not wrong, "\n".join(wrong)
