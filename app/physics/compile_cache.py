"""Where numba keeps the compiled physics, and whether it is there yet.

numba's cache goes to a user cache folder, never into the checkout or the installed package
(which may not be writable, and which a ``git status`` should not show): ``NUMBA_CACHE_DIR`` is
``$XDG_CACHE_HOME/vbic-demo/numba`` (``~/.cache/vbic-demo/numba`` by default) unless the user set
it. It must be set before numba is imported (numba reads it then); ``configure`` sets it and, if
numba is already imported, numba's own setting too.

numba compiles a kernel once (~5-15 s on a slow machine) and loads it from the cache afterwards
(~0.3 s). A stamp file in the same folder says which kernel sources were compiled with which
numba and Python: while it is missing or differs, the next compile is the first, and the command
that starts it prints one line, "compiling the physics (once)". numba itself decides what to
recompile (a changed source file); the stamp only decides the message.
"""

from __future__ import annotations

import functools
import hashlib
import os
import sys
from pathlib import Path

__all__ = ["COMPILING", "announce", "cache_dir", "configure", "hush", "is_compiled", "mark_compiled"]

ENV = "NUMBA_CACHE_DIR"
COMPILING = "vbic-demo: compiling the physics (once)"


def cache_dir() -> Path:
    """The folder numba caches into: NUMBA_CACHE_DIR if set, else the user cache folder's vbic-demo/numba."""
    if os.environ.get(ENV):
        return Path(os.environ[ENV])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "vbic-demo" / "numba"


def configure() -> Path:
    """Point numba's cache at ``cache_dir()`` (before numba is imported; after, through numba's config too)."""
    folder = cache_dir()
    os.environ[ENV] = str(folder)
    numba = sys.modules.get("numba")
    if numba is not None and getattr(numba.config, "CACHE_DIR", None) != str(folder):
        numba.config.CACHE_DIR = str(folder)
    return folder


_announced = False


def announce() -> None:
    """Print ``COMPILING`` on stderr, once per process (several kernels may compile in one command)."""
    global _announced
    if not _announced:
        print(COMPILING, file=sys.stderr, flush=True)
        _announced = True


def hush() -> None:
    """This process's compiles say nothing: the process that started it said the line, or serves already
    (the server's figure pool compiling the live loop in the background)."""
    global _announced
    _announced = True


@functools.cache
def _numba_version() -> str:
    """numba's version, read once per process (the package metadata search costs ~10 ms a time: a
    headless preset's run asks before each case)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("numba")
    except PackageNotFoundError:
        return "none"


def _key(sources: list[str]) -> str:
    """The sources' paths, sizes and modification times, numba's and Python's versions, hashed."""
    parts = [_numba_version(), sys.version]
    for source in sorted(sources):
        st = os.stat(source)
        parts.append(f"{os.path.abspath(source)} {st.st_size} {st.st_mtime_ns}")
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()


def _stamp(name: str, sources: list[str]) -> Path:
    """One stamp per kernel and checkout (numba keeps each source folder's cache apart too: two
    checkouts sharing a cache folder must not take each other's stamp for their own)."""
    where = hashlib.sha256("\n".join(sorted(os.path.abspath(s) for s in sources)).encode()).hexdigest()[:12]
    return cache_dir() / f"{name}-{where}.compiled"


def is_compiled(name: str, sources: list[str]) -> bool:
    """True when ``name``'s kernels were compiled into the cache from these very sources."""
    try:
        return _stamp(name, sources).read_text() == _key(sources)
    except OSError:
        return False


def mark_compiled(name: str, sources: list[str]) -> None:
    """Record that ``name``'s kernels are in the cache (best effort: a read-only cache is only slower)."""
    try:
        cache_dir().mkdir(parents=True, exist_ok=True)
        _stamp(name, sources).write_text(_key(sources))
    except OSError:
        pass
