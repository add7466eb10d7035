"""The one place a ``Simulation`` is built from a preset case (headless runs, the live session, Reproduce)."""

from __future__ import annotations

from ..physics.robot import Robot
from ..scenario.preset import Preset
from .simulation import Simulation


def build_simulation(case: Preset, robot: Robot | None = None) -> Simulation:
    """The case's arm (``robot`` reused when it is that arm), control parameters, object motion
    (``case.obj`` placed at X(0)), sensor (``case.sensor``) and contact, at the case's dt and θ(0)."""
    if robot is None or robot.name != case.robot:
        robot = Robot(case.robot)
    motion = case.obj.build(robot.tip_position(case.q0))
    sensor = case.sensor.build(case.dt)
    return Simulation(robot, case.params, motion, dt=case.dt, q0=case.q0, sensor=sensor, contact=case.table("contact"))
