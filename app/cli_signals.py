"""SIGTERM as Ctrl-C for the CLI's commands: ``kill`` or ``systemctl stop`` cleans up as an interrupt does."""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator

__all__ = ["sigterm_as_interrupt"]


@contextlib.contextmanager
def sigterm_as_interrupt(stop: threading.Event | None = None) -> Iterator[None]:
    """``kill`` (SIGTERM) during a run cleans up like Ctrl-C (no partial file left behind). ``stop``:
    also set by SIGTERM, and by a Ctrl-C (SIGINT, unless it is ignored, as in a background job)."""

    def interrupt(signum, frame):
        if stop is not None:
            stop.set()
        raise KeyboardInterrupt

    handled = [signal.SIGTERM]
    if stop is not None and signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        handled.append(signal.SIGINT)
    try:
        previous = {signum: signal.signal(signum, interrupt) for signum in handled}
    except ValueError:  # not the main thread (main() called from a worker): leave signals alone
        yield
        return
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
