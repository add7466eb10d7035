"""``vbic-demo bench --sessions N``: N headless tabs on one server, each its own simulation.

The server runs in this process; the N tabs (websocket clients, the object oscillating
through the sphere in each) run in two child processes, counting frames without decoding
them, as browsers would elsewhere, so they take little of the server's CPU (which is
reported apart: the viser process, the physics workers, the tabs). LATENCY_PROBES of them,
the tabs that measure the latency, have a process of their own at normal priority; the
others share one at a lower priority (a student's browser has a CPU of its own: the shared
nice-5 process, at 30 tabs, waited on the run queue 2.7x as long as it ran, and its part
of a probe's time could not be told from the server's). Prints, per session, the
lowest real-time factor (simulated s / wall s, speed 1, over 2-s windows, as its
worker measures it) during the measured period, the same as the tab's frames show it
(Δ simulated t of the frames / Δ wall), and the frames its tab received per second; the time from launch to page
served; the event → physics → frame latency (a drag sent by a tab until the first frame with
the LED moved towards it reaches it: DRAGS per probe tab); how soon a closed tab's session and thread are
freed (``closing``); the same sessions while one tab runs *Reproduce figure*,
and while one records 10 s (*Record*, against the 10 s just before); and
a summary with the server's CPU and the machine's load average (other
programs on the machine pollute every figure: rerun it on a quiet machine).
"""

from __future__ import annotations

import asyncio
import multiprocessing
import os
import socket
import statistics
import subprocess
import sys
import time
import urllib.request

import websockets

from ..web.live.scheduler import SCHEDULER
from ..web.server.server import DemoServer
from ..web.viser_ext.pose_wire import event_loop
from .background import busy_processes
from .closing import close_to_freed_seconds, closing_line
from .cpu_meter import CpuMeter
from .record_load import record_under_load
from .stalls import Stalls, percentile
from .ws_client import HeadlessClient

__all__ = ["CpuMeter", "DRAGS", "DRAG_M", "LATENCY_PROBES", "MOVED_M", "PROBES_NICE", "Reader", "SETTLE_S",
           "TABS_NICE", "Tabs", "WARMUP", "bench_sessions", "free_port", "latency_line",
           "launch_to_page_seconds"]  # fmt: skip

WARMUP = 2.5  # s after the tabs start oscillating, before measuring
LATENCY_PROBES = 5  # tabs that time drags (in a process of their own), the others only load the server
DRAGS, DRAG_M, SETTLE_S = 3, 0.05, 1.2  # drags per probe, each 5 cm, the LED left to settle 1.2 s before
# each: its filter (ω = 25 rad/s) then holds it within 1e-12 m of its target, and at 4 frames/s the last
# frame read shows that (0.5 s had left a frame of the LED still moving, 3 mm from where it was: the next
# drag's first frames were read as moving away from it, 200-550 ms "latencies" at 60 tabs)
MOVED_M = 1e-5  # m: the LED moved towards the drag by this much (30x what its filter leaves of the last one)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


TABS_NICE = 5  # the tabs' process runs at a lower priority: browsers run elsewhere, not on the server's cores
PROBES_NICE = 0  # the latency probes' process: it reads its 5 tabs' frames at once (little CPU)


def _load() -> str:
    return "load average {:.2f} {:.2f} {:.2f}".format(*os.getloadavg())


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
        try:
            process.wait(10)
        except subprocess.TimeoutExpired:  # a finding, not a reason to lose the bench's other lines
            process.kill()
            process.wait()
            print("launch: the launched server had not stopped 10 s after SIGTERM (killed)", flush=True)


# ----- the tabs (child process) -----
async def _learn(tab: HeadlessClient, timeout: float = 60.0) -> None:
    """Read until the tab's panel and scene are built (a loaded server may take seconds to build 60;
    the LED's handle, whose owner a drag names, can arrive after the panel)."""
    end = time.perf_counter() + timeout
    while "Motion" not in tab.controls or "Reproduce figure" not in tab.controls or not tab.owner:
        if time.perf_counter() > end:
            raise TimeoutError("a tab got no panel within 60 s")
        await tab.read_for(0.2)


async def _latency(tab: HeadlessClient) -> list[float]:
    """s from each of DRAGS drags sent (drag mode, the LED at rest before) to the first frame with the LED
    moved MOVED_M towards the drag's target: the frame showing the drag's physics. The LED follows a drag
    through its filter (``DraggedObject``, ω = 25 rad/s: 31 µm after one 1-ms step, 0.1 mm after three), so
    a frame answering the drag after one step shows it 31 µm on its way."""
    await tab.read_for(0.3)  # (decoded: where the oscillating LED is)
    await tab.set_control("Motion", "drag")  # the LED stops where it is
    times = []
    for k in range(DRAGS):
        await tab.read_for(SETTLE_S)  # its filter settles, and the last frame read shows it at rest
        if "/led" not in tab.positions:
            print("latency probe: the tab saw no LED position", flush=True)
            return [float("nan")]
        times.append(await _drag_latency(tab, DRAG_M if k % 2 == 0 else -DRAG_M))
    return times


async def _drag_latency(tab: HeadlessClient, dx: float) -> float:
    before = tab.positions["/led"][0]
    sent = time.perf_counter()
    await tab.drag("/led_gizmo", before[0] + dx, before[1])
    while time.perf_counter() - sent < 5.0:
        await tab.read_for(0.002)
        position, received = tab.positions.get("/led", (before, 0.0))
        if (position[0] - before[0]) * (1.0 if dx > 0 else -1.0) >= MOVED_M:
            return received - sent
    print("latency probe: no LED move seen", before, tab.positions.get("/led"), flush=True)
    return float("nan")


async def _tabs_main(port: int, n: int, conn) -> None:
    tabs = [HeadlessClient(port) for _ in range(n)]
    for tab in tabs:
        await tab.__aenter__()
    await asyncio.gather(*(_learn(tab) for tab in tabs))
    await asyncio.gather(*(tab.set_control("Motion", "oscillate") for tab in tabs))
    readers = {i: Reader(tab) for i, tab in enumerate(tabs)}
    conn.send("ready")
    try:
        while True:
            command = await asyncio.to_thread(conn.recv)
            if command == "counts":
                conn.send([(tab.frames, tab.bytes, time.perf_counter()) for tab in tabs])
            elif command == "latency":
                probes = []
                for i in range(n):
                    await readers[i].stop()
                    probes.extend(await _latency(tabs[i]))
                    await tabs[i].set_control("Motion", "oscillate")
                    readers[i] = Reader(tabs[i])
                conn.send(probes)
            elif command == "reproduce":
                await tabs[-1].set_control("Reproduce figure", True)
                conn.send("clicked")
            elif command == "close":
                break
    finally:
        await asyncio.gather(*(reader.stop() for reader in readers.values()))
        for tab in tabs:
            await tab.__aexit__(None, None, None)


class Reader:
    """A tab read (frames counted, not decoded) until ``stop``: by a flag, not by cancelling it (in
    Python 3.11 a cancel that lands as the read inside ``wait_for`` completes is lost, and the
    reader then reads on forever: the bench hung in its latency phase)."""

    def __init__(self, tab: HeadlessClient) -> None:
        self._stopping = False
        self._task = asyncio.create_task(self._run(tab))

    async def _run(self, tab: HeadlessClient) -> None:
        try:
            while not self._stopping:
                await tab.read_for(0.2, count_only=True)
        except websockets.ConnectionClosed:
            return  # the bench is closing its tabs

    async def stop(self) -> None:
        self._stopping = True
        await self._task


def _tabs_process(port: int, n: int, conn, nice: int = TABS_NICE) -> None:
    os.nice(nice)
    asyncio.run(_tabs_main(port, n, conn))


class Tabs:
    """The bench's tabs: the latency probes' process (started first: its tabs are the first sessions)
    and, for the others, the bulk's; each command goes to the process that has the tabs it names.
    ``probes``: how many of the n are probes (the bench's LATENCY_PROBES; a test times fewer drags)."""

    def __init__(self, port: int, n: int, probes: int = LATENCY_PROBES) -> None:
        context = multiprocessing.get_context("spawn")
        self.groups = []  # (process, our end of its pipe): probes, then bulk
        probes = min(probes, n)
        try:
            for count, nice in ((probes, PROBES_NICE), (n - probes, TABS_NICE)):
                if count == 0:
                    continue
                ours, theirs = context.Pipe()
                process = context.Process(target=_tabs_process, args=(port, count, theirs, nice), daemon=True)
                process.start()
                self.groups.append((process, ours))
                if not ours.poll(120.0) or ours.recv() != "ready":
                    raise RuntimeError("the tabs did not start")
        except BaseException:
            self.close()
            raise

    @property
    def pids(self) -> list[int]:
        return [process.pid for process, _ in self.groups]

    def ask(self, command: str, group: int = 0):
        conn = self.groups[group][1]
        conn.send(command)
        return conn.recv()

    def counts(self) -> list:
        for _, conn in self.groups:  # (both asked first: their answers are taken at about one moment)
            conn.send("counts")
        return [row for _, conn in self.groups for row in conn.recv()]

    def close(self) -> None:
        for process, conn in self.groups:
            if process.is_alive():
                conn.send("close")
                process.join(10)
            if process.is_alive():
                process.terminate()


# ----- the server side (this process) -----
def _sim_times(server: DemoServer) -> dict[int, float]:
    return {key: s.sim.t for key, s in list(server.sessions.items())}


def _rtfs(before: dict[int, float], after: dict[int, float], wall: float) -> list[float]:
    return [(after[k] - before[k]) / wall for k in before if k in after]


def bench_sessions(n: int, seconds: float, background: int = 0) -> int:
    """The session bench; ``background``: that many busy processes (other programs) run meanwhile."""
    with busy_processes(background):
        if background:
            print(f"background load: {background} busy processes at nice 0 (other programs, not the server's)")
        return _bench_sessions(n, seconds)


def _bench_sessions(n: int, seconds: float) -> int:
    print(f"machine: {os.cpu_count()} cores, {_load()} (before)")
    launch = launch_to_page_seconds()
    server = DemoServer(port=free_port())
    tabs = None
    try:
        tabs = Tabs(server.port, n)
        end = time.perf_counter() + 120.0  # a panel is sent while its session is still being set up
        while len(server.sessions) < n and time.perf_counter() < end:
            time.sleep(0.1)
        time.sleep(WARMUP)
        stalls = Stalls()
        stalls.start(event_loop(server.server.scene))
        notices: dict[str, int] = {}
        rows, cpu = _measure(server, tabs, seconds, CpuMeter(tabs.pids), notices)
        print(stalls.stop().line())
        print(notice_line(notices))
        print(f"launch to page served {launch:.2f} s (target <= 2 s)")
        latencies = [1e3 * v for v in tabs.ask("latency")]
        print(latency_line(latencies))
        print(closing_line(close_to_freed_seconds(server)))
        _reproduce_under_load(server, tabs)
        record_under_load(server, tabs)
        rtfs = [r for r, _ in rows]
        print(
            f"summary: {len(rows)} sessions, rtf min {min(rtfs):.3f} median {statistics.median(rtfs):.3f}, "
            f"frames min {min(f for _, f in rows):.1f}/s, scheduler at {SCHEDULER.load.frame_hz:.0f} frames/s "
            f"(targets: rtf >= 0.98; >= 20 frames/s up to 30 tabs, >= 25 beside busy programs up to 5); "
            f"{cpu}; {_load()}"
        )
    finally:
        if tabs is not None:
            tabs.close()
        server.close()
    return 0


def latency_line(latencies_ms: list[float]) -> str:
    """The bench's latency line: median, 90th percentile and worst of the probes' drags (a drag whose
    move was never seen, NaN, is counted apart)."""
    seen = sorted(v for v in latencies_ms if v == v)
    lost = len(latencies_ms) - len(seen)
    if not seen:
        return f"event -> physics -> frame latency: no drag's move was seen ({lost} drags)"
    p90 = percentile(seen, 0.9)
    return (
        f"event -> physics -> frame latency (a drag until the first frame with the LED moved towards it, "
        f"{len(seen)} drags, {DRAGS} per probe tab, their client at nice {PROBES_NICE}"
        f"{f'; {lost} never seen' if lost else ''}): median {statistics.median(seen):.0f} ms, "
        f"90th percentile {p90:.0f} ms, max {seen[-1]:.0f} ms (target < 50 ms)"
    )


def notice_line(notices: dict[str, int]) -> str:
    """What the status line said about the server during the measured period (``notices``: each text
    and how many of the half-second samples showed it; "" for none)."""
    samples = sum(notices.values())
    said = {text: k for text, k in notices.items() if text}
    if not said:
        return f"status line about the server: nothing ({samples} samples)"
    worst = max(said, key=said.get)
    return f"status line about the server: {sum(said.values())} of {samples} samples, e.g. '{worst}'"


def _worker_rtfs(server: DemoServer, seconds: float, notices: dict[str, int] | None = None) -> dict[int, float]:
    """Every session's lowest RTF as its worker measures it (2-s windows), sampled over ``seconds``; and
    into ``notices``, what the status line says about the server at each sample."""
    low: dict[int, float] = {}
    end = time.perf_counter() + seconds
    while time.perf_counter() < end:
        time.sleep(0.5)
        if notices is not None:
            text = SCHEDULER.load.notice() or ""
            notices[text] = notices.get(text, 0) + 1
        for key, s in list(server.sessions.items()):
            low[key] = min(low.get(key, float("inf")), s.pacing.rtf)
    return low


def _measure(
    server: DemoServer, tabs: Tabs, seconds: float, meter: CpuMeter, notices: dict[str, int]
) -> tuple[list[tuple[float, float]], str]:
    """Per session: the worker's lowest RTF over the period, Δ(simulated t seen here) / Δwall, frames/s;
    and the CPU line: the server's processes (viser, physics workers) apart from the tabs'."""
    cpu0 = meter.read()
    counts0, sims0, wall0 = tabs.counts(), _sim_times(server), time.perf_counter()
    low = _worker_rtfs(server, seconds, notices)
    counts1, sims1, wall1 = tabs.counts(), _sim_times(server), time.perf_counter()
    wall = wall1 - wall0
    viser_s, workers_s, tabs_s = (b - a for a, b in zip(cpu0, meter.read()))
    seen = _rtfs(sims0, sims1, wall)
    rows, frames = [], 0
    for i, (key, shown, (f0, b0, t0), (f1, b1, t1)) in enumerate(zip(sims0, seen, counts0, counts1)):
        fps, kib = (f1 - f0) / (t1 - t0), (b1 - b0) / (t1 - t0) / 1024
        frames += f1 - f0
        rtf = low.get(key, float("nan"))
        print(f"session {i:2d} rtf {rtf:.3f}  (as shown {shown:.3f})  frames {fps:5.1f}/s  {kib:6.0f} KiB/s")
        rows.append((rtf, fps))
    print(f"measured over {wall:.1f} s; {_load()}")
    simulated_ms = 1e3 * sum(seen) * wall
    cpu = (
        f"server CPU {100 * (viser_s + workers_s) / wall:.0f}% of one core = viser process "
        f"{100 * viser_s / wall:.0f}% ({1e3 * viser_s / max(frames, 1):.2f} ms per frame sent to a tab) + "
        f"physics workers {100 * workers_s / wall:.0f}% ({1e6 * workers_s / max(simulated_ms, 1e-9):.1f} us per "
        f"simulated ms of a session); the tabs' clients {100 * tabs_s / wall:.0f}% (nice {TABS_NICE}, the "
        f"probes' {PROBES_NICE}; not counted)"
    )
    print(cpu)
    return rows, cpu


def _reproduce_under_load(server: DemoServer, tabs: Tabs, timeout: float = 180.0) -> None:
    """One tab (the bulk's last) runs Reproduce figure (in the pool process); every session's rtf meanwhile."""
    sims0, wall0 = _sim_times(server), time.perf_counter()
    tabs.ask("reproduce", group=len(tabs.groups) - 1)
    while time.perf_counter() - wall0 < timeout:
        done = [s for s in list(server.sessions.values()) if s.figure is not None]
        if done:
            break
        time.sleep(0.05)
    else:
        print(f"reproduce under load: no figure within {timeout:.0f} s")
        return
    wall = time.perf_counter() - wall0
    shown = _rtfs(sims0, _sim_times(server), wall)
    rtfs = list(_worker_rtfs(server, 0.5).values())  # the worker's last 2-s window, at the figure's end
    print(
        f"reproduce under load: {done[0].preset_file.name} ({len(done[0].figure.labels)} cases) in {wall:.1f} s "
        f"in the pool process; meanwhile {len(rtfs)} sessions rtf min {min(rtfs):.3f} "
        f"median {statistics.median(rtfs):.3f} (as shown: min {min(shown):.3f}) (target >= 0.98); {_load()}"
    )
