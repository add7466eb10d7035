"""The one place a ``Simulation`` is built from a preset case (headless runs, the live session, Reproduce)."""

from __future__ import annotations

import dataclasses

from ..physics.robot import Robot
from ..scenario.preset import Preset
from .line_of_sight import LED_RADIUS, sight_for
from .object_tracks import ObjectTrack
from .simulation import Simulation


def build_simulation(case: Preset, robot: Robot | None = None) -> Simulation:
    """The case's arm (``robot`` reused when it is that arm), control parameters, object motion
    (``case.obj`` placed at X(0)), sensor (``case.sensor``) and contact, at the case's dt and θ(0)."""
    if robot is None or robot.name != case.robot:
        robot = Robot(case.robot)
    x0 = robot.tip_position(case.q0)
    motion = case.obj.build(x0)
    sensor = case.sensor.build(case.dt)
    objects = tuple(
        ObjectTrack(o.build(x0), _own_seed(case.sensor, k).build(case.dt), o.radius, o.name)
        for k, o in enumerate(case.objects, start=1)
    )
    camera = getattr(case.sensor, "camera", None)  # where the sensor is: its ranges (``place``)
    origin = x0 if camera is None else tuple(float(x) + float(c) for x, c in zip(x0, camera))
    for placed in (sensor, *(o.sensor for o in objects)):
        if hasattr(placed, "place"):
            placed.place(origin)
    contact = case.table("contact")
    sight = sight_for(case.sensor, x0, (LED_RADIUS, *(o.radius for o in case.objects)))
    sim = Simulation(robot, case.params, motion, case.dt, case.q0, sensor, contact, objects, sight)
    sim.sensor_origin = origin
    return sim


def _own_seed(sensor, k: int):
    """Object k's sensor: the same device, its noise and dropouts drawn from seed + k (independent)."""
    seed = getattr(sensor, "seed", None)
    return sensor if seed is None else dataclasses.replace(sensor, seed=seed + k)
