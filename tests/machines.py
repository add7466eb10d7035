"""Stand-in machines for the frame pacing (``scheduler.Load(machine=…)``): what a test says the whole
machine's load is, so that the real machine's, whatever else runs, cannot move a test's numbers."""

from __future__ import annotations


class FedMachine:
    """The machine's busy fraction a test sets (None: not known, as without /proc/stat)."""

    def __init__(self, busy: float | None) -> None:
        self.busy = busy

    def __call__(self) -> float | None:
        return self.busy


def unknown_machine() -> None:
    """A machine whose load cannot be read: the pacing on the process's CPU alone."""
    return None
