"""Child processes that a Ctrl-C reaches, however the suite itself was started."""

import signal


def ctrl_c_reaches_it() -> None:
    """``preexec_fn`` for a child the test stops with SIGINT: a job started in the background by a
    non-interactive shell (``.ci/run &``) inherits SIGINT ignored, and Python then never installs its
    KeyboardInterrupt handler, so the child would go on running as if no Ctrl-C had come."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
