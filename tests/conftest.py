"""Shared fixtures: a cached runner, so a preset case simulated for one test is reused by the next;
``--screenshot PATH``, where the browser test saves its picture (default: a temporary folder)."""

from __future__ import annotations

from pathlib import Path

import pytest

from vbic_demo.run import runner
from vbic_demo.scenario import preset

_RUNS: dict = {}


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
