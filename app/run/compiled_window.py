"""A live simulation's next steps in one compiled call (``physics.run_kernel``), from wherever it is.

A tab's physics advances a quantum at a time (10 steps at 1 ms, ``web/live/worker.py``). Stepped one
``Simulation.step`` at a time, each step costs a Pinocchio pass and the Python glue around the
compiled law (~15 µs); in the whole-run loop the same step costs ~4 µs, and one call ~10 µs more. So
``CompiledWindow.advance`` hands a quantum's steps to that loop: the object's states at the steps'
times taken first (``objects.states``: a dragged object's filter stepped as ``Simulation.step`` would
step it), the arm, X_v, t, steps and near-singular count left as the stepped path would leave them,
and the ``StepSample`` of each step asked for built from its row.

It covers what both the loop and a live sample can carry: everything ``compiled_run.why_not`` lets
through, with a perfect sensor (a camera's frames depend on its own state, reset by a whole run), one
object (the samples of objects 1 … n carry each one's force, which the rows do not), no line of sight
and no link spheres (the sample carries their forces for the scene). Anything else, or a step the loop
stops before (a blow-up, a singular M_e + M_o Q), is ``Simulation.step``'s, which raises the error
naming it. ``tests/test_compiled_window.py`` holds both paths equal to 1e-12.
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..physics import avoid_kernel, compile_cache, contact_kernel, law_kernel, run_kernel
from ..physics import planar_kernel as pk
from ..physics.ideal import TaskState
from ..physics.plant import JointState
from ..scenario.objects import states
from ..scenario.sensor import PerfectSensor
from . import compiled_run
from .simulation import MAX_JOINT_SPEED, MAX_TASK_SPEED
from .step_sample import StepSample

__all__ = ["BLOCK", "READY_EVERY", "CompiledWindow", "compile_loop", "compiled", "ready"]

BLOCK = 512  # steps of a timed motion's states computed at once (0.5 s): one numpy pass, not one per quantum

READY_EVERY = 5.0  # s between two looks at the compile cache while the loop is not there: a stat of 6 files


class _Ready:
    """This process's answer of ``ready``: False until the loop is in the cache (looked at every READY_EVERY)."""

    def __init__(self) -> None:
        self.value = False
        self.looked = -math.inf  # when the cache was last looked at (time.monotonic)


_READY = _Ready()


def ready() -> bool:
    """Whether the loop runs live steps in this process: it is in the compile cache (``compile_cache``'s
    stamp; loading it then takes ~1 s, once: a physics worker asks as it starts). Never compiled here: that
    takes 15-45 s, which a worker's tabs would stall for. While it is not there (a first launch, a changed
    source), the live steps are ``Simulation.step``'s, the server has the figure pool compile it
    (``compile_in_background``), and this looks again every READY_EVERY."""
    if _READY.value:
        return True
    now = time.monotonic()
    if now - _READY.looked >= READY_EVERY:
        _READY.looked = now
        if compiled():
            run_kernel.kernel()
            _READY.value = True
    return _READY.value


def compiled() -> bool:
    """The loop is in the compile cache, from these very sources (and numba is installed)."""
    return pk.available() and compile_cache.is_compiled(run_kernel.NAME, run_kernel.sources())


def compile_loop() -> None:
    """Compile the loop into the cache (a few steps of a headless run: ``compiled_run`` marks it compiled);
    for the figure pool's niced process, while the server serves (``compile_in_background``)."""
    from ..scenario.preset import load
    from .runner import run_case

    compile_cache.hush()  # (the server said "compiling the physics (once)" if it compiled, and serves by now)
    run_case(load("fig4").cases[0], duration=0.01)


class CompiledWindow:
    """One simulation's packed parameters for the loop (repacked when the app swaps them), and its buffers."""

    def __init__(self) -> None:
        self._for: tuple = ()  # (params, sensor, contact, objects, sight, robot, ready()): what ``_fits`` is for
        self._fits = False
        self.loop = None
        self.packed: tuple = ()  # the loop's arguments that depend on the parameters alone
        self.status = np.zeros(4, dtype=np.int64)
        self.data = np.zeros((0, 0))
        self.nears = np.zeros(0)
        self.flags = np.zeros((1, 0))
        self.x_desired = np.zeros(0)  # X_d, for the packed parameters
        self._motion = None  # the motion whose states ``_objs`` holds, from step ``_base`` on
        self._objs, self._shown, self._base = np.zeros((1, 0, 3, 0)), np.zeros((0, 0)), 0

    def fits(self, sim) -> bool:
        """True when the loop steps this simulation live (cheap while nothing was swapped: identity checks)."""
        key = (sim.params, sim.sensor, sim.contact, sim.objects, sim.sight, sim.robot, ready())
        if len(key) == len(self._for) and all(a is b for a, b in zip(key, self._for)):
            return self._fits
        self._for = key
        params = sim.params
        self._fits = (
            key[-1]
            and sim.sensor.__class__ is PerfectSensor
            and not sim.objects
            and sim.sight is None
            and not params.whole_arm.enabled
            and not sim.contact.enabled  # (its peaks the panel shows: ``Simulation.step`` keeps them)
            and compiled_run.why_not(sim) is None
        )
        if self._fits:
            self.loop = run_kernel.kernel()  # (loaded by ``ready``)
            law = law_kernel.Packed(params)
            literal = params.law.kind == "vbic" and params.virtual.injection != "eq9"
            kind, other = avoid_kernel.pack(params)
            prm = pk.pack_params(params, sim.robot, sim.q0, sim.dt)
            nearest = params.virtual.combine == "nearest"
            self.packed = (compiled_run.chain_of(sim.robot), nearest, prm, law, literal, kind, other)
            self.x_desired = np.array(sim.x_desired_world, dtype=float)
        return self._fits

    def _objects(self, sim, first: int, n: int, d: int) -> tuple[np.ndarray, np.ndarray, int]:
        """(objs, shown, base): X_o, Ẋ_o, Ẍ_o (1, rows, 3, d) and X_o (rows, d) at steps base, base + 1, …
        through first + n − 1, base the multiple of 64 at or before ``first``. A motion given by its time
        (``states``: frozen, the same at the same t) is computed BLOCK steps at a time and kept; a dragged
        LED's filter steps to each time it is asked, in order: only the n steps it is asked for now."""
        motion, dt, base = sim.motion, sim.dt, first & ~63
        if getattr(motion, "states", None) is None:
            objs = np.empty((1, first - base + n, 3, d))
            objs[0, first - base :] = states(motion, (first + np.arange(n)) * dt, d)
            return objs, np.ascontiguousarray(objs[0, :, 0]), base
        held = self._objs
        if motion is not self._motion or first < self._base or first + n > self._base + held.shape[1]:
            rows = max(BLOCK, first - base + n)
            held = np.ascontiguousarray(states(motion, (base + np.arange(rows)) * dt, d)[None])
            self._objs, self._shown, self._motion, self._base = held, np.ascontiguousarray(held[0, :, 0]), motion, base
        return held, self._shown, self._base

    def advance(self, sim, n: int, every: int, samples: list) -> tuple[int, StepSample | None]:
        """Up to ``n`` steps of ``sim`` (which ``fits``); the sample of each step after which ``sim.steps``
        is a multiple of ``every`` is appended to ``samples``. Returns (steps done, the last one's sample:
        None if none); fewer than ``n`` when the loop stopped before a step the stepped path must take."""
        d, nq, dt = sim.robot.task_dim, sim.robot.nq, sim.dt
        chain, nearest, prm, law, literal, kind, other = self.packed
        first = sim.steps
        objs, shown, base = self._objects(sim, first, n, d)
        off = first - base  # (base: a multiple of 64, so row k checks the joint speeds where the step does)
        end = off + n
        width = 1 + 7 * d + 1 + nq + d + 1  # the loop's row: t, 7 d-vectors, inside, θ, X_o seen, |F_c|
        if self.data.shape[0] < end or self.data.shape[1] != width:  # (buffers of at least `end` rows, kept)
            rows = max(end, BLOCK + 64)
            self.data, self.nears, self.flags = np.empty((rows, width)), np.empty(rows), np.ones((1, rows))
        q, v = sim.joints
        state = np.concatenate((q, v, sim.ideal.x, sim.ideal.xdot)).astype(float)
        status = self.status
        status[:] = 0
        self.loop(
            chain, objs, objs, objs, shown, self.flags, False, nearest, _NO_POINTS, _NO_LPRM, _NO_FRAMES, _no_hist(d),
            self.x_desired, prm, _NO_CONTACT, _NO_SUBS, -1, law.mats, law.gains, law.exact, law.adaptive, literal,
            kind, other, sim.substeps, _LIMITS, state, self.data, status, self.nears, off, end,
        )  # fmt: skip
        done = int(status[1]) - off
        if done == 0:
            return 0, None
        sim.joints = JointState(state[:nq].copy(), state[nq : 2 * nq].copy())
        sim.ideal = TaskState(tuple(state[2 * nq : 2 * nq + d].tolist()), tuple(state[2 * nq + d :].tolist()))
        sim.near_singular_steps += int(status[2])
        sim.steps = first + done
        sim.t = sim.steps * dt
        for k in range(-first % every - 1, done, every):  # (the steps after which steps % every == 0)
            if k >= 0:
                samples.append(self._sample(off + k, first + k, dt, d, nq))
        return done, self._sample(off + done - 1, first + done - 1, dt, d, nq)

    def _sample(self, k: int, step: int, dt: float, d: int, nq: int) -> StepSample:
        """Row k's ``StepSample`` (of step ``step``), as ``Simulation.step`` makes it (t: steps × dt before it)."""
        row = self.data[k].tolist()
        g = [1 + i * d for i in range(7)]
        vec = lambda at: tuple(row[at : at + d])  # noqa: E731
        at_q = 1 + 7 * d + 1
        position = vec(g[1])
        return StepSample(
            step * dt, vec(g[0]), position, vec(g[2]), vec(g[3]), row[at_q - 1] > 0.0,
            np.array(row[at_q : at_q + nq]), vec(g[4]), vec(g[5]), vec(g[6]), bool(self.nears[k] > 0.0), position,
        )  # fmt: skip


def _no_hist(d: int) -> np.ndarray:
    return _HISTS.setdefault(d, np.empty((0, 2, d)))


_HISTS: dict[int, np.ndarray] = {}  # d → an empty (0, 2, d) array: no camera that sees X_r
_NO_POINTS, _NO_LPRM = np.zeros((0, 4)), np.zeros(10)  # no link spheres (``links_kernel.pack``'s arrays)
_NO_FRAMES = np.zeros(0, dtype=np.int64)  # no camera that sees X_r (``relative_frames``)
_NO_CONTACT, _NO_SUBS = np.zeros(contact_kernel.SIZE), np.zeros((1, 0, 2, 1))  # contact off (``contact_kernel``)
_LIMITS = np.array((MAX_TASK_SPEED, MAX_JOINT_SPEED))  # Simulation.check_speeds' bounds
