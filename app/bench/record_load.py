"""The bench's *Record* line: one session records the next N s of its scene while the others run.

The recording keeps its session's frames as they are drawn (``web/session/tab_recording.py``) and makes
the page in the figure pool's process; what it costs the other tabs is read as their frames per second
and real-time factor during the recording and its page, against the same tabs over a span of the same
length just before (one run, one machine: the baseline shares the load).
"""

from __future__ import annotations

import statistics
import time

from ..web.panel import events as ev
from ..web.server.server import DemoServer

__all__ = ["record_under_load"]


def _fps(before: list, after: list) -> list[float]:
    """Frames per second of each tab between two ``Tabs.counts()`` readings ((frames, bytes, t) rows)."""
    return [(f1 - f0) / max(t1 - t0, 1e-9) for (f0, _, t0), (f1, _, t1) in zip(before, after)]


def record_under_load(server: DemoServer, tabs, seconds: float = 10.0, timeout: float = 180.0) -> None:
    """The first session records ``seconds`` s (no tab to download to: the page is made and dropped)."""
    sessions = list(server.sessions.values())
    if not sessions:
        return
    recorder = sessions[0]
    others = slice(1, None)
    counts0, sims0, wall0 = tabs.counts(), {id(s): s.sim.t for s in sessions}, time.perf_counter()
    time.sleep(seconds)  # the baseline: the same tabs, the same span, no recording
    counts1, sims1, wall1 = tabs.counts(), {id(s): s.sim.t for s in sessions}, time.perf_counter()
    recorder.post(ev.RecordPressed(None, seconds))
    while not recorder.recording.busy and time.perf_counter() - wall1 < timeout:  # (its tick takes the event)
        time.sleep(0.02)
    while recorder.recording.busy and time.perf_counter() - wall1 < timeout:
        time.sleep(0.1)
    counts2, sims2, wall2 = tabs.counts(), {id(s): s.sim.t for s in sessions}, time.perf_counter()
    base_fps, rec_fps = _fps(counts0, counts1)[others], _fps(counts1, counts2)[others]
    rtf = lambda a, b, wall: [(b[k] - a[k]) / wall for k in a if k in b]  # noqa: E731
    base_rtf, rec_rtf = rtf(sims0, sims1, wall1 - wall0), rtf(sims1, sims2, wall2 - wall1)
    median = lambda v: statistics.median(v) if v else float("nan")  # noqa: E731
    print(
        f"record under load: {seconds:g} s of one tab + its page ({recorder.gui.record.status.content}) in "
        f"{wall2 - wall1:.1f} s; the other {len(base_fps)} tabs' frames median {median(rec_fps):.1f}/s "
        f"(baseline just before {median(base_fps):.1f}/s), rtf as shown min {min(rec_rtf):.3f} "
        f"(baseline {min(base_rtf):.3f})"
    )
