"""``vbic-demo bench --sessions N``: N headless tabs on one server, each its own simulation.

Reports each session's real-time factor (simulated seconds per wall second at
speed 1, measured by the session itself over its last window), the frames each
tab received, the process CPU, and the time from launch to page served.
"""

from __future__ import annotations

import asyncio
import resource
import socket
import statistics
import subprocess
import sys
import time
import urllib.request

from .server import DemoServer
from .ws_client import HeadlessClient


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _cpu_seconds() -> float:
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def launch_to_page_seconds() -> float:
    """Wall time from starting ``vbic-demo`` (a fresh process, imports included) to the page served."""
    port = free_port()
    t0 = time.perf_counter()
    process = subprocess.Popen(
        [sys.executable, "-m", "vbic_demo", "--port", str(port)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    try:
        while time.perf_counter() - t0 < 30.0:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=1) as response:
                    if response.status == 200 and response.read():
                        return time.perf_counter() - t0
            except OSError:
                time.sleep(0.02)
        return float("nan")
    finally:
        process.terminate()
        process.wait(10)


async def _tabs(server: DemoServer, n: int, seconds: float) -> list[tuple[float, float, int, int]]:
    """Open n tabs, read for ``seconds``; per session (rtf, sim t, frames, bytes) before they close."""
    tabs = [HeadlessClient(server.port) for _ in range(n)]
    for tab in tabs:
        await tab.__aenter__()
    try:
        await asyncio.gather(*(tab.read_for(0.5) for tab in tabs))  # learn the controls
        # Moving objects, so every session's arm and sphere are busy (oscillate through the sphere).
        await asyncio.gather(*(tab.set_control("Motion", "oscillate") for tab in tabs))
        await asyncio.gather(*(tab.read_for(seconds) for tab in tabs))
        sessions = list(server.sessions.values())
        return [(s.pacing.rtf, s.sim.t, tab.frames, tab.bytes) for s, tab in zip(sessions, tabs)]
    finally:
        for tab in tabs:
            await tab.__aexit__(None, None, None)


def bench_sessions(n: int, seconds: float) -> int:
    launch = launch_to_page_seconds()
    server = DemoServer(port=free_port())
    try:
        warmup = 2.5  # the sessions' RTF window is 2 s
        cpu0, wall0 = _cpu_seconds(), time.perf_counter()
        stats = asyncio.run(_tabs(server, n, warmup + seconds))
        wall, cpu = time.perf_counter() - wall0, _cpu_seconds() - cpu0
        for i, (rtf, sim_t, frames, nbytes) in enumerate(stats):
            print(
                f"session {i:2d} rtf {rtf:.3f}  sim t {sim_t:6.2f} s  "
                f"frames {frames / wall:5.1f}/s  {nbytes / wall / 1024:6.0f} KiB/s"
            )
        rtfs = [s[0] for s in stats]
        print(f"launch to page served {launch:.2f} s (target <= 2 s)")
        print(
            f"summary: {len(stats)} sessions, rtf min {min(rtfs):.3f} median {statistics.median(rtfs):.3f}, "
            f"process CPU {100 * cpu / wall:.0f}% of one core (target: all rtf >= 0.98)"
        )
    finally:
        server.close()
    return 0
