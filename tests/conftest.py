"""Shared fixtures: a cached runner, so a preset case simulated for one test is reused by the next;
``serve``, a demo server closed after the test; ``chromium``, one headless browser per test process;
``--screenshot PATH``, where the browser test saves its picture (default: a temporary folder).

Every test that drives Chromium is marked ``browser`` (pyproject.toml declares it; ``--strict-markers``):
``pytest -m "not browser"`` is the inner loop. A test using the ``chromium`` fixture without it stops the
run at collection.

The tests that use ``chromium`` run first, each file's in one xdist group (one process, one after
another), so one browser per process serves them; it is closed after the last, before any test runs
its own asyncio loop (Playwright's sync API keeps one running in the main thread while it is open).
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

import pytest

from vbic_demo.run import runner
from vbic_demo.scenario import preset

from browser_util import CHROMIUM, CLOSE_TOASTS_JS, Chromium, chromium_available
from polling import wait_until

_RUNS: dict = {}
# One physics worker per test process (the suite runs two processes on two cores); servers the tests start
# as subprocesses inherit it. VBIC_DEMO_WORKERS is the server's own knob for servers sharing a machine.
os.environ.setdefault("VBIC_DEMO_WORKERS", "1")
# numba's cache for the tests (and the servers they start) under the temporary folder, not the user's
# ~/.cache (app/physics/compile_cache.py): compiled once per machine, shared by every test process.
os.environ.setdefault("NUMBA_CACHE_DIR", os.path.join(tempfile.gettempdir(), "vbic-demo-tests-numba"))


def pytest_addoption(parser):
    parser.addoption(
        "--screenshot",
        metavar="PATH",
        default=None,
        help="save the browser test's screenshot here (the README's: docs/screenshot.png)",
    )


@pytest.fixture
def screenshot_path(request, tmp_path):
    """Where the browser test saves its screenshot: --screenshot PATH, else a temporary folder."""
    chosen = request.config.getoption("--screenshot")
    return Path(chosen) if chosen else tmp_path / "screenshot.png"


@pytest.fixture(scope="session")
def simulate():
    """simulate(name, overrides=None, case=0, duration=None) -> RunResult (cached; do not modify .data)."""

    def run(name: str, overrides: dict | None = None, case: int = 0, duration: float | None = None):
        key = (name, repr(sorted((overrides or {}).items())), case, duration)
        if key not in _RUNS:
            _RUNS[key] = runner.run_case(preset.load(name, overrides).cases[case], duration)
        return _RUNS[key]

    return run


@contextlib.contextmanager
def _serving():
    from vbic_demo.bench.sessions import free_port
    from vbic_demo.web.server.server import DemoServer

    servers = []

    def start(preset: str = "fig4", **options) -> DemoServer:
        servers.append(DemoServer(host="127.0.0.1", port=free_port(), preset=preset, **options))
        return servers[-1]

    try:
        yield start
    finally:
        for srv in servers:
            srv.close()


@pytest.fixture
def serve():
    """serve(preset="fig4", **options) -> a DemoServer on a free port, closed after the test."""
    with _serving() as start:
        yield start


@pytest.fixture(scope="module")
def serve_module():
    """``serve`` for a module's tests to share: its servers are closed after the module."""
    with _serving() as start:
        yield start


_CHROMIUM = Chromium()


@pytest.fixture(scope="session")
def chromium():
    """The test process's headless Chromium: ``with chromium.page(url, viewport) as page:``."""
    if not chromium_available():
        if os.environ.get("CI"):
            pytest.fail(f"chromium not found at {CHROMIUM} (CI runs the browser tests)")
        pytest.skip("chromium is not installed (the browser tests run in CI)")
    return _CHROMIUM


@pytest.fixture(scope="module")
def app(request, serve_module):
    """A browser test module's one server, of the module's ``PRESET``."""
    return serve_module(request.module.PRESET)


@pytest.fixture(scope="module")
def page(request, app, chromium):
    """One Chromium page on ``app`` at the module's ``VIEWPORT``, once the server has its session."""
    with chromium.page(app.url, request.module.VIEWPORT) as pg:
        wait_until(lambda: len(app.sessions) == 1, 30, "the browser's session")
        yield pg


@pytest.fixture(scope="module")
def session(request, app, page):
    """That page's session once it steps (within the module's ``SLOW_S``), the page's toasts closed."""
    (s,) = app.sessions.values()
    wait_until(lambda: s.last_sample, request.module.SLOW_S, "the simulation to step")
    page.evaluate(CLOSE_TOASTS_JS)
    return s


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items):
    """The browser tests first, one xdist group per file (a file's tests share a page or a server and run
    one after another in one process; two files can run in two processes at once)."""
    browser = [item for item in items if "chromium" in item.fixturenames]
    unmarked = [item.nodeid for item in browser if item.get_closest_marker("browser") is None]
    if unmarked:  # (before -m deselects anything: a browser test must not slip into the inner loop)
        raise pytest.UsageError(f"these tests start Chromium without @pytest.mark.browser: {', '.join(unmarked)}")
    for item in browser:
        item.add_marker(pytest.mark.xdist_group(f"browser:{item.path.name}"))
    items[:] = browser + [item for item in items if "chromium" not in item.fixturenames]


@pytest.hookimpl(wrapper=True)
def pytest_runtest_teardown(item, nextitem):
    """Close the browser once the next test does not use it (its fixtures are torn down by then)."""
    try:
        return (yield)
    finally:
        if nextitem is None or "chromium" not in nextitem.fixturenames:
            _CHROMIUM.close()


def pytest_sessionstart(session) -> None:
    """Compile the physics into the tests' cache before any test (a server a test starts then never
    compiles it first, and says nothing of it on its stderr): a no-op while the cache is current. The
    whole-run loop too, which a figure or a headless run steps in: compiled by the first Reproduce, it
    took more than the figure tests' 120 s on a loaded machine (load 40 on 2 cores)."""
    from vbic_demo.physics import compile_cache, planar_kernel, run_kernel

    planar_kernel.prepare()
    if not compile_cache.is_compiled(run_kernel.NAME, run_kernel.sources()):
        runner.run_case(preset.load("fig4").cases[0], 0.05)  # (a few steps: the loop compiled, then cached)
