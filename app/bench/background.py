"""Other programs keeping every core busy, for ``vbic-demo bench --sessions N --background-load K``.

K processes, each a busy loop at normal priority (nice 0, as a browser rendering in software or a
compiler beside the server), started before the server and stopped when the bench ends: the bench
then measures what a tab gets on a machine whose cores other programs hold. They are not the
server's: its frame pacing must neither thin the frames for them nor say it is busy
(``app/web/live/scheduler.py``).
"""

from __future__ import annotations

import contextlib
import subprocess
import sys
from collections.abc import Iterator

__all__ = ["busy_processes"]

BUSY_LOOP = "while True:\n    pass\n"


@contextlib.contextmanager
def busy_processes(count: int) -> Iterator[list[int]]:
    """``count`` busy-loop processes for the duration of the ``with`` block; yields their pids."""
    processes = []
    try:
        for _ in range(count):
            processes.append(subprocess.Popen([sys.executable, "-c", BUSY_LOOP], stdin=subprocess.DEVNULL))
        yield [p.pid for p in processes]
    finally:
        for process in processes:
            process.terminate()
        for process in processes:
            try:
                process.wait(5)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
