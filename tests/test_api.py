"""The Python API (``import vbic_demo as vb``): one code path with the CLI, eq. 14 (bad input: test_api_arguments)."""

import csv
import io
import json
import math
import subprocess
import sys
import tomllib

import numpy as np
import pytest

import vbic_demo as vb
from vbic_demo.cli import main
from vbic_demo.scenario.resources import presets_dir

FIG9_LABELS = ["B_o = 20 N s/m", "B_o = 100 N s/m", "B_o = 200 N s/m"]


def cli(tmp_path, *args) -> None:
    """``vbic-demo ARGS`` as the console script runs it (``cli.main``), from ``tmp_path``; asserts success."""
    import contextlib
    import os

    before = os.getcwd()
    os.chdir(tmp_path)
    try:
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()) as err:
            status = main(list(args))
    finally:
        os.chdir(before)
    assert status == 0, err.getvalue()


@pytest.fixture(scope="module")
def fig9():
    return vb.simulate("fig9", duration=1.5)


def test_import_loads_nothing_heavy():
    # A fresh interpreter: `import vbic_demo` reads none of numpy, Pinocchio, numba, viser, matplotlib;
    # loading a preset still none of Pinocchio, numba, viser; simulating one loads Pinocchio (the arm).
    heavy = ["numpy", "pinocchio", "numba", "viser", "matplotlib"]
    code = (
        "import sys, json; import vbic_demo as vb; a = [m for m in HEAVY if m in sys.modules]; "
        "vb.load('fig4'); b = [m for m in HEAVY if m in sys.modules]; "
        "vb.simulate('fig4', duration=0.01); c = [m for m in HEAVY if m in sys.modules]; print(json.dumps([a, b, c]))"
    ).replace("HEAVY", repr(heavy))
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    after_import, after_load, after_simulate = json.loads(done.stdout)
    assert after_import == []
    assert after_load == ["numpy"]
    assert "pinocchio" in after_simulate and "viser" not in after_simulate


def test_every_public_name_resolves_and_says_what_it_is():
    for name in vb.__all__:
        value = getattr(vb, name)
        assert value.__doc__ and len(value.__doc__.strip()) > 20, name
    assert set(vb.__all__) <= set(dir(vb))
    with pytest.raises(AttributeError):
        vb.no_such_name  # noqa: B018


def test_presets_are_the_ones_the_cli_lists(capsys):
    assert main(["presets"]) == 0
    listed = [line.split()[0] for line in capsys.readouterr().out.splitlines()]
    assert vb.presets() == listed
    assert vb.presets() == sorted(vb.presets(), key=vb.presets().index) and "fig4" in listed


def test_load_validates_and_describes():
    p = vb.load("fig4", set={"virtual.K": [70, 70]})
    raw = tomllib.loads((presets_dir() / "fig4.toml").read_text())
    assert p.title == raw["title"] and p.description == raw["description"]
    assert p.labels == [entry["label"] for entry in raw["sweep"]]
    # set= wins over the sweep's own K_o (as --set does), in every case
    assert all(np.array_equal(case.params.virtual.K, np.diag([70.0, 70.0])) for case in p.cases)
    again = vb.load(p, set={"virtual.r": 0.25})  # a Preset keeps its overrides and takes more
    assert again.set == {"virtual.K": [70, 70], "virtual.r": 0.25}
    assert all(case.params.virtual.r == 0.25 for case in again.cases)


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def test_simulate_writes_the_cli_csv_byte_for_byte(tmp_path):
    overrides = {"virtual.K": [300, 300], "object.position": [0.0, 0.15]}
    cli(
        tmp_path,
        "run",
        "fig9",
        "--duration",
        "0.8",
        *[f"--set={k}={v}" for k, v in overrides.items()],
        "--out",
        "cli.csv",
    )
    runs = vb.simulate("fig9", set=overrides, duration=0.8)
    assert runs.to_csv(tmp_path / "api.csv") > 0
    assert (tmp_path / "api.csv").read_bytes() == (tmp_path / "cli.csv").read_bytes()
    # one case, by label: the file `vbic-demo run --case` writes (its `case` number kept)
    one = vb.simulate("fig9", set=overrides, duration=0.8, case="B_o = 100 N s/m")
    cli(tmp_path, "run", "fig9", "--duration", "0.8", *[f"--set={k}={v}" for k, v in overrides.items()],
        "--case", "B_o = 100 N s/m", "--out", "cli1.csv")  # fmt: skip
    one[0].to_csv(tmp_path / "api1.csv")
    assert (tmp_path / "api1.csv").read_bytes() == (tmp_path / "cli1.csv").read_bytes()
    runs[1].to_csv(tmp_path / "api1b.csv")  # the same case out of the whole sweep
    assert (tmp_path / "api1b.csv").read_bytes() == (tmp_path / "cli1.csv").read_bytes()


def test_arrays_are_the_csv_numbers(tmp_path, fig9):
    fig9.to_csv(tmp_path / "f9.csv")
    header, rows = read_csv(tmp_path / "f9.csv")
    for run in fig9:
        assert run.columns == header
        mine = [row for row in rows if row[0] == str(run.case)]
        assert len(run) == len(mine) == round(1.5 / 0.0026) + 1  # one row per control step, t = 0 … 1.5 s
        for i, name in enumerate(header):
            cells = [row[i] for row in mine]
            if name == "case":
                assert run[name].tolist() == [int(c) for c in cells]
            elif name == "label":
                assert run[name].tolist() == cells == [run.label] * len(mine)
            else:
                assert np.array_equal(run[name], np.array([float(c) for c in cells])), name
    r = fig9[0]
    assert np.array_equal(r.t, r["t"]) and np.array_equal(r.fo_x, r["fo_x"]) and r.y.dtype == float
    mine = r.x
    mine -= mine[0]  # a column is the caller's to change: the run keeps its own
    assert r.x[0] != 0.0 and mine[0] == 0.0
    assert r.t[1] - r.t[0] == pytest.approx(0.0026)  # Fig. 9's sampling period


def test_runs_in_case_order_and_by_label(fig9):
    assert fig9.labels == FIG9_LABELS == [r.label for r in fig9]
    assert [r.case for r in fig9] == [0, 1, 2]
    assert fig9["B_o = 100 N s/m"] is fig9[1] and fig9[-1] is fig9[2]
    assert fig9[1:].labels == FIG9_LABELS[1:]
    one = vb.simulate("fig9", duration=0.1, case=2)
    assert len(one) == 1 and one[0].case == 2 and one[0].label == FIG9_LABELS[2]
    assert vb.simulate("fig9", duration=0.1, case="1")[0].label == FIG9_LABELS[1]  # "1" is no label: a number


def eq14(raw: dict, entry: dict, axis: int):
    """Eq. 14 by hand from the preset file's numbers (diagonal matrices): totals, omega_n, zeta, the
    static balance K_e dX = K_o (d − dX − r) of a fixed object at d along the axis, the overshoot."""
    virtual = {**raw["virtual"], **{k.split(".")[1]: v for k, v in entry.items() if k.startswith("virtual.")}}
    m = raw["endpoint"]["M"][axis] + virtual["M"][axis]
    b = raw["endpoint"]["B"][axis] + virtual["B"][axis]
    k = raw["endpoint"]["K"][axis] + virtual["K"][axis]
    d, r = raw["object"]["position"][axis], virtual["r"]
    static = virtual["K"][axis] * (d - math.copysign(r, d)) / (raw["endpoint"]["K"][axis] + virtual["K"][axis])
    zeta = b / (2 * math.sqrt(k * m))
    overshoot = math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2)) if zeta < 1 else 0.0
    return m, b, k, math.sqrt(k / m), zeta, static, overshoot


@pytest.mark.parametrize("case", [0, 1, 2])
def test_analysis_is_eq14(case):
    raw = tomllib.loads((presets_dir() / "fig9.toml").read_text())
    a = vb.analysis("fig9", case=case)
    assert a.label == FIG9_LABELS[case] and a.axes == "xy"
    m, b, k, wn, zeta, static, overshoot = eq14(raw, raw["sweep"][case], axis=1)
    for got, want in [(a.M, m), (a.B, b), (a.K, k), (a.omega_n, wn), (a.zeta, zeta), (a.overshoot, overshoot)]:
        assert got[1] == pytest.approx(want, rel=1e-12)
    assert a.static_displacement == pytest.approx([0.0, static], abs=1e-12)  # the object sits on y
    assert a.warnings == ()


def test_analysis_of_a_moving_object_has_no_static_displacement():
    a = vb.analysis("fig4", case="K_o = 50 N/m")
    assert a.static_displacement is None
    assert a.K == pytest.approx([150.0, 150.0]) and a.zeta == pytest.approx(30 / (2 * math.sqrt(150 * 1.5)))


def test_simulated_step_settles_and_overshoots_as_eq14():
    raw = tomllib.loads((presets_dir() / "fig9.toml").read_text())
    runs = vb.simulate("fig9")
    for i, run in enumerate(runs):
        _, _, _, _, zeta, static, overshoot = eq14(raw, raw["sweep"][i], axis=1)
        dy = run.y - run.y[0]  # X_d = X(0)
        assert dy[-1] == pytest.approx(static, abs=2e-4)  # 3 s: settled to within 0.2 mm of -50 mm
        beyond = (dy.min() - static) / static  # how far past the rest point it swings, as a fraction
        assert beyond == pytest.approx(overshoot, abs=0.004), run.label  # 0.2 mm of 50 mm
        assert abs(run.x - run.x[0]).max() < 1e-3  # nothing pushes along x


def test_to_pandas(fig9):
    import pandas

    frame = fig9[0].to_pandas()
    assert isinstance(frame, pandas.DataFrame) and list(frame.columns) == list(fig9.columns)
    assert np.array_equal(frame["fo_y"].to_numpy(), fig9[0]["fo_y"])
    assert len(fig9.to_pandas()) == sum(len(r) for r in fig9)


def test_to_pandas_without_pandas_says_how(fig9, monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)  # as if it were not installed
    with pytest.raises(vb.UsageError, match="pip install pandas"):
        fig9[0].to_pandas()


def test_figure_is_the_cli_figure(tmp_path):
    cli(tmp_path, "figure", "fig9", "--set", "virtual.K=[300,300]", "--out", "cli.png")
    fig = vb.figure("fig9", set={"virtual.K": [300, 300]})
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", bbox_inches="tight", pad_inches=0.08)  # as render_png saves it
    assert buffer.getvalue() == (tmp_path / "cli.png").read_bytes()
    # drawn from runs already simulated: the same curves
    again = vb.figure(vb.simulate("fig9", set={"virtual.K": [300, 300]}))
    for ax, ax2 in zip(fig.axes, again.axes):
        assert [line.get_ydata().tolist() for line in ax.lines] == [line.get_ydata().tolist() for line in ax2.lines]
    assert len(fig.axes[0].lines) >= 3 and fig._repr_png_().startswith(b"\x89PNG")


def one_line(err: BaseException) -> str:
    text = str(err)
    assert text and "\n" not in text and "Traceback" not in text
    return text


def test_to_csv_where_it_cannot_write(tmp_path, fig9):
    with pytest.raises(vb.OutputError) as caught:
        fig9[0].to_csv(tmp_path)  # a folder
    assert str(tmp_path) in one_line(caught.value)
    assert list(tmp_path.iterdir()) == []  # nothing half-written
    with pytest.raises(vb.UsageError, match="to_csv"):
        fig9.to_csv(42)
    with pytest.raises(vb.OutputError) as caught:
        fig9.to_csv(tmp_path / "no_such_folder" / "f.csv")
    assert "no_such_folder" in one_line(caught.value)


def test_show_records_this_run_and_ten_seconds_fit_in_4_mb():
    run = vb.simulate("fig4", duration=10.0, case="K_o = 100 N/m")[0]
    replay = run.show()  # (tests/test_api_show.py opens one in Chromium)
    assert replay.label == run.label and replay.seconds == pytest.approx(run.duration, abs=0.05)
    assert len(repr(replay)) < 200  # (Jupyter keeps the repr as the cell's text beside the player)
    page = replay.html()
    assert len(page.encode()) <= 4e6  # the budget for 10 s
    assert "<iframe" in replay._repr_html_()
