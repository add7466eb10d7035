"""Helpers shared by the real-browser tests: a free port, Chromium's flags, polling, chart read-outs."""

from __future__ import annotations

import os
import shutil
import socket
import time

import pytest

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--use-gl=angle",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
]
CLOSE_TOASTS_JS = """() => document.querySelectorAll(".mantine-Notification-closeButton").forEach(b => b.click())"""
# every uPlot chart of the page: its title, x scale and the first/last x of its data
CHARTS_JS = """() => Object.values((window.__viserTestpoints || {}).uplots || {}).map(({chart}) => {
    const t = chart.data[0] || [];
    return {title: chart.root.querySelector('.u-title')?.textContent || '',
            xmin: chart.scales.x.min, xmax: chart.scales.x.max,
            t0: t.length ? t[0] : null, t1: t.length ? t[t.length - 1] : null, n: t.length,
            last: chart.data.slice(1).map(d => d.length ? d[d.length - 1] : null),
            series: chart.series.slice(1).map(s => s.label)};
})"""


def chromium_available() -> bool:
    return bool(shutil.which("chromium")) or os.path.exists("/usr/bin/chromium")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for(predicate, timeout: float, what: str, period: float = 0.05):
    """Poll predicate() until it returns something truthy; fail with `what` after `timeout` s."""
    deadline = time.monotonic() + timeout
    while True:
        value = predicate()
        if value:
            return value
        if time.monotonic() > deadline:
            pytest.fail(f"timed out after {timeout:.0f} s waiting for {what}")
        time.sleep(period)
