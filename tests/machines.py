"""Stand-in machines for the frame pacing (``frame_load.Load(machine=…)``): what a test says the whole
machine's load is, and how much of it the server's physics workers take, so that the real machine's,
whatever else runs, cannot move a test's numbers."""

from __future__ import annotations

from vbic_demo.web.live.machine_load import Shares


class FedMachine:
    """The machine's busy fraction a test sets (None: not known, as without /proc/stat), and the share of
    every core the server's physics workers use (``workers``, 0..1); the rest of ``busy`` beyond the
    workers and the viser process is other programs."""

    def __init__(self, busy: float | None, workers: float = 0.0) -> None:
        self.busy = busy
        self.workers = workers

    def __call__(self) -> Shares | None:
        return None if self.busy is None else Shares(self.busy, self.workers)


def unknown_machine() -> None:
    """A machine whose load cannot be read: the pacing on the process's CPU alone."""
    return None
