"""Shared fixtures: a cached runner, so a preset case simulated for one test is reused by the next."""

from __future__ import annotations

import pytest

from vbic_demo.run import runner
from vbic_demo.scenario import preset

_RUNS: dict = {}


@pytest.fixture(scope="session")
def simulate():
    """simulate(name, overrides=None, case=0, duration=None) -> RunResult (cached; do not modify .data)."""

    def run(name: str, overrides: dict | None = None, case: int = 0, duration: float | None = None):
        key = (name, repr(sorted((overrides or {}).items())), case, duration)
        if key not in _RUNS:
            _RUNS[key] = runner.run_case(preset.load(name, overrides).cases[case], duration)
        return _RUNS[key]

    return run
