"""The CSV's rows formatted in compiled code, byte for byte what ``csv.writer`` and ``f"{v:.9g}"`` write.

A run's numbers go to text at ~30 cells a step: in Python that costs 2-3x the compiled step itself
(~0.15 µs a cell). ``rows`` formats a block of rows into a byte buffer: a fixed prefix per row (the
``case`` and ``label`` cells, quoted by ``csv.writer`` in Python once), then each column as ``%.9g``
(C's rule: 9 significant digits, fixed notation for exponents −4 … 8, else d.dddde±XX, trailing zeros
and a bare point dropped; ``nan``, ``inf``), as an integer, or empty, comma-separated, "\\r\\n" ended.

The digits come from y = |v| · 10^(8−e) in floating point (relative error ≤ 4 ulps, so ≤ 5·10⁻⁷ on
y < 10⁹): a y within 10⁻⁶ of a rounding boundary (…½) cannot be rounded safely that way, and the kernel
stops before that row, which Python formats instead (``write_rows``; about one row in 10⁵).
``tests/test_csv_kernel.py`` holds the bytes equal to Python's on millions of values.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["EMPTY", "FLOAT", "INT", "write_rows"]

FLOAT, INT, EMPTY = 0, 1, 2  # a column's kind
CELL_MAX = 17  # bytes of the longest cell, "-1.23456789e-100," with its comma
BLOCK = 4096  # rows per compiled call (the buffer: BLOCK rows of CELL_MAX per column)


def _digits(out, at, m, count):
    """The ``count`` decimal digits of the integer m (leading zeros kept) at out[at:]."""
    for i in range(count - 1, -1, -1):
        out[at + i] = 48 + m % 10
        m //= 10
    return at + count


def _digit(m, i):
    """Digit i (0: the leading one) of the 9-digit integer m."""
    p = 1
    for _ in range(8 - i):
        p *= 10
    return (m // p) % 10


def _int_cell(out, at, v):
    m = int(v)
    if m < 0:
        out[at] = 45
        at += 1
        m = -m
    count, t = 1, m
    while t >= 10:
        t //= 10
        count += 1
    return _digits(out, at, m, count)


def _float_cell(out, at, v):
    """%.9g of v at out[at:]; returns the end, or −1 when v's rounding is too close to call."""
    if v != v:
        out[at], out[at + 1], out[at + 2] = 110, 97, 110  # nan
        return at + 3
    if v < 0.0 or (v == 0.0 and math.copysign(1.0, v) < 0.0):
        out[at] = 45
        at += 1
        v = -v
    if v == math.inf:
        out[at], out[at + 1], out[at + 2] = 105, 110, 102  # inf
        return at + 3
    if v == 0.0:
        out[at] = 48
        return at + 1
    e = int(math.floor(math.log10(v)))
    y = 0.0
    for _ in range(3):  # y = v · 10^(8 − e) in [10⁸, 10⁹)
        k = 8 - e
        if 0 <= k <= 22:
            y = v * 10.0**k
        elif -22 <= k < 0:
            y = v / 10.0 ** (-k)
        elif k > 22:
            y = (v * 1e22) * 10.0 ** (k - 22)
        else:
            y = (v / 1e22) / 10.0 ** (-k - 22)
        if y < 1e8:
            e -= 1
        elif y >= 1e9:
            e += 1
        else:
            break
    if not (1e8 <= y < 1e9):
        return -1
    frac = y - math.floor(y)
    if abs(frac - 0.5) < 1e-6 or y > 1e9 - 0.5 - 1e-6:
        return -1  # too close to a tie, or to rounding up to 10⁹: Python decides
    m = int(math.floor(y + 0.5))  # the 9 digits: digit i = m // 10^(8 − i) % 10
    last = 8  # the last significant digit kept
    t = m
    while last > 0 and t % 10 == 0:
        last -= 1
        t //= 10
    if -4 <= e < 9:
        if e >= 0:
            for i in range(e + 1):
                out[at] = 48 + _digit(m, i)
                at += 1
            if last > e:
                out[at] = 46
                at += 1
                for i in range(e + 1, last + 1):
                    out[at] = 48 + _digit(m, i)
                    at += 1
        else:
            out[at], out[at + 1] = 48, 46
            at += 2
            for _ in range(-e - 1):
                out[at] = 48
                at += 1
            for i in range(last + 1):
                out[at] = 48 + _digit(m, i)
                at += 1
        return at
    out[at] = 48 + _digit(m, 0)
    at += 1
    if last > 0:
        out[at] = 46
        at += 1
        for i in range(1, last + 1):
            out[at] = 48 + _digit(m, i)
            at += 1
    out[at] = 101
    out[at + 1] = 45 if e < 0 else 43
    at += 2
    x = -e if e < 0 else e
    return _digits(out, at, x, 3 if x >= 100 else 2)


def rows(data, first, stop, every, source, kinds, prefix, out):
    """Rows first, first + every, … (< stop) of data, each ``prefix`` then the columns ``source`` (−1:
    none) as ``kinds``, into out. Returns (bytes written, the next row: stop, or a row Python formats)."""
    at = 0
    k = first
    while k < stop:
        start = at
        for i in range(prefix.shape[0]):
            out[at] = prefix[i]
            at += 1
        ok = True
        for c in range(source.shape[0]):
            if c > 0 or prefix.shape[0] > 0:
                out[at] = 44
                at += 1
            kind = kinds[c]
            if kind == FLOAT:
                end = _float_cell(out, at, data[k, source[c]])
                if end < 0:
                    ok = False
                    break
                at = end
            elif kind == INT:
                at = _int_cell(out, at, data[k, source[c]])
        if not ok:
            return start, k
        out[at], out[at + 1] = 13, 10
        at += 2
        k += every
    return at, k


_compiled = None
NAME = "csv_kernel"  # its stamp in the compile cache


def kernel():
    """``rows`` compiled by numba (cached in the user's cache folder), built on first use."""
    global _compiled
    if _compiled is None:
        from ..physics import compile_cache

        compile_cache.configure()
        import numba

        for name in ("_digits", "_digit", "_int_cell", "_float_cell"):
            globals()[name] = numba.njit(cache=True)(globals()[name])
        dispatcher = numba.njit(cache=True)(rows)
        if not compile_cache.is_compiled(NAME, [__file__]):
            compile_cache.announce()
            u8, i64 = numba.uint8[::1], numba.int64[::1]
            dispatcher.compile((numba.float64[:, ::1], numba.int64, numba.int64, numba.int64, i64, i64, u8, u8))
            compile_cache.mark_compiled(NAME, [__file__])
        _compiled = dispatcher
    return _compiled


def write_rows(target, data: np.ndarray, every: int, source, kinds, prefix: str, python_row) -> int:
    """Write data's rows 0, every, 2·every, … to the text stream ``target`` (module docstring);
    ``python_row(k)`` gives row k's line where the kernel leaves it to Python. Returns the rows written."""
    fn = kernel()
    source, kinds = np.asarray(source, dtype=np.int64), np.asarray(kinds, dtype=np.int64)
    head = np.frombuffer(prefix.encode("utf-8"), dtype=np.uint8).copy()  # (writable: the compiled signature)
    buf = np.empty(BLOCK * (len(head) + CELL_MAX * len(source) + 2), dtype=np.uint8)
    data = np.ascontiguousarray(data, dtype=float)
    k, n = 0, len(data)
    while k < n:
        stop = min(n, k + BLOCK * every)
        size, k = fn(data, k, stop, every, source, kinds, head, buf)
        target.write(buf[:size].tobytes().decode("utf-8"))
        if k < stop:  # a value too close to call: this row in Python
            target.write(python_row(k))
            k += every
    return len(range(0, n, every))
