"""The compiled CSV rows (run/csv_kernel.py) are byte for byte what Python's ``f"{v:.9g}"`` and
``csv.writer`` write: on millions of values over every magnitude, on the edge cases of ``%g``
(powers of ten, ties, the notation switches at 1e-5 and 1e9, ±0, nan, ±inf), and on a whole run's CSV."""

from __future__ import annotations

import csv
import io

import numpy as np

from vbic_demo.run import csv_kernel, runner
from vbic_demo.scenario import preset


def _kernel_lines(values: np.ndarray, kinds=None) -> list[str]:
    data = values.reshape(-1, 1)
    out = io.StringIO()
    kinds = [csv_kernel.FLOAT] if kinds is None else kinds
    csv_kernel.write_rows(out, data, 1, [0], kinds, "", lambda k: f"{data[k, 0]:.9g}\r\n")
    return out.getvalue().split("\r\n")[:-1]


def test_every_magnitude_formats_as_python_does():
    rng = np.random.default_rng(11)
    mantissa = rng.uniform(-10.0, 10.0, 400_000)
    values = mantissa * 10.0 ** rng.integers(-40, 40, mantissa.size)
    got = _kernel_lines(values)
    assert got == [f"{v:.9g}" for v in values.tolist()]


def test_the_edges_of_g_format_as_python_does():
    edges = [
        0.0,
        -0.0,
        1.0,
        -1.0,
        0.5,
        1e-5,
        9.99999999e-5,
        1e-4,
        0.0001,
        123456789.0,
        999999999.0,
        999999999.5,
        1e9,
        1e8,
        100000000.5,
        1234567885.0,
        0.1,
        0.2,
        0.3,
        2.5,
        1e-300,
        5e-324,
        1.7976931348623157e308,
        1e100,
        1e-100,
        1e22,
        1e23,
        12345.6789012,
        np.nan,
        np.inf,
        -np.inf,
        0.001,
        1e16,
        4.35e-18,
    ]
    ten = [10.0**k for k in range(-30, 31)] + [-(10.0**k) * 3 for k in range(-30, 31)]
    ulps = [np.nextafter(v, w) for v in (1.0, 1e-5, 1e9, 0.5, 1e8) for w in (0.0, np.inf)]
    values = np.array(edges + ten + ulps)
    assert _kernel_lines(values) == [f"{v:.9g}" for v in values.tolist()]


def test_integers_format_as_python_does():
    values = np.array([0.0, 1.0, 7.0, -3.0, 12345.0])
    assert _kernel_lines(values, [csv_kernel.INT]) == [str(int(v)) for v in values.tolist()]


def test_a_runs_csv_is_the_csv_writers_byte_for_byte(tmp_path, monkeypatch):
    """fig5_exact's labels hold commas (quoted); every 7th row; two cases numbered 3 and 5."""
    cases = preset.load("fig5_exact").cases[:2]
    results = [runner.run_case(case, duration=0.4) for case in cases]
    fast = io.StringIO()
    rows = runner.write_csv(fast, results, every=7, case_numbers=[3, 5])
    monkeypatch.setattr(runner.pk, "available", lambda: False)  # the csv.writer path
    slow = io.StringIO()
    assert runner.write_csv(slow, results, every=7, case_numbers=[3, 5]) == rows
    assert fast.getvalue() == slow.getvalue()
    assert "," in cases[0].label and f'"{cases[0].label}"' in fast.getvalue()
    assert len(list(csv.reader(io.StringIO(fast.getvalue())))) == rows + 1
