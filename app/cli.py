"""``vbic-demo`` command line: serve (the default, no command word), run, figure, record, site, presets, bench.

One argparse parser; each command is one ``Command`` entry (its flags and its handler), so a new
command is a function plus an entry, and a new flag one line in its command's ``flags``.
Exit status and stderr are the contract: bad input (a flag, a preset, a robot file, ``--out``)
is one line and status 2, an unexpected error (a bug) one line naming it and status 1, Ctrl-C
status 130 with nothing half-written. No traceback, whatever the input.
"""

from __future__ import annotations

import argparse
import os
import sys
import threading
import traceback
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from .cli_kit import command_record, command_site, record_flags, site_flags
from .cli_signals import sigterm_as_interrupt
from .cli_values import Parser, number, parse_overrides, pixels, preset_name
from .exceptions import OutputError, UsageError, VbicError

PROG = "vbic-demo"
DESCRIPTION = (
    "Vision-based impedance control (Tsuji, Akamatsu, Hatagi, Kaneko), interactive. "
    "With no command, 'vbic-demo [--port N] ...' is 'vbic-demo serve [--port N] ...'."
)


@dataclass(frozen=True)
class Command:
    name: str
    help: str
    flags: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int]


# --- serve -------------------------------------------------------------------------------------


def serve_flags(p: argparse.ArgumentParser) -> None:
    p.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1)")
    p.add_argument("--port", type=number(1, 65535, whole=True), default=8080, help="TCP port (default 8080)")
    p.add_argument("--preset", type=preset_name, default="fig4", help="preset shown first (default fig4)")
    p.add_argument("--shared", action="store_true", help="one simulation shared by every tab")
    p.add_argument(
        "--allow-origin",
        action="append",
        default=[],
        metavar="ORIGIN",
        help="also accept pages from ORIGIN, e.g. https://demo.example.org behind a proxy (repeatable; "
        "by default only the app's own page, at whatever address it was reached, may connect)",
    )


def command_serve(args: argparse.Namespace) -> int:
    from .web.server.server import serve

    stop = threading.Event()  # set by the stop signal as well: the server stops even if its interrupt is lost
    with sigterm_as_interrupt(stop):  # `kill` or `systemctl stop` closes the workers and pools as Ctrl-C does
        return serve(args.host, args.port, args.preset, args.shared, tuple(args.allow_origin), stop)


# --- run ---------------------------------------------------------------------------------------


def run_flags(p: argparse.ArgumentParser) -> None:
    from .scenario.preset import MAX_DURATION

    p.add_argument("preset", metavar="PRESET", help="a name from 'vbic-demo presets' or a .toml path")
    p.add_argument(
        "--out",
        metavar="FILE.csv",
        required=True,
        help="the CSV, one row per step of every case, replaced whole at the end",
    )
    p.add_argument(
        "--duration",
        metavar="S",
        type=number(0, MAX_DURATION, " s", lo_open=True),
        help="simulated seconds per case (default: the preset's)",
    )
    p.add_argument(
        "--set",
        metavar="KEY=VALUE",
        action="append",
        default=[],
        help="override a preset key with a TOML value, e.g. virtual.K=[70,70] (repeatable)",
    )
    p.add_argument("--every", metavar="N", type=number(1, 10**9, whole=True), default=1, help="keep every N-th row")
    p.add_argument("--case", metavar="LABEL|N", help="only this sweep case (its label, or its number from 0)")


def command_run(args: argparse.Namespace) -> int:
    from .run import runner
    from .run.atomic_file import atomic_output
    from .scenario import preset
    from .scenario.cases import case_index

    overrides = parse_overrides(args.set)
    if args.duration is not None:
        overrides["duration"] = args.duration  # through the preset's checks (range, memory budget)
    loaded = preset.load(args.preset, overrides)
    numbers = list(range(len(loaded.cases))) if args.case is None else [case_index(loaded, args.case)]
    try:
        with sigterm_as_interrupt(), atomic_output(args.out) as out:  # --out checked before the run
            results = runner.run_cases([loaded.cases[i] for i in numbers], lambda line: print(line, file=sys.stderr))
            try:
                rows = runner.write_csv(out, results, args.every, case_numbers=numbers)
            except OSError as err:
                raise OutputError(args.out, f"could not be written ({err.strerror}); nothing was replaced") from None
    except OutputError as err:
        raise UsageError(f"--out: {err}") from None
    print(f"{args.out}: {len(results)} case(s), {rows} rows")
    return 0


# --- presets, bench ----------------------------------------------------------------------------


def command_presets(args: argparse.Namespace) -> int:
    from .scenario import preset
    from .scenario.resources import preset_names

    names = preset_names()
    width = max(map(len, names), default=0)  # one column of titles, whatever the longest name
    for name in names:
        try:
            loaded = preset.load(name)
            print(f"{name:<{width}}  {loaded.base.title}  ({len(loaded.cases)} case(s))")
        except VbicError as err:
            print(f"{name:<{width}}  INVALID: {err}")
    return 0


def bench_flags(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--sessions",
        metavar="N",
        type=number(0, 100, whole=True),
        default=0,
        help="simulate N browser tabs against a live server (0: physics only)",
    )
    p.add_argument(
        "--seconds",
        metavar="S",
        type=number(0, 600, " s", lo_open=True),
        default=5.0,
        help="how long to measure the sessions",
    )
    p.add_argument(
        "--background-load",
        metavar="K",
        type=number(0, 64, whole=True),
        default=0,
        help="with --sessions: K busy processes (other programs holding the cores) during the bench",
    )


# --- figure ------------------------------------------------------------------------------------


def figure_flags(p: argparse.ArgumentParser) -> None:
    p.add_argument("preset", metavar="PRESET", help="a name from 'vbic-demo presets' or a .toml path")
    p.add_argument("--out", metavar="FILE.png", required=True, help="the PNG, replaced whole at the end")
    p.add_argument("--set", metavar="KEY=VALUE", action="append", default=[], help="as for 'run' (repeatable)")
    p.add_argument("--no-analytic", action="store_true", help="leave out eq. 14's analytic curves")
    p.add_argument(
        "--size",
        metavar="WxH",
        type=pixels,
        help="the PNG's size in pixels, e.g. 1280x800 (default: the layout's own shape)",
    )


def command_figure(args: argparse.Namespace) -> int:
    from .run.atomic_file import atomic_output
    from .run.figure import render_png
    from .run.figure_data import MAX_CASES, run_figure
    from .scenario import preset

    if not args.out.lower().endswith(".png"):
        raise UsageError(f"--out: '{args.out[:60]}' is not a .png file name")
    loaded = preset.load(args.preset, parse_overrides(args.set), max_cases=MAX_CASES)  # refused before reading cases
    try:
        with sigterm_as_interrupt(), atomic_output(args.out, binary=True) as out:  # --out checked before the run
            with warnings.catch_warnings():  # numpy's overflow notes, matplotlib's layout advice: not the user's
                warnings.simplefilter("ignore")  # business; a failure is one line (DivergenceError, ...) or none
                run = run_figure(loaded)
                out.write(render_png(run, analytic=not args.no_analytic, size=args.size))
    except OutputError as err:
        raise UsageError(f"--out: {err}") from None
    print(f"{args.out}: {len(run.labels)} case(s), {len(run.panels)} panel(s)")
    return 0


def command_bench(args: argparse.Namespace) -> int:
    if args.sessions:
        from .bench.sessions import bench_sessions

        return bench_sessions(args.sessions, args.seconds, args.background_load)
    if args.background_load:
        raise UsageError("--background-load: needs --sessions N (the load is measured against served tabs)")
    from .bench.physics import bench_physics

    return bench_physics()


COMMANDS = (
    Command(
        "serve",
        "start the web app (the default: 'vbic-demo --port 9000' is 'vbic-demo serve --port 9000')",
        serve_flags,
        command_serve,
    ),
    Command("run", "simulate a preset headless and write its CSV", run_flags, command_run),
    Command("figure", "reproduce a preset's figure as a PNG in the paper's layout", figure_flags, command_figure),
    Command("record", "record a preset case's 3-D scene as a page that plays offline", record_flags, command_record),
    Command("site", "a static course site: each preset's replay, figure, data, parameters", site_flags, command_site),
    Command("presets", "list the presets with their titles", lambda p: None, command_presets),
    Command("bench", "physics / server benchmark", bench_flags, command_bench),
)


# --- parsing and the last-resort handler -------------------------------------------------------


def build_parser() -> Parser:
    parser = Parser(prog=PROG, allow_abbrev=False, description=DESCRIPTION)
    commands = parser.add_subparsers(title="commands", metavar="COMMAND", parser_class=Parser)
    for command in COMMANDS:
        sub = commands.add_parser(command.name, help=command.help, description=command.help, allow_abbrev=False)
        command.flags(sub)
        sub.set_defaults(command=command)
    return parser


def parse(argv: Sequence[str]) -> argparse.Namespace:
    """argv (without the program name) → the namespace of one command (``args.command``)."""
    argv = list(argv)
    names = [command.name for command in COMMANDS]
    if argv[:1] == ["help"]:
        argv[0] = "--help"
    if not argv or argv[0] not in names + ["-h", "--help"]:
        argv.insert(0, "serve")
    args, extra = build_parser().parse_known_args(argv)
    if extra and extra[0].startswith("-"):
        raise UsageError(f"unknown option '{extra[0][:60]}' for '{argv[0]}' (see {PROG} {argv[0]} --help)")
    if extra:
        raise UsageError(f"unexpected argument '{extra[0][:60]}' (commands: {', '.join(names)}; see {PROG} --help)")
    return args


def main(argv: Sequence[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        try:
            args = parse(argv)
        except SystemExit as done:  # --help printed
            return int(done.code or 0)
        return args.command.run(args)
    except VbicError as err:
        return _say(f"error: {err}", 2)
    except KeyboardInterrupt:
        return _say("interrupted (nothing written)", 130)
    except BrokenPipeError:  # the reader left, e.g. 'vbic-demo presets | head -1': not an error
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # so the exit's flush is quiet
        return 0
    except OSError as err:  # the environment refused (a file, a port): the user's to fix
        return _say(f"error: {err}", 2)
    except Exception as err:  # noqa: BLE001 - the last resort: one line naming the bug, no traceback
        if _interrupted(err):  # a library that wrapped the Ctrl-C in an error of its own (a compiler's)
            return _say("interrupted (nothing written)", 130)
        return _say(f"internal error (a bug, please report it): {_describe(err)}", 1)


def _say(line: str, status: int) -> int:
    print(f"{PROG}: {line.splitlines()[0] if line else line}"[:400], file=sys.stderr)
    return status


def _interrupted(err: BaseException) -> bool:
    """A KeyboardInterrupt is the error or caused it (``__cause__``/``__context__``, each error once)."""
    seen: set[int] = set()
    while err is not None and id(err) not in seen:
        if isinstance(err, KeyboardInterrupt):
            return True
        seen.add(id(err))
        err = err.__cause__ or err.__context__
    return False


def _describe(err: BaseException) -> str:
    frames = traceback.extract_tb(err.__traceback__)
    where = f" at {Path(frames[-1].filename).name}:{frames[-1].lineno}" if frames else ""
    text = str(err).splitlines()[0] if str(err) else ""
    return f"{type(err).__name__}{': ' + text if text else ''}{where}"


if __name__ == "__main__":
    sys.exit(main())
