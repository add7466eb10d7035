"""Output files that appear whole or not at all (the CSV of ``vbic-demo run``, figures).

The file is written under a hidden temporary name in the target's own folder (same file
system, so the final rename is one atomic step) and renamed over the target only when the
writing has finished: a full disk, a file-size limit, a crash or Ctrl-C leaves an existing
file untouched and no partial file behind.
"""

from __future__ import annotations

import contextlib
import errno
import os
import stat
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO

from ..exceptions import OutputError

__all__ = ["atomic_output", "WRITE_ERRNOS"]

# What a write to the output can meet: no space left, the file-size limit, the disk quota, an I/O error.
WRITE_ERRNOS = frozenset({errno.ENOSPC, errno.EFBIG, errno.EDQUOT, errno.EIO})


@contextlib.contextmanager
def atomic_output(path: Path | str, binary: bool = False) -> Iterator[IO]:
    """A text file (``binary``: a bytes file, e.g. for a PNG) at ``path`` that appears whole or not at all.

    On entry the path is checked and a hidden temporary file is created beside it, so a bad
    ``path`` fails before any work is done; when the block ends normally the file is flushed to
    disk and renamed over ``path`` (one atomic step). Any exception, Ctrl-C included, removes the
    temporary file and leaves an existing file at ``path`` untouched. OutputError names the path.
    """
    target, mode = _writable_target(str(path))
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".part", dir=target.parent)
    except OSError as err:
        raise OutputError(str(path), f"cannot be written in folder '{target.parent}' ({err.strerror})") from None
    try:
        try:
            with os.fdopen(fd, "wb") if binary else os.fdopen(fd, "w", newline="", encoding="utf-8") as f:
                yield f
                f.flush()
                os.fsync(f.fileno())
        except OSError as err:  # the disk is full, a file-size limit (ulimit -f), a quota: the output's
            if err.errno not in WRITE_ERRNOS:  # (any other error is not the output's: its own message)
                raise
            raise OutputError(str(path), f"could not be written ({err.strerror}); nothing was replaced") from None
        os.chmod(tmp, mode)
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def _writable_target(path: str) -> tuple[Path, int]:
    """(the real path to replace, the permission bits it gets) or OutputError."""
    if not path:
        raise OutputError(path, "is empty; give a file name, e.g. out.csv")
    try:
        target = Path(os.path.realpath(path))  # through a symlink: replace the file it points to
        if target.is_dir():
            raise OutputError(path, "is a folder; give a file name, e.g. out.csv")
        if target.exists() and not target.is_file():
            raise OutputError(path, "is not a regular file (a FIFO, socket or device); give a file name")
        if not target.parent.is_dir():
            raise OutputError(path, f"cannot be written: folder '{target.parent}' does not exist")
        if target.exists():
            if not os.access(target, os.W_OK):
                raise OutputError(path, "is read-only")
            return target, stat.S_IMODE(target.stat().st_mode)
    except OSError as err:  # e.g. a name too long for the file system
        raise OutputError(path[:80], f"cannot be used ({err.strerror})") from None
    umask = os.umask(0)
    os.umask(umask)
    return target, 0o666 & ~umask
