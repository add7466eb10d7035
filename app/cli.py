"""``vbic-demo`` command line: serve (default), run, presets, bench.

A small typed parser of our own (no argparse, no globals): each command is a
frozen dataclass of options; any bad flag or value is a UsageError, printed as
one line with exit status 2.
"""

from __future__ import annotations

import sys
import tomllib
from collections.abc import Sequence
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

from .exceptions import UsageError, VbicError

USAGE = """usage:
  vbic-demo [--host HOST] [--port PORT] [--preset NAME] [--shared]   start the web app
  vbic-demo run PRESET [--duration S] [--set KEY=VALUE ...] [--every N] --out FILE.csv
  vbic-demo presets                                                  list presets with titles
  vbic-demo bench [--sessions N] [--seconds S]                       physics / server benchmark"""


@dataclass(frozen=True)
class ServeOptions:
    host: str = "127.0.0.1"
    port: int = 8080
    preset: str = "fig4"
    shared: bool = False


@dataclass(frozen=True)
class RunOptions:
    preset: str = ""
    out: str = ""
    duration: float | None = None
    every: int = 1
    set: tuple[str, ...] = field(default_factory=tuple)


@dataclass(frozen=True)
class BenchOptions:
    sessions: int = 0
    seconds: float = 5.0


@dataclass(frozen=True)
class PresetsOptions:
    pass


MAX_DURATION = 3600.0  # s, as the preset key ``duration``

COMMANDS = {"run": RunOptions, "presets": PresetsOptions, "bench": BenchOptions}


def parse(argv: Sequence[str]) -> Any:
    """argv (without the program name) → one of the *Options dataclasses."""
    args = list(argv)
    command = args.pop(0) if args and args[0] in COMMANDS else None
    options_type = COMMANDS[command] if command else ServeOptions
    types = {f.name: f.type for f in fields(options_type)}
    values: dict[str, Any] = {}
    positional: list[str] = []
    while args:
        arg = args.pop(0)
        if not arg.startswith("--"):
            positional.append(arg)
            continue
        name, _, inline = arg[2:].partition("=")
        key = name.replace("-", "_")
        if key not in types:
            raise UsageError(f"unknown option --{name} for '{command or 'vbic-demo'}' (see vbic-demo --help)")
        if "bool" in types[key]:
            values[key] = True
            continue
        if not inline and not args:
            raise UsageError(f"--{name} needs a value")
        raw = inline or args.pop(0)
        if key == "set":
            values["set"] = values.get("set", ()) + (raw,)
        else:
            values[key] = _convert(name, raw, types[key])
    if command == "run":
        if len(positional) != 1:
            raise UsageError("run needs exactly one PRESET (a name from 'vbic-demo presets' or a .toml path)")
        values["preset"] = positional[0]
        if "out" not in values:
            raise UsageError("run needs --out FILE.csv")
        if values.get("every", 1) < 1:
            raise UsageError(f"--every must be >= 1, got {values['every']}")
        if values.get("duration") is not None and not 0 < values["duration"] <= MAX_DURATION:
            raise UsageError(f"--duration must be in (0, {MAX_DURATION:g}] s, got {values['duration']}")
    elif positional:
        raise UsageError(f"unexpected argument '{positional[0]}' (see vbic-demo --help)")
    if command is None and not 0 < values.get("port", 8080) < 65536:
        raise UsageError(f"--port must be 1-65535, got {values['port']}")
    if command == "bench" and not (0 <= values.get("sessions", 0) <= 100 and 0 < values.get("seconds", 5.0) <= 600):
        raise UsageError("--sessions must be 0-100 and --seconds in (0, 600]")
    return options_type(**values)


def _convert(name: str, raw: str, type_name: str) -> Any:
    try:
        if "int" in type_name:
            return int(raw)
        if "float" in type_name:
            return float(raw)
    except ValueError:
        raise UsageError(f"--{name}: '{raw}' is not a {'whole ' if 'int' in type_name else ''}number") from None
    return raw


def parse_overrides(items: Sequence[str]) -> dict[str, Any]:
    """``KEY=VALUE`` with VALUE a TOML value (``virtual.K=[70,70]``); a bare word is a string."""
    overrides = {}
    for item in items:
        key, sep, text = item.partition("=")
        if not sep or not key.strip():
            raise UsageError(f"--set '{item}': expected KEY=VALUE, e.g. --set virtual.K=[70,70]")
        try:
            value = tomllib.loads(f"v = {text}")["v"]
        except tomllib.TOMLDecodeError:
            value = text
        overrides[key.strip()] = value
    return overrides


def command_run(options: RunOptions) -> int:
    from .run import runner
    from .scenario import preset

    presets = preset.load(options.preset, parse_overrides(options.set))
    out = Path(options.out)
    if not out.parent.is_dir():
        raise UsageError(f"--out: folder '{out.parent}' does not exist")
    results = []
    for case in presets.cases:
        result = runner.run_case(case, options.duration)
        if result.near_singular_steps:
            print(
                f"warning: {case.label}: near a singular posture for {result.near_singular_steps} steps "
                "(damped inverse used)",
                file=sys.stderr,
            )
        results.append(result)
    rows = runner.write_csv(out, results, options.every)
    print(f"{out}: {len(results)} case(s), {rows} rows")
    return 0


def command_presets(options: PresetsOptions) -> int:
    from .scenario import preset
    from .scenario.resources import preset_names

    for name in preset_names():
        try:
            loaded = preset.load(name)
            print(f"{name:10s} {loaded.base.title}  ({len(loaded.cases)} case(s))")
        except VbicError as err:
            print(f"{name:10s} INVALID: {err}")
    return 0


def command_bench(options: BenchOptions) -> int:
    if options.sessions:
        from .web.bench_sessions import bench_sessions

        return bench_sessions(options.sessions, options.seconds)
    from .run.bench import bench_physics

    return bench_physics()


def command_serve(options: ServeOptions) -> int:
    from .web.server import serve

    return serve(options.host, options.port, options.preset, options.shared)


HANDLERS = {
    RunOptions: command_run,
    PresetsOptions: command_presets,
    BenchOptions: command_bench,
    ServeOptions: command_serve,
}


def main(argv: Sequence[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv and argv[0] in ("-h", "--help", "help"):
        print(USAGE)
        return 0
    try:
        options = parse(argv)
        return HANDLERS[type(options)](options)
    except (VbicError, OSError) as err:
        print(f"vbic-demo: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
