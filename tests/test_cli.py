"""The headless CLI (docs/design.md §6) end to end, run from an empty folder so the installed data must be found."""

import contextlib
import csv
import io
import os
import subprocess
import sys
import tomllib

import pytest

from vbic_demo import cli
from vbic_demo.cli import main
from vbic_demo.scenario.resources import presets_dir

HEADER_START = "case,label,t,x,y,xo,yo,xv,yv,fo_x,fo_y,mo_x,mo_y,bo_x,bo_y,ko_x,ko_y,inside,q1,q2,q3"
FIG9_ROWS = round(3.0 / 0.0026) + 1  # t = 0 … 3 s at the 2.6 ms sampling period


def vbic_process(cwd, *args):
    """``python -m vbic_demo ARGS`` in a process of its own, from ``cwd``."""
    return subprocess.run(
        [sys.executable, "-m", "vbic_demo", *args], cwd=cwd, capture_output=True, text=True, timeout=120
    )


def vbic(cwd, *args):
    """The same command in this process (``cli.main``, as the console script calls it): no interpreter start-up."""
    out, err = io.StringIO(), io.StringIO()
    before = os.getcwd()
    os.chdir(cwd)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            status = main(list(args))
    finally:
        os.chdir(before)
    return subprocess.CompletedProcess(args, status, out.getvalue(), err.getvalue())


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def rows_per_case(rows) -> list[int]:
    cases = [int(r[0]) for r in rows]
    return [cases.count(c) for c in sorted(set(cases))]


@pytest.fixture(scope="module")
def fig9_csv(tmp_path_factory):
    cwd = tmp_path_factory.mktemp("cli")
    done = vbic_process(cwd, "run", "fig9", "--out", "X.csv")  # the whole way: a process, its exit status
    assert done.returncode == 0, done.stderr
    return read_csv(cwd / "X.csv")


def test_run_writes_the_csv_contract(fig9_csv):
    header, rows = fig9_csv
    assert ",".join(header).startswith(HEADER_START)
    assert rows_per_case(rows) == [FIG9_ROWS] * 3
    assert all(len(r) == len(header) for r in rows)
    t = [float(r[header.index("t")]) for r in rows if r[0] == "0"]
    assert t == pytest.approx([k * 0.0026 for k in range(FIG9_ROWS)], abs=1e-9)  # one row per sample
    assert abs(t[-1] - 3.0) <= 0.0026 / 2  # the nearest sample to the 3 s duration
    assert {r[header.index("inside")] for r in rows} <= {"0", "1"}
    # `label`, right after `case`: each case's sweep label, on every one of its rows
    assert header[:2] == ["case", "label"]
    sweep = [entry["label"] for entry in tomllib.loads((presets_dir() / "fig9.toml").read_text())["sweep"]]
    assert {(int(r[0]), r[1]) for r in rows} == set(enumerate(sweep))


def test_every_keeps_every_nth_row(tmp_path):
    done = vbic(tmp_path, "run", "fig9", "--every", "10", "--out", "X.csv")
    assert done.returncode == 0, done.stderr
    _, rows = read_csv(tmp_path / "X.csv")
    assert rows_per_case(rows) == [len(range(0, FIG9_ROWS, 10))] * 3


def test_duration_shortens_the_run(tmp_path):
    done = vbic(tmp_path, "run", "fig9", "--duration", "1", "--out", "X.csv")
    assert done.returncode == 0, done.stderr
    _, rows = read_csv(tmp_path / "X.csv")
    assert rows_per_case(rows) == [round(1.0 / 0.0026) + 1] * 3


def test_set_overrides_a_key_for_every_case(tmp_path):
    done = vbic(tmp_path, "run", "fig9", "--duration", "1", "--set", "virtual.K=[70,70]", "--out", "X.csv")
    assert done.returncode == 0, done.stderr
    header, rows = read_csv(tmp_path / "X.csv")
    ko_x, inside = header.index("ko_x"), header.index("inside")
    assert any(r[inside] == "1" for r in rows)
    assert all(float(r[ko_x]) == (70.0 if r[inside] == "1" else 0.0) for r in rows)
    assert set(r[0] for r in rows) == {"0", "1", "2"}


# Bad input → status 2 and one line on stderr naming the flag, key or file (argv, what the line names).
BAD_INPUT = {
    "unknown flag": (["run", "fig9", "--bogus", "1", "--out", "X.csv"], "--bogus"),
    "abbreviated flag": (["run", "fig9", "--dur", "1", "--out", "X.csv"], "--dur"),
    "bad --set value": (["run", "fig9", "--set", "virtual.K=abc", "--out", "X.csv"], "virtual.K"),
    "--set without =": (["run", "fig9", "--set", "virtual.K", "--out", "X.csv"], "--set"),
    "--set out of range": (["run", "fig9", "--set", "virtual.r=-1", "--out", "X.csv"], "virtual.r"),
    "unknown preset": (["run", "nosuch", "--out", "X.csv"], "nosuch"),
    "missing --out": (["run", "fig9"], "--out"),
    "missing PRESET": (["run", "--out", "X.csv"], "PRESET"),
    "--every 0": (["run", "fig9", "--every", "0", "--out", "X.csv"], "--every"),
    "--duration not a number": (["run", "fig9", "--duration", "soon", "--out", "X.csv"], "--duration"),
    # A duration must be a positive finite number of seconds, at most the preset key's 3600 s.
    "--duration nan": (["run", "fig9", "--duration", "nan", "--out", "X.csv"], "--duration"),
    "--duration inf": (["run", "fig9", "--duration", "inf", "--out", "X.csv"], "--duration"),
    "--duration 1e9": (["run", "fig9", "--duration", "1e9", "--out", "X.csv"], "--duration"),
    # Parameters eq. 14 calls unstable (B_e + B_o < 0): the run diverges, nothing is written.
    "diverging parameters": (["run", "fig4", "--set", "virtual.B=[-200,-200]", "--out", "X.csv"], "diverged"),
    # Each was once a traceback. M_e⁻¹ of a 1e-300 kg mass divided by zero;
    "M_e of 1e-300 kg": (["run", "fig4", "--set", "endpoint.M=[1e-300,1e-300]", "--out", "X.csv"], "endpoint.M"),
    # 3 cases × 3600 s / 1e-5 s = 1.08e9 steps of 20 floats: 160 GiB asked of numpy;
    "over the memory budget": (["run", "fig9", "--duration", "3600", "--set", "dt=1e-5", "--out", "X.csv"], "duration"),
    # tomllib recursed once per '[' (RecursionError); dotted keys nest tables without brackets;
    "5000-deep --set array": (
        ["run", "fig4", "--set", "virtual.K=" + "[" * 5000 + "]" * 5000, "--out", "X.csv"],
        "--set virtual.K",
    ),
    "5000-part --set key": (["run", "fig4", "--set", "a" + ".a" * 5000 + "=1", "--out", "X.csv"], "dotted"),
    # the web app's preset list has names only: a path failed inside the first session.
    "serve --preset a path": (["--preset", "my.toml", "--shared"], "--preset"),
    "serve --port 0": (["--port", "0"], "--port"),
    "serve --port text": (["serve", "--port", "http"], "--port"),
    "bench --sessions 1000": (["bench", "--sessions", "1000"], "--sessions"),
    "bench --background-load -1": (["bench", "--sessions", "1", "--background-load", "-1"], "--background-load"),
    "bench --background-load alone": (["bench", "--background-load", "2"], "--background-load"),
    "unknown command word": (["simulate", "fig4"], "simulate"),
    "--out empty": (["run", "fig4", "--out", ""], "--out"),
    "--out name too long": (["run", "fig4", "--out", "x" * 300], "--out"),
    "PRESET name too long": (["run", "x" * 300, "--out", "X.csv"], "cannot be opened"),
}


@pytest.mark.parametrize(("args", "named"), BAD_INPUT.values(), ids=BAD_INPUT.keys())
def test_bad_input_exits_2_with_one_line_naming_it(tmp_path, monkeypatch, capsys, args, named):
    monkeypatch.chdir(tmp_path)
    assert main(args) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1, err
    assert err.startswith("vbic-demo: error: ") and named in err, err
    assert len(err) < 400
    assert not (tmp_path / "X.csv").exists()  # nothing ran
    assert list(tmp_path.iterdir()) == []  # nothing left behind


def test_bad_input_through_the_console_entry_point_has_no_traceback(tmp_path):
    done = vbic_process(tmp_path, "run", "fig4", "--set", "endpoint.M=[1e-300,1e-300]", "--out", "X.csv")
    assert done.returncode == 2
    assert done.stderr.splitlines() == [
        "vbic-demo: error: fig4.toml: endpoint.M: M_e must be positive definite, every eigenvalue >= 1e-06 kg"
    ]


def test_a_bug_is_one_line_naming_it_with_status_1(tmp_path, monkeypatch, capsys):
    # The last resort: an exception no check foresaw is a bug, reported as such (not as the user's fault).
    from vbic_demo.run import runner

    def broken(case, duration=None, robot=None, progress=None):
        return 1 / 0

    monkeypatch.setattr(runner, "run_case", broken)
    monkeypatch.chdir(tmp_path)
    assert main(["run", "fig9", "--out", "X.csv"]) == 1
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1, err
    assert err.startswith("vbic-demo: internal error (a bug, please report it): ZeroDivisionError: ")
    assert "test_cli.py:" in err  # where it happened
    assert list(tmp_path.iterdir()) == []


def test_help_lists_every_command_and_exits_0(capsys):
    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    assert all(command.name in out for command in cli.COMMANDS)
    assert main(["run", "--help"]) == 0
    assert "--out" in capsys.readouterr().out


def test_no_command_word_means_serve():
    assert cli.parse(["--port", "9000", "--shared"]) == cli.parse(["serve", "--port", "9000", "--shared"])
    args = cli.parse([])
    assert (args.command.name, args.host, args.port, args.preset, args.shared) == (
        "serve",
        "127.0.0.1",
        8080,
        "fig4",
        False,
    )


def test_a_new_command_is_one_entry(monkeypatch, capsys):
    # What a command such as `vbic-demo figure PRESET --out FILE.png` needs: a flags function, a handler, one entry.
    def flags(p):
        p.add_argument("preset")
        p.add_argument("--out", required=True)

    def run(args):
        print(f"example of {args.preset} to {args.out}")
        return 0

    monkeypatch.setattr(cli, "COMMANDS", cli.COMMANDS + (cli.Command("example", "an example", flags, run),))
    assert main(["example", "fig4", "--out", "f.png"]) == 0
    assert capsys.readouterr().out == "example of fig4 to f.png\n"
    assert main(["example", "fig4"]) == 2
    assert "--out" in capsys.readouterr().err


def test_preset_given_as_a_path(tmp_path):
    (tmp_path / "mine.toml").write_text((presets_dir() / "fig9.toml").read_text())
    done = vbic(tmp_path, "run", "mine.toml", "--duration", "0.5", "--out", "X.csv")
    assert done.returncode == 0, done.stderr
    _, rows = read_csv(tmp_path / "X.csv")
    assert rows_per_case(rows) == [round(0.5 / 0.0026) + 1] * 3


def test_preset_file_that_is_not_utf8_exits_2_with_one_line(tmp_path):
    text = (presets_dir() / "fig9.toml").read_text().replace('title = "', 'title = "caf\u00e9 ', 1)
    (tmp_path / "latin.toml").write_bytes(text.encode("latin-1"))
    done = vbic(tmp_path, "run", "latin.toml", "--out", "X.csv")
    assert done.returncode == 2
    assert len(done.stderr.splitlines()) == 1, done.stderr
    assert "latin.toml" in done.stderr and "Traceback" not in done.stderr


def test_presets_lists_every_file_with_its_title(tmp_path):
    done = vbic(tmp_path, "presets")
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    files = sorted(presets_dir().glob("*.toml"))
    assert len(files) >= 5
    for path in files:
        title = tomllib.loads(path.read_text())["title"]
        assert any(line.split()[0] == path.stem and title in line for line in lines), (path.stem, lines)


def test_presets_puts_every_title_in_one_column(tmp_path):
    """Whatever the length of a name (camera_latency is 14 characters), the titles start in one column."""
    lines = vbic(tmp_path, "presets").stdout.splitlines()
    names = [path.stem for path in sorted(presets_dir().glob("*.toml"))]
    starts = set()
    for line in lines:
        name = line.split()[0]
        assert name in names, line
        title = tomllib.loads((presets_dir() / f"{name}.toml").read_text())["title"]
        starts.add(line.index(title))
        assert line.index(title) > len(name)
    assert len(starts) == 1, lines


@pytest.mark.parametrize("command", [c.name for c in cli.COMMANDS])
def test_help_cites_no_file_missing_from_the_checkout(command, capsys):
    """Every file a command's --help names (``*.md``, ``*.toml``, ...) exists in the checkout."""
    import re
    from pathlib import Path

    assert main([command, "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert not re.search(r"\bD[E]SIGN\b|\.\./", text), text  # (spelt so this file does not match itself)
    root = Path(__file__).resolve().parents[1]
    for cited in re.findall(r"[\w./-]+\.(?:md|toml|urdf|py|txt)\b", text):
        assert (root / cited).exists() or (presets_dir() / cited).exists(), cited


def _folder(path):
    path.mkdir()


@pytest.mark.parametrize(
    "make, said",
    [
        (_folder, "is a folder, not a file"),
        (os.mkfifo, "is a FIFO (named pipe), not a file"),
        (lambda path: path.symlink_to("/dev/zero"), "is a character device (/dev/zero), not a file"),
    ],
    ids=["folder", "fifo", "dev-zero-link"],
)
@pytest.mark.parametrize("command", ["run", "figure"])
def test_a_preset_path_that_is_not_a_file_says_what_it_is(tmp_path, make, said, command):
    make(tmp_path / "p.toml")
    done = vbic(tmp_path, command, "p.toml", "--out", "X.png" if command == "figure" else "X.csv")
    assert done.returncode == 2
    assert done.stderr.splitlines() == [f"vbic-demo: error: p.toml: {said}"]
    assert sorted(os.listdir(tmp_path)) == ["p.toml"]
