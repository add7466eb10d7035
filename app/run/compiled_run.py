"""A headless run's steps in one compiled call (``physics.run_kernel``), where the case allows it.

``run``, ``figure``, Reproduce and the Python API all run a case through ``runner.run_case``, which
hands its steps here first. The compiled loop covers the paper's law under every ``[virtual]`` reading
and the APF and CBF beside it (``[law] kind``), with a perfect sensor or a camera that sees X_o
(``measures = "object"``: its frames depend on the object alone, so they are taken first, in Python, and
the loop reads them), one object or several (``[[objects]]``, each seen perfectly or by its own object
camera, joined by ``[virtual] combine``), a line of sight that objects block (taken first too), the link
spheres (``links_kernel``), a camera that sees X_r with its "true" rates (its frame rate, latency,
noise, losses and time of flight worked out first, ``relative_frames``: the sensor's Generator, the same
draws in the same order; the frames themselves formed in the loop from the arm's X, Ẋ), contact
(``contact_kernel``: near contact the loop stops before the step for the objects' states at its plant
substeps, ``_substates``), for every arm ``chain_kernel`` packs (planar4, kobelco3 with its friction and
3 plant substeps, the Panda with gravity), and no per-step observer (the course kit's recorder).
Everything else falls back, by name, to ``Simulation.step`` per step (``why_not`` says which): a camera
that sees X_r and estimates the rates from its frames ("difference", "filter": from positions that
depend on the arm), or beside several objects, a line of sight, link spheres or another law; objects 1 …
n seen by such a camera; the arm as an occluder; ``VBIC_DEMO_PURE`` set. A step the loop stops before (a
blow-up, a singular M_e + M_o Q) is the stepped path's too, which raises the error naming it.
"""

from __future__ import annotations

import os
import weakref

import numpy as np

from ..physics import avoid_kernel, chain_kernel, compile_cache, contact_kernel, law_kernel, links_kernel, run_kernel
from ..physics import planar_kernel as pk
from ..physics.ideal import TaskState
from ..physics.plant import JointState
from ..scenario.objects import ObjectState, states
from ..scenario.sensor import PerfectSensor
from ..scenario.vision import VisionSensor
from . import relative_frames
from .compiled_step import KERNEL_ENV

__all__ = ["CHUNK", "advance", "chain_of", "why_not"]

CHUNK = 500  # steps per compiled call: the progress callback's granularity (a call costs ~10 µs)


def why_not(sim) -> str | None:
    """None when the compiled loop runs this simulation's steps, else what sends it to the stepped path."""
    params = sim.params
    reasons = (
        (os.environ.get(KERNEL_ENV), f"{KERNEL_ENV} set"),
        (not pk.available(), "numba is not installed"),
        (not _frames_first(sim.sensor) and not _relative(sim), "a camera that sees X_r (measures = 'relative')"),
        (not all(_frames_first(t.sensor) for t in sim.objects), "objects 1 … n seen by a camera that sees X_r"),
        (sim.sight is not None and sim.sight.arm, "the arm as an occluder (a line of sight by the links)"),
        (params.dim != sim.robot.task_dim, "parameters of another task dimension"),
    )
    for failed, reason in reasons:
        if failed:
            return reason
    if chain_of(sim.robot) is None:
        return f"robot '{sim.robot.name}' is not a serial chain of revolute joints"
    if params.whole_arm.enabled and links_kernel.pack(sim.robot, params.whole_arm) is None:
        return "link spheres on links that are not the chain's joints 1 … n"
    return None


def _frames_first(sensor) -> bool:
    """Whether the sensor's frames depend on the object alone (a perfect sensor, an object camera)."""
    if sensor.__class__ is PerfectSensor:
        return True
    return sensor.__class__ is VisionSensor and sensor.spec.measures == "object"


FAR = 1.0e6  # m: where a hidden object is put (outside every sphere: it adds nothing, as in ``Simulation.step``)


def _relative(sim) -> bool:
    """Whether the loop takes in the camera that sees X_r (its "true" rates, the paper's law, one object,
    no line of sight or link spheres): its frames' schedule is worked out first (``relative_frames``)."""
    sensor, params = sim.sensor, sim.params
    if sensor.__class__ is not VisionSensor or sensor.spec.measures != "relative":
        return False
    alone = params.law.kind == "vbic" and not sim.objects and sim.sight is None and not params.whole_arm.enabled
    return sensor.spec.estimator == "true" and alone


def _frames(sim, objs: np.ndarray, rows: int):
    """(ideal, seens, shown, flags) for ``run_kernel.run`` over ``rows`` steps: each object camera's frames
    (object 0's and each of objects 1 … n's own) and the line of sight's verdicts, taken here step by
    step from a reset sensor and sight as ``Simulation.step`` takes them (both depend on the objects
    alone), leaving them as that step would."""
    sensor, sight = sim.sensor, sim.sight
    seens = objs
    cameras = [(j + 1, t.sensor) for j, t in enumerate(sim.objects) if t.sensor.__class__ is not PerfectSensor]
    if sensor.__class__ is not PerfectSensor and not _relative(sim):
        cameras.insert(0, (0, sensor))
    if cameras:
        seens = objs.copy()
    for j, camera in cameras:
        measure, dt = camera.measure, sim.dt
        camera.reset()
        for k in range(rows):
            true = ObjectState(*(tuple(a) for a in objs[j, k].tolist()))
            seens[j, k] = measure(true, k * dt, None, None)  # (an object camera reads neither X nor Ẋ)
    shown = np.ascontiguousarray(seens[0, :, 0])  # (one array layout: one compiled form)
    flags = np.ones(objs.shape[:2])
    if sight is None:
        return objs, seens, shown, flags
    ideal, law = objs.copy(), seens.copy()
    far = np.zeros((3, objs.shape[-1]))
    far[0, 0] = FAR
    sight.reset()
    for k in range(rows):
        seen = sight.flags(sim.robot, None, [tuple(p) for p in objs[:, k, 0].tolist()])
        measured = [ObjectState(*(tuple(a) for a in state)) for state in seens[:, k].tolist()]
        kept = sight.keep(k * sim.dt, seen, measured)
        if kept[0] is not None:
            shown[k] = kept[0].position
        for j, (flag, state) in enumerate(zip(seen, kept)):
            flags[j, k] = flag
            law[j, k] = far if state is None else state
            if not flag:
                ideal[j, k] = far
    return ideal, law, shown, flags


def _replay_relative(sim, objs: np.ndarray, hist: np.ndarray, rows: int) -> None:
    """A camera that sees X_r as ``Simulation.step`` leaves it after ``rows`` steps (from X, Ẋ at each)."""
    sim.sensor.reset()
    for k in range(rows):
        true = ObjectState(*(tuple(a) for a in objs[0, k].tolist()))
        sim.sensor.measure(true, k * sim.dt, tuple(hist[k, 0].tolist()), tuple(hist[k, 1].tolist()))


def _substates(motions, t0: float, h: float, count: int, d: int) -> np.ndarray:
    """X_o, Ẋ_o of each object at t0 + i h, i = 0 … count − 1 (``ContactLoad``'s instants), (K, count, 2, d)."""
    times = np.array([t0 + i * h for i in range(count)])
    return np.ascontiguousarray(np.stack([states(motion, times, d)[:, :2] for motion in motions]))


_CHAINS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()  # Robot → its packed chain (or None)


def chain_of(robot):
    """The robot's packed chain, once per Robot (``chain_kernel.pack``: None if it has none)."""
    if robot not in _CHAINS:
        _CHAINS[robot] = chain_kernel.pack(robot)
    return _CHAINS[robot]


def advance(sim, data: np.ndarray, rows: int, progress=None) -> int:
    """Fill ``data[k]`` for k = 0 … rows − 1 from a fresh ``sim`` (t = 0) in compiled calls; returns the
    first row not filled (``rows``, or the step the stepped path must take) with ``sim``'s state, t,
    steps and near-singular count as they are at that row. ``progress(fraction)`` every CHUNK steps."""
    from .simulation import MAX_JOINT_SPEED, MAX_TASK_SPEED

    robot, params, n, d = sim.robot, sim.params, sim.robot.nq, sim.robot.task_dim
    loop = run_kernel.kernel()
    first = not compile_cache.is_compiled(run_kernel.NAME, run_kernel.sources())
    if first:
        compile_cache.announce()
    law = law_kernel.Packed(params)
    literal = params.law.kind == "vbic" and params.virtual.injection != "eq9"
    kind, other = avoid_kernel.pack(params)
    if sim.objects:  # several objects: the paper's law joined over them (``several``), whatever [law] says
        literal, kind = params.virtual.injection != "eq9", avoid_kernel.VBIC
    prm = pk.pack_params(params, robot, sim.q0, sim.dt)
    times = np.arange(rows) * sim.dt
    objs = np.stack([states(sim.motion, times, d)] + [states(track.motion, times, d) for track in sim.objects])
    ideal, seens, shown, flags = _frames(sim, objs, rows)
    cells = bool(sim.objects) or sim.sight is not None
    nearest = params.virtual.combine == "nearest"
    relative = _relative(sim)
    frames, hist = np.zeros(0, dtype=np.int64), np.empty((rows if relative else 0, 2, d))
    if relative:  # (one object, no sight: seens, shown are objs and its X_o until here)
        frames, errors = relative_frames.schedule(sim.sensor, objs[0, :, 0], sim.dt)
        seens = objs.copy()
        seens[0, :, 0] += errors
        shown = np.ascontiguousarray(seens[0, :, 0])
    points, lprm = np.zeros((0, 4)), np.zeros(10)
    if params.whole_arm.enabled:
        points, lprm = links_kernel.pack(robot, params.whole_arm)
    xd = np.array(sim.x_desired_world, dtype=float)
    q, v = sim.joints
    state = np.concatenate((q, v, sim.ideal.x, sim.ideal.xdot)).astype(float)
    status, nears = np.zeros(4, dtype=np.int64), np.zeros(0)
    motions = [sim.motion] + [track.motion for track in sim.objects]
    cprm, subs, sub_at = contact_kernel.pack(sim.contact, params, sim.dt), np.zeros((len(motions), 0, 2, d)), -1
    limits = np.array((MAX_TASK_SPEED, MAX_JOINT_SPEED))
    chain = chain_of(robot)
    k = 0
    while k < rows:
        end = min(rows, k + CHUNK)
        loop(chain, objs, ideal, seens, shown, flags, cells, nearest, points, lprm, frames, hist, xd, prm, cprm,
             subs, sub_at, law.mats, law.gains, law.exact, law.adaptive, literal, kind, other, sim.substeps, limits,
             state, data, status, nears, k, end)  # fmt: skip
        k = int(status[1])
        if status[0] == run_kernel.SUBSTEPS:  # near contact: the objects at step k's plant substeps
            subs, sub_at = _substates(motions, k * sim.dt, sim.dt / int(status[3]), int(status[3]), d), k
            continue
        if status[0] != run_kernel.OK:
            break
        if progress is not None and rows > 1:
            progress(k / (rows - 1))
    if k < rows:  # (the sensor and sight as the stepped path takes them up at step k)
        _frames(sim, objs, k)
        if relative:
            _replay_relative(sim, objs, hist, k)
    if first:
        compile_cache.mark_compiled(run_kernel.NAME, run_kernel.sources())
    sim.joints = JointState(state[:n].copy(), state[n : 2 * n].copy())
    sim.ideal = TaskState(tuple(state[2 * n : 2 * n + d].tolist()), tuple(state[2 * n + d :].tolist()))
    sim.near_singular_steps += int(status[2])
    sim.steps = k
    sim.t = k * sim.dt
    return k
