"""A hostile tab's flood, measured by hand: what another tab keeps, and how soon the server is idle after.

    .venv/bin/python scripts/flood_probe.py [ko|preset|shared] [ROUNDS]

Serves fig10 (the LED moves every frame) with one physics worker, opens a quiet tab, and starts a
flooder in a process of its own (as an attacker's program is): it sends in-range K_o values (``ko``,
``shared`` with ``--shared``) or preset switches (``preset``) as fast as the server's socket takes them,
20,000 at most, for 3 s. Printed per round: the quiet tab's LED frames in the 3 s before, during and
after the flood; how long after the flooder's connection was reset its session, its inputs and its
client were gone (polled every 0.25 s); and the server threads' CPU share in each 0.25 s after it left
(the quiet tab's own frames keep it above zero). Not a test: these are times (docs/performance.md).
"""

from __future__ import annotations

import asyncio
import multiprocessing
import os
import socket
import struct
import sys
import threading
import time

import msgspec

from vbic_demo.bench.sessions import free_port
from vbic_demo.bench.ws_client import HeadlessClient
from vbic_demo.web.server.server import DemoServer

WINDOW_S, MESSAGES, BATCH = 3.0, 20_000, 100
K_O = [100.0 + (i % 50) for i in range(50)]


def _frame(message: dict) -> bytes:
    payload = msgspec.msgpack.encode(message)  # a client's binary frame, masked with a zero key
    head = bytes([0x82, 0x80 | len(payload)]) if len(payload) < 126 else bytes([0x82, 0xFE]) + len(payload).to_bytes(2)
    return head + b"\0\0\0\0" + payload


async def _read_until(tab: HeadlessClient, predicate, seconds: float = 60.0) -> None:
    end = time.perf_counter() + seconds
    while not predicate() and time.perf_counter() < end:
        await tab.read_for(0.05)


def _flood(port: int, control: str, values: list, ready, go) -> None:
    async def main() -> None:
        tab = await HeadlessClient(port).__aenter__()
        await _read_until(tab, lambda: control in tab.controls)
        uuid = tab.controls[control]
        frames = [_frame({"type": "GuiUpdateMessage", "uuid": uuid, "updates": {"value": v}}) for v in values]
        ready.set()
        while not go.is_set():
            await tab.read_for(0.02)
        sent, end = 0, time.perf_counter() + WINDOW_S
        while sent < MESSAGES and time.perf_counter() < end:
            tab.ws.transport.write(b"".join(frames[(sent + i) % len(frames)] for i in range(BATCH)))
            sent += BATCH
            await tab.ws.drain()
        sock = tab.ws.transport.get_extra_info("socket")
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
        tab.ws.transport.abort()  # it leaves mid-flood, its connection reset

    asyncio.run(main())


def _server_cpu() -> float:
    """CPU seconds of this process's threads (the server's; the quiet tab reads in the main thread too)."""
    total = 0.0
    for tid in os.listdir("/proc/self/task"):
        fields = open(f"/proc/self/task/{tid}/stat").read().rsplit(")", 1)[1].split()
        total += (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    return total


async def _round(srv: DemoServer, control: str, values: list) -> str:
    quiet = HeadlessClient(srv.port)
    await quiet.__aenter__()
    seen: set[int] = set()
    quiet.on_message.append(
        lambda m: m["type"] == "SetPositionMessage" and m["name"] == "/led" and seen.add(quiet.frames)
    )
    try:
        await _read_until(quiet, lambda: len(srv.sessions) >= 1 and len(seen) > 3)
        context = multiprocessing.get_context("spawn")
        ready, go = context.Event(), context.Event()
        flooder = context.Process(target=_flood, args=(srv.port, control, values, ready, go))
        flooder.start()
        await _read_until(quiet, ready.is_set)
        await quiet.read_for(1.0)
        counts = []
        for phase in ("quiet", "flood"):
            if phase == "flood":
                go.set()
            first = len(seen)
            await quiet.read_for(WINDOW_S)
            counts.append(len(seen) - first)
        while flooder.is_alive():
            await quiet.read_for(0.01)
        left, gone, shares, cpu = time.perf_counter(), None, [], _server_cpu()
        while time.perf_counter() - left < 3.0:
            await quiet.read_for(0.25)
            now = _server_cpu()
            shares.append(round((now - cpu) / 0.25, 2))
            cpu = now
            if gone is None and len(srv.sessions) == 1 and len(srv.server.get_clients()) == 1:
                if all(s.events.empty() for s in srv.sessions.values()):
                    gone = time.perf_counter() - left
        first = len(seen)
        await quiet.read_for(WINDOW_S)
        counts.append(len(seen) - first)
        gone_s = "not within 3 s" if gone is None else f"{gone:.2f} s"
        return f"frames before / during / after: {counts}; the flooder gone {gone_s} after it left; CPU: {shares}"
    finally:
        await quiet.__aexit__(None, None, None)


def main() -> None:
    mode = sys.argv[1] if len(sys.argv) > 1 else "ko"
    rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    os.environ["VBIC_DEMO_WORKERS"] = "1"
    print(f"load average {os.getloadavg()[0]:.1f}; flood: {mode}")
    for _ in range(rounds):
        srv = DemoServer(host="127.0.0.1", port=free_port(), preset="fig10", shared=mode == "shared")
        try:
            control, values = ("Preset", [srv.titles[srv.names.index(n)] for n in ("fig4", "fig5", "fig6")])
            if mode != "preset":
                control, values = "K_o (N/m)", K_O
            print(asyncio.run(_round(srv, control, values)), flush=True)
        finally:
            srv.close()
    print(f"load average {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    threading.current_thread().name = "flood-probe"
    main()
