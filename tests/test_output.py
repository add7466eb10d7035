"""`vbic-demo run --out`: checked before the run, and the CSV appears whole or not at all.

A bad --out (a folder, a FIFO, an unwritable folder) is refused before anything is simulated; a
write that fails half-way or a Ctrl-C leaves the old file as it was and no partial file.
"""

import os
import resource
import signal
import subprocess
import sys
import time
import types

import pytest
from terminal import ctrl_c_reaches_it

from vbic_demo.cli import main
from vbic_demo.physics.compile_cache import COMPILING
from vbic_demo.run import atomic_file, figure_data, runner

from polling import HANG_S, wait_for

OLD = "the previous run's CSV\n"


@pytest.fixture
def folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    return tmp_path


@pytest.fixture
def no_simulation(monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("the run started although --out is unusable")

    monkeypatch.setattr(runner, "run_case", refuse)
    # (and figure's own name for it: imported while patched, it would keep the refusal for this process's later tests)
    monkeypatch.setattr(figure_data, "run_case", refuse)


def vbic(cwd, *args, **popen):
    return subprocess.Popen(
        [sys.executable, "-m", "vbic_demo", *args], cwd=cwd, stderr=subprocess.PIPE, text=True, **popen
    )


def refused(capsys, args, named) -> str:
    assert main(args) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and err.startswith("vbic-demo: error: --out: ") and named in err, err
    return err


def test_a_folder_is_refused_before_the_run(folder, no_simulation, capsys):
    (folder / "results").mkdir()
    refused(capsys, ["run", "fig9", "--out", "results"], "is a folder")
    assert list((folder / "results").iterdir()) == []


def test_a_missing_folder_is_refused_before_the_run(folder, no_simulation, capsys):
    refused(capsys, ["run", "fig9", "--out", "nowhere/X.csv"], "does not exist")


def test_an_unwritable_folder_is_refused_before_the_run(folder, no_simulation, capsys):
    locked = folder / "locked"
    locked.mkdir()
    locked.chmod(0o555)
    # root ignores permission bits; an immutable folder refuses root too (ext4, CAP_LINUX_IMMUTABLE).
    immutable = os.geteuid() == 0
    if immutable:
        subprocess.run(["chattr", "+i", str(locked)], check=True)
    try:
        refused(capsys, ["run", "fig9", "--out", "locked/X.csv"], "cannot be written in folder")
        assert list(locked.iterdir()) == []
    finally:
        if immutable:
            subprocess.run(["chattr", "-i", str(locked)], check=True)
        locked.chmod(0o755)


def test_an_existing_fifo_is_refused_at_once_and_left_alone(tmp_path):
    # It used to hang: opening a FIFO for writing waits for a reader, after the whole run.
    fifo = tmp_path / "X.csv"
    os.mkfifo(fifo)
    proc = vbic(tmp_path, "run", "fig9", "--out", "X.csv")
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 2
    assert err.splitlines() == [
        "vbic-demo: error: --out: 'X.csv' is not a regular file (a FIFO, socket or device); give a file name"
    ]
    assert fifo.is_fifo() and sorted(os.listdir(tmp_path)) == ["X.csv"]


def test_a_write_that_fails_half_way_leaves_the_old_file(tmp_path):
    # RLIMIT_FSIZE = 20 kB: the CSV of fig9 for 1 s (~230 kB) cannot be written whole (EFBIG, as a full disk).
    (tmp_path / "X.csv").write_text(OLD)
    limit = lambda: resource.setrlimit(resource.RLIMIT_FSIZE, (20_000, 20_000))  # noqa: E731
    proc = vbic(tmp_path, "run", "fig9", "--duration", "1", "--out", "X.csv", preexec_fn=limit)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 2
    assert err.splitlines() == [
        "vbic-demo: error: --out: 'X.csv' could not be written (File too large); nothing was replaced"
    ]
    assert (tmp_path / "X.csv").read_text() == OLD
    assert os.listdir(tmp_path) == ["X.csv"]


def test_ctrl_c_mid_run_leaves_the_old_file(tmp_path):
    (tmp_path / "X.csv").write_text(OLD)
    proc = vbic(tmp_path, "run", "fig4", "--duration", "600", "--out", "X.csv", preexec_fn=ctrl_c_reaches_it)
    # --out checked: the run starts (however long a loaded machine takes to start it)
    started = lambda: proc.poll() is not None or any(name.startswith(".X.csv.") for name in os.listdir(tmp_path))  # noqa: E731
    assert wait_for(started, HANG_S, 0.05) and proc.poll() is None, "the run never started (or ended early)"
    time.sleep(0.5)  # (mid-run: a 600 s run)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    # (a run that compiled the physics first said so on its first line)
    assert [line for line in err.splitlines() if line != COMPILING] == ["vbic-demo: interrupted (nothing written)"]
    assert (tmp_path / "X.csv").read_text() == OLD
    assert os.listdir(tmp_path) == ["X.csv"]


def _wrapped_interrupt() -> Exception:
    try:
        raise KeyboardInterrupt
    except KeyboardInterrupt as ctrl_c:
        try:
            raise RuntimeError("compilation interrupted") from ctrl_c  # (as a library may wrap it)
        except RuntimeError as err:
            return err


@pytest.mark.parametrize(
    "failure", [KeyboardInterrupt, _wrapped_interrupt(), OSError(28, "No space left on device")], ids=str
)
def test_interrupted_while_writing_leaves_the_old_file(folder, monkeypatch, capsys, failure):
    # Half the rows are written to the hidden file, then Ctrl-C (or a full disk): X.csv is untouched.
    write_csv = runner.write_csv

    def half_then_fail(target, results, every=1, **options):
        write_csv(target, results[:1], every)
        raise failure

    monkeypatch.setattr(runner, "write_csv", half_then_fail)
    (folder / "X.csv").write_text(OLD)
    status = main(["run", "fig9", "--duration", "0.1", "--out", "X.csv"])
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1, err
    assert status == (2 if isinstance(failure, OSError) else 130)
    if not isinstance(failure, OSError):
        assert err == "vbic-demo: interrupted (nothing written)\n"
    assert (folder / "X.csv").read_text() == OLD
    assert os.listdir(folder) == ["X.csv"]


def test_a_good_run_replaces_the_file_whole_keeping_its_permissions(folder, capsys):
    (folder / "X.csv").write_text(OLD)
    (folder / "X.csv").chmod(0o640)
    assert main(["run", "fig9", "--duration", "0.1", "--out", "X.csv"]) == 0
    rows = (folder / "X.csv").read_text().splitlines()
    assert rows[0].startswith("case,label,t,") and len(rows) == 1 + 3 * (round(0.1 / 0.0026) + 1)
    assert (folder / "X.csv").stat().st_mode & 0o777 == 0o640
    assert os.listdir(folder) == ["X.csv"]


def test_a_symlinked_output_replaces_the_file_it_points_to(folder):
    (folder / "real.csv").write_text(OLD)
    (folder / "link.csv").symlink_to("real.csv")
    with atomic_file.atomic_output("link.csv") as f:
        f.write("new\n")
    assert (folder / "link.csv").is_symlink() and (folder / "real.csv").read_text() == "new\n"


def test_a_figure_past_the_file_size_limit_names_out_and_leaves_the_old_file(tmp_path):
    # RLIMIT_FSIZE = 20 kB (ulimit -f): fig9's PNG (~100 kB) cannot be written whole (EFBIG).
    (tmp_path / "F.png").write_text(OLD)
    limit = lambda: resource.setrlimit(resource.RLIMIT_FSIZE, (20_000, 20_000))  # noqa: E731
    proc = vbic(tmp_path, "figure", "fig9", "--out", "F.png", preexec_fn=limit)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 2
    assert err.splitlines() == [
        "vbic-demo: error: --out: 'F.png' could not be written (File too large); nothing was replaced"
    ]
    assert (tmp_path / "F.png").read_text() == OLD
    assert os.listdir(tmp_path) == ["F.png"]


# The hidden file the output is written to, opened on /dev/full: every write meets a full disk (ENOSPC).
@pytest.fixture
def full_disk(monkeypatch):
    made = atomic_file.tempfile.mkstemp

    def on_a_full_disk(*args, **kwargs):
        fd, path = made(*args, **kwargs)
        full = os.open("/dev/full", os.O_WRONLY)
        os.dup2(full, fd)
        os.close(full)
        return fd, path

    # (atomic_file's own view of the module: nothing else in this process writes to /dev/full)
    monkeypatch.setattr(atomic_file, "tempfile", types.SimpleNamespace(mkstemp=on_a_full_disk))


@pytest.mark.parametrize("command, out", [("run", "X.csv"), ("figure", "X.png")])
def test_a_full_disk_names_out_and_leaves_the_old_file(folder, full_disk, capsys, command, out):
    (folder / out).write_text(OLD)
    status = main([command, "fig9", "--out", out] + (["--duration", "0.5"] if command == "run" else []))
    err = capsys.readouterr().err
    assert status == 2, err
    assert err.splitlines() == [
        f"vbic-demo: error: --out: '{out}' could not be written (No space left on device); nothing was replaced"
    ]
    assert (folder / out).read_text() == OLD
    assert os.listdir(folder) == [out]
