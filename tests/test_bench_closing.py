"""``vbic-demo bench``'s closing line: each closed tab is seen freed (session and thread), and the line
says how many were not."""

from __future__ import annotations

import math

from vbic_demo.bench.closing import close_to_freed_seconds, closing_line


def test_each_closed_tab_is_measured_freed(serve):
    seconds = close_to_freed_seconds(serve("fig4"), closings=2)
    # (freed at all, within the bench's give-up bound; how soon is the bench's figure, not asserted)
    assert len(seconds) == 2 and all(s > 0.0 and math.isfinite(s) for s in seconds), seconds


def test_the_line_counts_tabs_never_freed_apart():
    assert closing_line([0.002, 0.004, float("nan")]) == (
        "closed tab to session and thread freed: median 3 ms, worst 4 ms over 2 tabs, 1 never freed"
    )
    assert closing_line([float("nan")]).endswith("none freed within 60 s (1 tabs)")
