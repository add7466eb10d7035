"""``vb.serve``: the app started from Python without blocking it, answering HTTP, and gone after ``stop()``."""

import os
import socket
import subprocess
import sys
import threading
import urllib.error
import urllib.request

import pytest

import vbic_demo as vb

DIRECT = urllib.request.build_opener(urllib.request.ProxyHandler({}))


def group_alive(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    return True


def test_serve_answers_then_stop_leaves_nothing_behind():
    threads = set(threading.enumerate())
    srv = vb.serve(preset="fig9", port=0)  # returns once the page loads
    try:
        assert srv.running and srv.url == f"http://localhost:{srv.port}"
        with DIRECT.open(srv.url, timeout=30) as answer:
            page = answer.read().decode()
        assert answer.status == 200 and "<html" in page.lower()
        assert srv.url in srv._repr_html_()
    finally:
        srv.stop()
    assert not srv.running and not group_alive(srv.process.pid)  # the app and its physics workers: gone
    with pytest.raises(urllib.error.URLError):
        DIRECT.open(srv.url, timeout=5)
    assert set(threading.enumerate()) == threads  # nothing of it ran in this process
    srv.stop()  # a second stop is harmless


def test_a_busy_port_is_one_usage_error():
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        with pytest.raises(vb.UsageError) as caught:
            vb.serve("fig4", port=port)
    assert f"port {port}" in str(caught.value) and "\n" not in str(caught.value)


def test_a_server_dropped_without_stop_ends_with_python():
    # A notebook that loses its `srv` (a cell re-run, `del srv`) still leaves no app behind at exit.
    code = "import gc, vbic_demo as vb; print(vb.serve('fig4', port=0).process.pid, flush=True); gc.collect()"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    pgid = int(done.stdout.split()[0])
    assert not group_alive(pgid)  # the app's process group: stopped by the exit hook
