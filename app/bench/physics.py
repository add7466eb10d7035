"""``vbic-demo bench``: cost of one control + physics step, against one bare ``pin.aba``.

Timed in one process, each figure the median of several repeats of a long
loop, so that ratios are comparable on a noisy machine. Prints, per robot, µs
per step compiled (``physics.planar_kernel``, the Panda ``physics.arm_kernel``; numba) and pure Python, and the
compiled step's Pinocchio calls alone; then the CPU time to run every preset's
every case headless in this process (split: the compiled loop's cases, ``run.compiled_run``, and
those stepped one at a time); `vbic-demo run fig4` from outside (whole processes, --duration 20
minus --duration 0.01, per step, against a bare planar4 ``pin.aba``); and as its last line
``ratio_to_aba R`` (the worst robot's step cost / bare ABA, for the step the app runs: compiled when
numba is there; the planar arms: the 3-D Panda's is ``ratio_to_aba_3d``; without its package the
Panda is skipped with one line).
"""

from __future__ import annotations

import statistics
import time

import numpy as np
import pinocchio as pin

from ..exceptions import RobotError
from ..physics.robot import Robot
from ..run import runner
from ..run.simulation import Simulation
from ..scenario import preset
from ..scenario.objects import OscillateMotion
from ..scenario.params import ControlParams, EndpointImpedance, VirtualImpedance
from ..scenario.resources import preset_names

__all__ = ["CLI_REPEATS", "REPEATS", "bench_physics", "bench_simulation"]

REPEATS = 7  # repeats per timed function, interleaved; the median is printed (the host's speed swings)
CLI_REPEATS = 3  # whole `vbic-demo run` processes per duration, alternated (each ~1-2 s)


def _cpu_us(fn, n: int) -> float:
    """µs of CPU time per call over n calls (this process's CPU time, not the wall clock: a shared
    machine's other programs preempt a loop, which would count against the interpreter-heavy step)."""
    t0 = time.process_time()
    for _ in range(n):
        fn()
    return (time.process_time() - t0) / n * 1e6


def _medians_us(fns: dict, n: int) -> dict:
    """Median µs of each of ``fns`` over REPEATS rounds, the functions interleaved within a round (so that
    ratios between them are taken at the same load)."""
    samples: dict = {name: [] for name in fns}
    for _ in range(REPEATS):
        for name, fn in fns.items():
            samples[name].append(_cpu_us(fn, n))
    return {name: statistics.median(values) for name, values in samples.items()}


def bench_simulation(robot: Robot) -> Simulation:
    """The object oscillates through the sphere, so both branches of eq. 8 are timed (a 3-D robot: in 3-D)."""
    d = robot.task_dim
    diag = lambda a, b: np.diag([a, b] + [b] * (d - 2))
    params = ControlParams(
        EndpointImpedance(diag(1.0, 1.0), diag(20.0, 20.0), diag(100.0, 100.0), np.zeros(d)),
        VirtualImpedance(0.3, diag(0.5, 0.5), diag(10.0, 10.0), diag(50.0, 50.0)),
    )
    x0 = robot.tip_position(robot.q0)
    motion = OscillateMotion((x0[0] + 0.3, *x0[1:]), 0.3, 2.0, (1.0,) + (0.0,) * (d - 1))
    return Simulation(robot, params, motion, dt=0.001)


def _stepper(sim: Simulation):
    def step() -> None:
        if sim.steps >= 8000:
            sim.reset()
        sim.step()

    sim.step()  # (the compiled kernel is built, or loaded from its cache, on the first step)
    return step


def _bench_robot(name: str, steps: int) -> tuple[float, float | None, float, float]:
    """Median µs of: one pure-Python step, one compiled step (None without it), one bare pin.aba, the
    compiled step's Pinocchio calls alone (``Robot.free_motion``: what no arrangement of the algebra removes)."""
    robot = Robot(name)
    q, v, tau = robot.q0.copy(), np.full(robot.nq, 0.1), np.zeros(robot.nq)
    model, data = robot.model, robot.data
    compiled = bench_simulation(robot)
    pure = bench_simulation(robot)
    pure.compiled = None
    fns = {"aba": lambda: pin.aba(model, data, q, v, tau), "pure": _stepper(pure)}
    if compiled.compiled is not None:
        fns.update(compiled=_stepper(compiled), pinocchio=lambda: robot.free_motion(q, v))
    us = _medians_us(fns, steps)
    return us["pure"], us.get("compiled"), us["aba"], us.get("pinocchio", float("nan"))


def bench_physics(steps: int = 2000) -> int:
    ratios = {}
    for name in ("planar4", "kobelco3", "panda"):  # panda: the 3-D law, gravity compensated (arm_kernel)
        try:
            pure_us, compiled_us, aba_us, pin_us = _bench_robot(name, steps)
        except RobotError as err:  # the Panda without its package
            print(f"{name:9s} skipped: {err}")
            continue
        ratios[name] = (pure_us if compiled_us is None else compiled_us) / aba_us
        compiled = (
            f"compiled {compiled_us:5.1f} us ratio {compiled_us / aba_us:4.1f}   "
            f"its Pinocchio calls {pin_us:4.1f} us = {pin_us / aba_us:3.1f} x aba   "
            if compiled_us is not None
            else "compiled (none: VBIC_DEMO_PURE set)   "
        )
        print(
            f"{name:9s} step {compiled}pure {pure_us:5.1f} us ratio {pure_us / aba_us:4.1f}   "
            f"(control + physics + X_v, dt 1 ms)   bare pin.aba {aba_us:4.2f} us"
        )
    _bench_presets()
    cpu, wall, aba_us = _bench_cli_run()
    print(
        f"run fig4  {cpu:5.2f} us CPU per step from outside (`vbic-demo run fig4 --duration 20` minus "
        f"`--duration 0.01`, the processes' user + sys, medians of {CLI_REPEATS}; wall {wall:5.2f} us), bare "
        f"pin.aba {aba_us:4.2f} us: ratio {cpu / aba_us:4.2f} (wall {wall / aba_us:4.2f}; target <= 3)"
    )
    if "panda" in ratios:
        print(f"ratio_to_aba_3d {ratios['panda']:.1f} (panda, the 3-D law)")
    print(f"ratio_to_aba {max(ratios['planar4'], ratios['kobelco3']):.1f}")  # the planar arms' step
    return 0


def _bench_presets() -> None:
    """Every shipped preset's every case headless in this process (the compiled code loaded first), split
    into the cases the compiled loop runs and those that fall back to one step at a time."""
    from ..run import compiled_run
    from ..run.factory import build_simulation

    runner.run_case(preset.load("fig4").cases[0], duration=0.01)  # (load the compiled code: start-up's part)
    walls = {True: [0, 0, 0.0], False: [0, 0, 0.0]}  # compiled? → cases, steps, CPU s
    wall = 0.0
    for name in preset_names():
        try:
            cases = preset.load(name).cases
        except RobotError:  # a Panda preset without the Panda's package (said above)
            continue
        robot = None  # (one per preset, loaded within the timing, as ``runner.run_cases`` loads it)
        for case in cases:
            compiled = compiled_run.why_not(build_simulation(case)) is None
            t0, c0 = time.perf_counter(), time.process_time()
            robot = robot if robot is not None and robot.name == case.robot else Robot(case.robot)
            steps = len(runner.run_case(case, robot=robot).data)
            entry = walls[compiled]
            entry[0], entry[1] = entry[0] + 1, entry[1] + steps
            entry[2] += time.process_time() - c0
            wall += time.perf_counter() - t0
    (c_cases, c_steps, c_cpu), (s_cases, s_steps, s_cpu) = walls[True], walls[False]
    print(
        f"presets   {c_cases + s_cases} cases, {c_steps + s_steps} steps headless in {c_cpu + s_cpu:.2f} s CPU "
        f"beyond start-up (wall {wall:.2f} s; target <= 2 s): compiled loop {c_cases} cases {c_steps} steps "
        f"{c_cpu:.2f} s ({c_cpu / max(c_steps, 1) * 1e6:.1f} us/step), stepped {s_cases} cases {s_steps} steps "
        f"{s_cpu:.2f} s ({s_cpu / max(s_steps, 1) * 1e6:.1f} us/step)"
    )


def _bench_cli_run() -> tuple[float, float, float]:
    """µs per step of `vbic-demo run fig4` from outside: whole processes, --duration 20 minus --duration 0.01
    over the steps between, as CPU time (the child's user + sys: what a loaded machine's other programs do
    not add) and wall time; and a bare planar4 pin.aba's CPU µs in this process, timed between them."""
    import resource
    import subprocess
    import sys
    import tempfile
    from pathlib import Path

    robot = Robot("planar4")
    q, v, tau = robot.q0.copy(), np.full(robot.nq, 0.1), np.zeros(robot.nq)
    cpus: dict = {20.0: [], 0.01: []}
    walls: dict = {20.0: [], 0.01: []}
    abas = []
    with tempfile.TemporaryDirectory() as folder:
        out = str(Path(folder) / "fig4.csv")
        for _ in range(CLI_REPEATS):
            for duration in cpus:
                command = [sys.executable, "-m", "vbic_demo", "run", "fig4", "--duration", str(duration), "--out", out]
                before = resource.getrusage(resource.RUSAGE_CHILDREN)
                t0 = time.perf_counter()
                subprocess.run(command, check=True, capture_output=True)
                walls[duration].append(time.perf_counter() - t0)
                after = resource.getrusage(resource.RUSAGE_CHILDREN)
                cpus[duration].append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
            abas.append(_cpu_us(lambda: pin.aba(robot.model, robot.data, q, v, tau), 20000))
    cases = len(preset.load("fig4").cases)
    steps = cases * (round(20.0 / 0.001) - round(0.01 / 0.001))
    per = lambda runs: (statistics.median(runs[20.0]) - statistics.median(runs[0.01])) / steps * 1e6  # noqa: E731
    return per(cpus), per(walls), statistics.median(abas)
