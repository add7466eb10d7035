"""The course kit's commands: ``record`` (a case's 3-D scene as a page that plays offline) and ``site``
(a static course site), their flags and handlers; ``cli.COMMANDS`` holds one entry for each.

The flags' value checks are ``cli_values``'; the SIGTERM guard is ``cli_signals``' (``cli`` imports this
module).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from .cli_signals import sigterm_as_interrupt
from .cli_values import number, parse_overrides
from .exceptions import OutputError, UsageError

__all__ = ["command_record", "command_site", "record_flags", "site_flags"]


def record_flags(p: argparse.ArgumentParser) -> None:
    from .record.capture import MAX_FPS, MAX_SECONDS

    p.add_argument("preset", metavar="PRESET", help="a name from 'vbic-demo presets' or a .toml path")
    p.add_argument("--out", metavar="FILE.html|FILE.viser", required=True, help="the player page or the bare recording")
    p.add_argument("--case", metavar="LABEL|N", help="the sweep case (label or index; default: the one the app opens)")
    seconds, fps = number(0, MAX_SECONDS, " s", lo_open=True), number(0, MAX_FPS, " frames/s", lo_open=True)
    p.add_argument("--seconds", metavar="S", type=seconds, help="simulated seconds (default: the preset's duration)")
    p.add_argument("--fps", metavar="F", type=fps, default=30.0, help="frames per simulated second (default 30)")
    p.add_argument("--set", metavar="KEY=VALUE", action="append", default=[], help="as for 'run' (repeatable)")


def command_record(args: argparse.Namespace) -> int:
    from .exceptions import CaseError
    from .record.recorder import record
    from .run.atomic_file import atomic_output
    from .scenario import preset
    from .scenario.cases import case_index

    suffix = Path(args.out).suffix.lower()
    if suffix not in (".html", ".viser"):
        raise UsageError(f"--out: '{args.out[:60]}' is neither a .html nor a .viser file name")
    loaded = preset.load(args.preset, parse_overrides(args.set))
    try:
        case = loaded.opening.case_index if args.case is None else case_index(loaded, args.case)
    except CaseError as err:
        raise UsageError(f"--case: {err.problem}") from None
    try:
        with sigterm_as_interrupt(), atomic_output(args.out, binary=True) as out:  # --out checked before the run
            recording = record(loaded, case, seconds=args.seconds, fps=args.fps)
            out.write(recording.html().encode() if suffix == ".html" else recording.viser_bytes())
    except OutputError as err:
        raise UsageError(f"--out: {err}") from None
    size = Path(args.out).stat().st_size
    print(f"{args.out}: {recording.label}, {recording.seconds:g} s, {recording.frames} frames, {size / 1e6:.2f} MB")
    return 0


def site_flags(p: argparse.ArgumentParser) -> None:

    p.add_argument("presets", metavar="PRESET", nargs="*", help="the presets to build (default: every one)")
    p.add_argument("--out", metavar="DIR", required=True, help="the site's folder (made if missing)")
    jobs = number(1, 64, whole=True)
    p.add_argument("--jobs", metavar="N", type=jobs, default=2, help="pages built at once (default 2)")


def command_site(args: argparse.Namespace) -> int:
    import time

    from .record.site import build_site

    start = time.perf_counter()
    try:
        with sigterm_as_interrupt():  # every preset and --out checked before anything is written
            pages = build_site(args.out, args.presets, args.jobs, say=lambda line: print(line, flush=True))
    except OutputError as err:
        raise UsageError(f"--out: {err}") from None
    index = Path(args.out) / "index.html"
    total = sum(size for page in pages for size in page.sizes.values()) + index.stat().st_size
    print(f"{index}: {len(pages)} page(s), {total / 1e6:.1f} MB, {time.perf_counter() - start:.0f} s")
    return 0
