"""The one place a ``Simulation`` is built from a preset case (headless runs, the live session, Reproduce)."""

from __future__ import annotations

from ..physics.robot import Robot
from ..scenario.object_set import ExtraObject
from ..scenario.preset import Preset
from .line_of_sight import LED_RADIUS, sight_for
from .object_tracks import ObjectTrack, object_sensor
from .simulation import Simulation

__all__ = ["build_simulation", "object_track", "sensor_origin"]


def build_simulation(case: Preset, robot: Robot | None = None) -> Simulation:
    """The case's arm (``robot`` reused when it is that arm), control parameters, object motion
    (``case.obj`` placed at X(0)), sensor (``case.sensor``) and contact, at the case's dt and θ(0)."""
    if robot is None or robot.name != case.robot:
        robot = Robot(case.robot)
    x0 = robot.tip_position(case.q0)
    motion = case.obj.build(x0)
    sensor = case.sensor.build(case.dt)
    origin = sensor_origin(case, x0)
    if hasattr(sensor, "place"):
        sensor.place(origin)
    objects = tuple(object_track(case, x0, k, o) for k, o in enumerate(case.objects, start=1))
    contact = case.table("contact")
    sight = sight_for(case.sensor, x0, (LED_RADIUS, *(o.radius for o in case.objects)))
    sim = Simulation(robot, case.params, motion, case.dt, case.q0, sensor, contact, objects, sight)
    sim.sensor_origin = origin
    return sim


def sensor_origin(case: Preset, x0) -> tuple[float, ...]:
    """Where the case's sensor is, world m: ``[sensor] camera`` from X(0) (its ranges), else X(0)."""
    camera = getattr(case.sensor, "camera", None)
    return tuple(x0) if camera is None else tuple(float(x) + float(c) for x, c in zip(x0, camera))


def object_track(case: Preset, x0, k: int, extra: ExtraObject) -> ObjectTrack:
    """Object ``k`` ≥ 1 of ``case`` (``extra``: an ``[[objects]]`` entry, or one the app added) with X(0)
    = ``x0``: its motion, and its own sensor of the case's kind, placed where the case's sensor is."""
    sensor = object_sensor(case.sensor, k, case.dt, sensor_origin(case, x0))
    return ObjectTrack(extra.build(x0), sensor, extra.radius, extra.name)
