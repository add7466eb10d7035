"""numba's cache lives in the user's cache folder, never in the checkout; the first compile says so in one
line, and a second process loads the kernel from the cache without a word."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from vbic_demo.physics import compile_cache, planar_kernel

APP = Path(planar_kernel.__file__).resolve().parents[1]


def test_the_cache_folder_is_the_user_s_unless_numba_s_own_setting_names_one(monkeypatch, tmp_path):
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.delenv("XDG_CACHE_HOME", raising=False)
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert compile_cache.cache_dir() == tmp_path / "home" / ".cache" / "vbic-demo" / "numba"
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert compile_cache.cache_dir() == tmp_path / "xdg" / "vbic-demo" / "numba"
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "mine"))
    assert compile_cache.cache_dir() == tmp_path / "mine"


def test_a_stamp_tells_a_compile_from_these_sources_from_one_of_others(monkeypatch, tmp_path):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "cache"))
    source = tmp_path / "kernel.py"
    source.write_text("x = 1\n")
    assert not compile_cache.is_compiled("k", [str(source)])
    compile_cache.mark_compiled("k", [str(source)])
    assert compile_cache.is_compiled("k", [str(source)])
    elsewhere = tmp_path / "other" / "kernel.py"  # another checkout's copy, sharing the cache folder
    elsewhere.parent.mkdir()
    elsewhere.write_text("x = 1\n")
    compile_cache.mark_compiled("k", [str(elsewhere)])
    assert compile_cache.is_compiled("k", [str(source)])  # its stamp is its own
    source.write_text("x = 22\n")  # edited: numba recompiles it, and the next compile is announced again
    assert not compile_cache.is_compiled("k", [str(source)])


def _run(tmp_path: Path, env: dict) -> subprocess.CompletedProcess:
    args = ["run", "fig4", "--duration", "0.01", "--out", str(tmp_path / "fig4.csv")]
    return subprocess.run(
        [sys.executable, "-m", "vbic_demo", *args], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300
    )


def test_the_first_run_compiles_into_the_user_cache_with_one_line_and_the_next_loads_it(tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "VBIC_DEMO_PURE")}
    env["XDG_CACHE_HOME"] = str(tmp_path / "cache")
    checkout_before = {p: p.stat().st_mtime_ns for p in APP.rglob("*.nb[ic]")}
    first = _run(tmp_path, env)
    assert first.returncode == 0, first.stderr
    assert first.stderr.splitlines() == [compile_cache.COMPILING]
    cached = list((tmp_path / "cache" / "vbic-demo" / "numba").rglob("run_kernel.run-*.nbi"))
    assert cached, "numba's index of the compiled run loop is in the user cache folder"
    assert {p: p.stat().st_mtime_ns for p in APP.rglob("*.nb[ic]")} == checkout_before  # nothing in the checkout
    second = _run(tmp_path, env)
    assert second.returncode == 0 and second.stderr == ""
