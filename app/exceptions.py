"""Typed errors. Every message is one line, fit to show a user as it is."""


class VbicError(Exception):
    """Base class of every error this package raises on purpose."""


class PresetError(VbicError):
    """A preset file (or an override of one of its keys) is invalid.

    The message names the file and the dotted key, e.g.
    ``fig4.toml: virtual.K: expected [a, b] or [[a, b], [c, d]]``.
    """

    def __init__(self, source: str, key: str, problem: str) -> None:
        self.source, self.key, self.problem = source, key, problem
        where = f"{source}: {key}" if key else source
        super().__init__(f"{where}: {problem}")

    def __reduce__(self):  # picklable (a figure's error crosses the process pool), message intact
        return PresetError, (self.source, self.key, self.problem)


class ParameterError(VbicError):
    """A parameter combination the control law cannot use (e.g. M_e + M_o singular)."""

    def __init__(self, key: str, problem: str) -> None:
        self.key, self.problem = key, problem
        super().__init__(f"{key}: {problem}")

    def __reduce__(self):
        return ParameterError, (self.key, self.problem)


class RobotError(VbicError):
    """A robot model is missing or unusable."""


class DivergenceError(VbicError):
    """The simulation left any physical range; the message says why.

    ``cause`` is structured (``run.analysis.Concern``: a ``Cause``, the axis, the value); its
    ``str`` is the line shown to the user.
    """

    def __init__(self, t: float, cause: object) -> None:
        self.t, self.cause = t, cause
        super().__init__(f"simulation diverged at t = {t:.3f} s: {cause}")

    def __reduce__(self):
        return DivergenceError, (self.t, self.cause)


class SingularInertiaError(VbicError):
    """The closed loop's effective inertia (e.g. M_e + M_o Q of the exact eq. 8) is singular here."""


class UsageError(VbicError):
    """A command-line flag, or an argument of the Python API, is wrong (the message names it)."""


class OutputError(VbicError):
    """An output file cannot be written where asked (a folder, a FIFO, an unwritable place, a full disk)."""

    def __init__(self, path: str, problem: str) -> None:
        self.path, self.problem = path, problem
        super().__init__(f"'{path}' {problem}")

    def __reduce__(self):
        return OutputError, (self.path, self.problem)


class CaseError(PresetError, LookupError):
    """No such sweep case: a label the preset does not have, or a number out of range (``--case``, ``case=``)."""

    def __init__(self, source: str, problem: str) -> None:
        super().__init__(source, "case", problem)

    def __reduce__(self):
        return CaseError, (self.source, self.problem)


class ColumnError(VbicError, KeyError):
    """A run has no such column (``run["..."]``); the message lists the ones it has."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""
