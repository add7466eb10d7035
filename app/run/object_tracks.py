"""Objects 1 … n of a run (``[[objects]]``): each one's motion, sensor and radius, and what the
arm's other parts see of all of them (the link spheres, contact), docs/design.md §2.

Object 0 stays ``Simulation.motion`` / ``Simulation.sensor``; an ``ObjectTrack`` is one more object
with its own sensor (its own frames, latency, noise and estimator state). The link spheres and the
contact body see every object: their forces add (τ_links = Σ_objects Σ_points J_kᵀ F_k; F_ext = Σ F_c).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..physics.whole_arm import LinkSpheres
from ..scenario.objects import Motion
from ..scenario.sensor import ObjectSensor

__all__ = [
    "ObjectTrack",
    "SummedLoad",
    "add_object",
    "join_link_spheres",
    "object_sensor",
    "remove_object",
    "set_sensor",
]


@dataclass
class ObjectTrack:
    """Object k ≥ 1: its motion X_o,k(t), its sensor (mutable state: owned by the run), radius m, name."""

    motion: Motion
    sensor: ObjectSensor
    radius: float = 0.02
    name: str = ""


def add_object(sim, track: ObjectTrack) -> None:
    """One more object for ``sim`` (a ``Simulation``), from its next step on: object n + 1, its sensor
    fresh; the camera's line of sight (``sim.sight``) sees it, and it occludes, with its radius."""
    track.sensor.reset()
    sim.objects = (*sim.objects, track)
    if sim.sight is not None:
        sim.sight = sim.sight.resized((*sim.sight.radii, float(track.radius)))


def object_sensor(spec, k: int, dt: float, origin) -> ObjectSensor:
    """Object k's own sensor: the device ``spec`` says (a ``[sensor]`` table's, or the spec of a built
    sensor), its noise and dropouts drawn from seed + k (independent of the others'), fresh, placed at
    ``origin`` (world m: its ranges; None: unplaced)."""
    seed = getattr(spec, "seed", None)
    sensor = (spec if seed is None else dataclasses.replace(spec, seed=seed + k)).build(dt)
    if origin is not None and hasattr(sensor, "place"):
        sensor.place(origin)
    return sensor


def set_sensor(sim, sensor: ObjectSensor) -> None:
    """``sensor`` for object 0 of ``sim`` and, from the next step on, a fresh one of the same device for
    each object 1 … n (``object_sensor``): rate, latency, noise and estimator apply to every object."""
    sim.sensor = sensor
    spec = getattr(sensor, "spec", sensor)  # (a perfect sensor is its own spec)
    for k, track in enumerate(sim.objects, start=1):
        track.sensor = object_sensor(spec, k, sim.dt, sim.sensor_origin)


def remove_object(sim, k: int) -> None:
    """Object ``k`` (1 … n; object 0 is ``[object]`` and stays) gone from ``sim``; the objects after
    it move down one. ValueError naming ``k`` if there is no such object."""
    if not 1 <= k <= len(sim.objects):
        raise ValueError(f"object {k}: there are objects 1 … {len(sim.objects)} besides object 0")
    sim.objects = sim.objects[: k - 1] + sim.objects[k:]
    if sim.sight is not None:
        sim.sight = sim.sight.resized(sim.sight.radii[:k] + sim.sight.radii[k + 1 :])


def join_link_spheres(parts: list[LinkSpheres]) -> LinkSpheres:
    """The link spheres against every object: inside if any object is, F_k and τ summed."""
    first = parts[0]
    inside = tuple(any(p.inside[i] for p in parts) for i in range(len(first.positions)))
    forces = tuple(tuple(float(sum(c)) for c in zip(*(p.forces[i] for p in parts))) for i in range(len(inside)))
    taus = [p.tau for p in parts if p.tau is not None]
    tau = None if not taus else np.sum(taus, axis=0)
    return LinkSpheres(first.positions, inside, forces, tau)


class SummedLoad:
    """The plant's contact load of several objects: Σ_k Jᵀ F_c,k at each substep, the largest |F_c,k| kept."""

    def __init__(self, loads: list) -> None:
        self.loads = loads

    @property
    def peak(self) -> float:
        return max(load.peak for load in self.loads)

    def __call__(self, q: np.ndarray, v: np.ndarray, s: float) -> np.ndarray | None:
        parts = [t for t in (load(q, v, s) for load in self.loads) if t is not None]
        return None if not parts else np.sum(parts, axis=0)
