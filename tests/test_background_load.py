"""``vbic-demo bench --background-load K``: K busy processes (other programs) for the bench's duration,
none left behind; the bench's line on what the status line said about the server."""

from __future__ import annotations

import os

from vbic_demo.bench.background import busy_processes
from vbic_demo.bench.sessions import notice_line


def test_the_busy_processes_live_for_the_block_and_are_gone_after():
    with busy_processes(2) as pids:
        assert len(set(pids)) == 2
        for pid in pids:
            os.kill(pid, 0)  # alive (raises if not)
            assert os.getpriority(os.PRIO_PROCESS, pid) == os.getpriority(os.PRIO_PROCESS, 0)  # no lower priority
    for pid in pids:
        assert not os.path.exists(f"/proc/{pid}")  # stopped and reaped
    with busy_processes(0) as none:
        assert none == []


def test_the_notice_line_counts_the_samples_that_spoke_about_the_server():
    assert notice_line({"": 12}) == "status line about the server: nothing (12 samples)"
    line = notice_line({"": 2, "server busy: it uses 90 % of the 2 cores; …": 10})
    assert line.startswith("status line about the server: 10 of 12 samples, e.g. 'server busy: it uses 90 %")
