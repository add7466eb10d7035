"""A serving process runs CPython's full garbage collection rarely: one stops every thread while it
scans every object (43-109 ms in a 30-tab bench: a drag's frame waits that long) and, there, freed
nothing. The young generations are still collected as usual.

The workload: objects that live through a few young collections, as a tab's queued frames and
snapshots do. Under CPython's default thresholds it triggers a full collection (so the check can
fail); in a serving process it triggers none, while the young passes go on.
"""

from __future__ import annotations

import gc


def _passes(allocate) -> list[int]:
    """The generations of the collections that ``allocate()`` triggers (after a full one to start from)."""
    passes: list[int] = []

    def note(phase: str, info: dict) -> None:
        if phase == "stop":
            passes.append(info["generation"])

    gc.collect()
    gc.callbacks.append(note)
    try:
        allocate()
    finally:
        gc.callbacks.remove(note)
    return passes


def _long_lived_frames() -> None:
    held: list = []
    for i in range(300_000):
        held.append([i])  # a container that survives young collections until the batch is dropped
        if len(held) >= 100_000:
            held = []


def test_a_serving_process_runs_young_collections_but_no_full_one(serve):
    serve("fig4")
    serving = gc.get_threshold()
    from vbic_demo.web.server.server import GC_FULL_EVERY

    assert serving[2] >= GC_FULL_EVERY
    try:
        gc.set_threshold(serving[0], serving[1], 10)  # CPython's default for the full generation
        default = _passes(_long_lived_frames)
    finally:
        gc.set_threshold(*serving)
    served = _passes(_long_lived_frames)
    assert 2 in default, default  # the workload does trigger a full collection by default
    assert 2 not in served, served
    assert served.count(0) >= 100 and 1 in served  # the young generations are collected as before
