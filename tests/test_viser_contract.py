"""viser's internals the app uses, against the installed viser: one test per private name.

Each clause of ``viser_ext/contract.py`` runs on a real viser server; a failure names the private name
the installed viser changed. The contract also has to be able to fail (a clause whose name is gone is
reported by that name), and with it broken the app serves through viser's public API: it says so in
one line, and a tab still gets the arm's frames. No module outside ``app/web/viser_ext/`` (nor a test)
names a private viser attribute or module.
"""

from __future__ import annotations

import ast
import asyncio
import importlib
import pkgutil
import socket
from pathlib import Path

import pytest
import viser

from vbic_demo.bench.sessions import free_port
from vbic_demo.web import viser_ext
from vbic_demo.web.server.hosts import is_loopback
from vbic_demo.web.viser_ext import contract, frame_channel

from tabs import close, open_tab, read_until

REPO = Path(__file__).resolve().parents[1]
EXT = REPO / "app" / "web" / "viser_ext"


@pytest.fixture(scope="module")
def probe():
    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        yield contract.probe(server)
    finally:
        server.stop()


@pytest.mark.parametrize("clause", contract.CLAUSES, ids=[c.name for c in contract.CLAUSES])
def test_the_installed_viser_keeps(clause, probe):
    problems = contract.broken(probe, [clause])
    assert not problems, f"viser {viser.__version__} changed {clause.name}: {problems[0]}"


def test_a_name_gone_from_viser_breaks_its_clause_by_name(probe, monkeypatch):
    """The clauses read what viser has: take a name away and the clause fails, saying which."""
    monkeypatch.setattr(probe.server.scene, "_owner_id", 7)  # (this test's own reach into viser)
    monkeypatch.delattr(probe.server.gui, "_gui_input_handle_from_uuid")
    problems = contract.broken(probe)
    assert [p.split(":")[0] for p in problems] == ["_owner_id", "_gui_input_handle_from_uuid"], problems


def _private_uses(path: Path, names: set[str]) -> list[str]:
    found = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Attribute) and node.attr in names:
            found.append(f"{path.relative_to(REPO)}:{node.lineno}: .{node.attr}")
        modules = [a.name for a in node.names] if isinstance(node, ast.Import) else []
        if isinstance(node, ast.ImportFrom) and node.module:
            modules = [node.module, *(f"{node.module}.{a.name}" for a in node.names)]
        found += [
            f"{path.relative_to(REPO)}:{node.lineno}: {m}" for m in modules if m.startswith("viser") and "._" in m
        ]
    return found


def test_only_viser_ext_names_viser_s_private_names_and_lists_them_at_its_top():
    modules = [  # every module of the wall but the contract itself
        importlib.import_module(f"{viser_ext.__name__}.{m.name}")
        for m in pkgutil.iter_modules(viser_ext.__path__)
        if m.name != "contract"
    ]
    assert {m.__name__.rpartition(".")[2] for m in modules} >= {"pose_wire", "frame_channel", "gate", "messages"}
    listed = {name for module in modules for name in getattr(module, "PRIVATE", ())}
    clauses = {c.name for c in contract.CLAUSES}
    assert listed <= clauses, f"a private name used without a contract clause: {listed - clauses}"
    for module in modules:
        assert hasattr(module, "PRIVATE"), f"{module.__name__}: no PRIVATE tuple of the names it uses"
        top = ast.get_docstring(ast.parse(Path(module.__file__).read_text()))
        assert "Private viser names used here" in top, f"{module.__name__}: its docstring lists its private names"
        assert all(name.split(".")[-1] in top for name in module.PRIVATE), module.__name__
    attributes = {name for name in clauses if name.startswith("_")}
    attributes |= {"_client_state_from_id", "_handle_from_node_name", "_thread_executor", "_event_loop"}
    outside = [p for p in sorted((REPO / "app").rglob("*.py")) if EXT not in p.parents]
    outside += [p for p in sorted((REPO / "tests").glob("*.py")) if p.name != Path(__file__).name]
    uses = [use for path in outside for use in _private_uses(path, attributes)]
    assert not uses, "viser's private names outside app/web/viser_ext/:\n" + "\n".join(uses)


def test_without_the_contract_the_app_says_so_and_serves_frames_through_viser_s_public_api(serve, monkeypatch, capfd):
    """A clause that fails (as a changed viser's would): one line on stderr naming it, no frame on the
    private channel, and a tab still gets its panel and the arm's moving frames."""

    def gone(probe) -> None:
        raise contract.ContractBroken("_impl: gone in this viser")

    monkeypatch.setattr(contract, "CLAUSES", (*contract.CLAUSES, contract.Clause("_impl", gone)))
    monkeypatch.setattr(contract, "FAST", True)  # (restored after the test: the next server finds it again)
    written: list = []
    monkeypatch.setattr(frame_channel, "write", lambda to, m: written.append(m) or True)
    srv = serve("fig4")
    line = [x for x in capfd.readouterr().err.splitlines() if "public API" in x]
    assert len(line) == 1 and "_impl: gone in this viser" in line[0], line
    assert not contract.fast()

    async def scenario() -> tuple[int, int]:
        tab = await open_tab(srv)
        poses: list = []
        tab.on_message.append(
            lambda m: m["type"] in ("SetPositionMessage", "SetOrientationMessage") and poses.append(m)
        )
        try:
            moved = await read_until(tab, lambda: len({m["name"] for m in poses}) >= 2, 20.0)
        finally:
            await close(tab)
        return moved, len(written)

    moved, private = asyncio.run(scenario())
    assert moved, "no node of the arm moved on the public path"
    assert private == 0, "a frame went out on the private channel with the contract broken"


def test_without_the_contract_the_app_refuses_to_serve_other_machines(monkeypatch):
    """With viser's contract broken no Origin check or input gate runs: a --host other than the loopback
    is refused in one line naming --host (the CLI's exit 2), and no server is left listening."""
    from vbic_demo.exceptions import UsageError
    from vbic_demo.web.server.server import DemoServer

    def gone(probe) -> None:
        raise contract.ContractBroken("_impl: gone in this viser")

    monkeypatch.setattr(contract, "CLAUSES", (*contract.CLAUSES, contract.Clause("_impl", gone)))
    monkeypatch.setattr(contract, "FAST", True)
    port = free_port()
    with pytest.raises(UsageError, match=r"^--host 0\.0\.0\.0: .*this machine only") as refused:
        DemoServer(host="0.0.0.0", port=port, preset="fig4")
    assert "\n" not in str(refused.value)
    with socket.socket() as again:  # the refused server closed its port
        again.bind(("0.0.0.0", port))


@pytest.mark.parametrize(
    "host, loopback",
    [
        ("127.0.0.1", True),
        ("localhost", True),
        ("::1", True),
        ("[::1]", True),
        ("127.0.0.2", True),
        ("0.0.0.0", False),
        ("::", False),
        ("", False),
        ("192.168.1.5", False),
        ("example.org", False),
    ],
)
def test_loopback_hosts_are_this_machine_s_only(host, loopback):
    assert is_loopback(host) is loopback
