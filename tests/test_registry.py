"""Adding a motion or a sensor is one class plus one registry entry: a dummy of each validates in a
preset (and through --set), reaches the simulation, and gets its GUI controls, with no other edit."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest
import viser

from vbic_demo.bench.sessions import free_port
from vbic_demo.exceptions import PresetError
from vbic_demo.run.factory import build_simulation
from vbic_demo.scenario import preset
from vbic_demo.scenario.keys import Checkbox, Slider, key
from vbic_demo.scenario.motions import MOTIONS
from vbic_demo.scenario.objects import ObjectState
from vbic_demo.scenario.sensor import SENSORS, PerfectSensor
from vbic_demo.web.panel import gui as gui_mod


@dataclass(frozen=True)
class CircleMotion:
    center: tuple[float, float]
    radius: float
    omega: float

    def state(self, t: float) -> ObjectState:
        c, s, r, w = math.cos(self.omega * t), math.sin(self.omega * t), self.radius, self.omega
        return ObjectState(
            (self.center[0] + r * c, self.center[1] + r * s), (-r * w * s, r * w * c), (-r * w * w * c, -r * w * w * s)
        )


@dataclass(frozen=True, kw_only=True)
class Circle:
    """X_o = X(0) + center + radius (cos ωt, sin ωt)."""

    center: np.ndarray = key("vector", (0.0, 0.0))
    radius: float = key("float", 0.1, lo=0.0, hi=2.0, lo_open=True, control=Slider("Radius (m)", 0.01, 0.5, 0.01))
    omega: float = key("float", 1.0, lo=0.0, hi=100.0, control=Slider("omega (rad/s)", 0.0, 10.0, 0.1))

    def build(self, x0_world):
        return CircleMotion((x0_world[0] + self.center[0], x0_world[1] + self.center[1]), self.radius, self.omega)


@dataclass(frozen=True, kw_only=True)
class Biased:
    """Sees the object shifted by ``bias`` (a miscalibrated camera); ``enabled`` false: perfect."""

    bias: np.ndarray = key("vector", (0.0, 0.0))
    enabled: bool = key("bool", True, control=Checkbox("Bias on"))

    def build(self, dt: float):
        return self

    def measure(self, true_state: ObjectState, t: float, x_ee, xdot_ee) -> ObjectState:
        if not self.enabled:
            return true_state
        x, y = true_state.position
        return true_state._replace(position=(x + float(self.bias[0]), y + float(self.bias[1])))

    def reset(self) -> None:
        pass


@pytest.fixture
def registered(monkeypatch):
    """Circle and Biased registered for one test: the registries' tables are copies, restored after it."""
    for registry in (MOTIONS, SENSORS):
        for table in ("entries", "examples", "placed"):
            monkeypatch.setattr(registry, table, dict(getattr(registry, table)))
    MOTIONS.register("circle", Circle)
    SENSORS.register("biased", Biased)


FIG5 = {  # Fig. 5's set-up at phi = 0
    "robot": "planar4",
    "duration": 3.0,
    "endpoint": {"M": [1.0, 1.0], "B": [20.0, 20.0], "K": [100.0, 100.0]},
    "virtual": {"r": 0.3, "M": [0.5, 0.5], "B": [10.0, 10.0], "K": [50.0, 50.0]},
}


def test_a_registered_motion_is_validated_and_simulated(registered):
    raw = dict(FIG5, object={"motion": "circle", "radius": 0.2, "omega": 2.0})
    case = preset.from_dict(raw, "circle.toml").base
    assert (case.obj.motion, case.obj.radius, case.obj.omega) == ("circle", 0.2, 2.0)
    sim = build_simulation(case)
    x0 = sim.x0_world
    samples = [sim.step() for _ in range(500)]
    t = samples[-1].t
    np.testing.assert_allclose(
        samples[-1].x_obj_world, (x0[0] + 0.2 * math.cos(2.0 * t), x0[1] + 0.2 * math.sin(2.0 * t)), atol=1e-12
    )
    overridden = preset.from_dict(raw, "circle.toml", overrides={"object.omega": 3.0}).base.obj  # --set
    assert (overridden.radius, overridden.omega) == (0.2, 3.0)
    with pytest.raises(PresetError, match=r"^circle\.toml: object\.omega: -1 out of range"):
        preset.from_dict(raw, "circle.toml", overrides={"object.omega": -1.0})
    for bad, where in (({"radius": -1.0}, "object.radius"), ({"radius": 0.2, "spin": 1}, "object.spin")):
        with pytest.raises(PresetError, match=rf"^circle\.toml: {where}: "):
            preset.from_dict(dict(FIG5, object={"motion": "circle", **bad}), "circle.toml")
    with pytest.raises(PresetError, match=r"object\.radius: not used by motion 'step'"):
        preset.from_dict(dict(FIG5, object={"motion": "step", "position": [0.1, 0.0], "radius": 0.2}), "s.toml")


def test_a_registered_sensor_is_what_the_controller_sees(registered):
    """The object sits d = 0.15 m ahead (Fig. 5, phi = 0); a sensor biased by +0.05 m along x makes the
    controller see d' = 0.2 m, so the static balance K_e dX = K_o (d' − dX − r) gives
    dX = K_o (d' − r) / (K_e + K_o) = 50 (0.2 − 0.3) / 150 = −33.3 mm instead of −50 mm."""
    obj = {"motion": "step", "position": [0.15, 0.0]}
    raw = dict(FIG5, object=obj, sensor={"model": "biased", "bias": [0.05, 0.0]})
    case = preset.from_dict(raw, "biased.toml").base
    assert case.sensor.model == "biased"
    sim = build_simulation(case)
    for _ in range(3000):
        sample = sim.step()
    assert sample.x_ee_world[0] - sim.x0_world[0] == pytest.approx(50.0 * (0.2 - 0.3) / 150.0, abs=2e-4)
    assert sample.x_obj_world[0] - sim.x0_world[0] == pytest.approx(0.15)  # the true object, as drawn
    with pytest.raises(PresetError, match=r"^b\.toml: sensor\.model: 'sonar' is not one of .*biased"):
        preset.from_dict(dict(FIG5, object=obj, sensor={"model": "sonar"}), "b.toml")
    no_table = preset.from_dict(dict(FIG5, object=obj), "p.toml").base.sensor  # no [sensor]: the camera's defaults
    assert isinstance(no_table.build(0.001), PerfectSensor)


def test_registered_entries_get_their_gui_controls(registered):
    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        h = gui_mod.build_gui(server.gui, ["fig5"], lambda event: None)
        assert "circle" in h.motion.dropdown.options and "biased" in h.sensor.dropdown.options
        radius, omega = h.motion.controls["circle"]["radius"], h.motion.controls["circle"]["omega"]
        assert (radius.label, radius.min, radius.max) == ("Radius (m)", 0.01, 0.5)
        case = preset.load("fig5").base
        h.motion.show_values(case.obj)
        h.motion.show_entry("circle")
        assert radius.visible and not h.motion.controls["oscillate"]["amplitude"].visible
        radius.value, omega.value = 0.25, 3.0
        built = h.motion.build("circle", case.obj)  # no preset example: the class's defaults + the controls
        assert (built.motion, built.radius, built.omega) == ("circle", 0.25, 3.0)
        h.sensor.controls["biased"]["enabled"].value = False
        assert h.sensor.build("biased", case.sensor).enabled is False
    finally:
        server.stop()


def test_a_motion_started_from_its_example_starts_where_the_object_is():
    """Oscillate or path chosen on a preset without them starts from Fig. 4's or Fig. 10's table,
    shifted so that X_o(0) is the object (no jump): an oscillation X_o = c + A sin(2π t/T + φ₀) u
    gets c = LED − A sin φ₀ u, its amplitude, period and direction kept; a preset's own motion is
    kept as it is, and a point of another dimension (a 3-D LED) leaves the example as it is."""
    from vbic_demo.web.panel.table_controls import starting

    fig9_object = preset.load("fig9").base.table("object")  # a step: neither of its own
    led, x0 = (0.0, 0.2), np.array([0.3, -0.1])
    example = preset.load("fig4").base.table("object")
    placed = starting(MOTIONS, "oscillate", fig9_object, at=led)
    u = np.asarray(example.direction) / np.linalg.norm(example.direction)
    shift = example.amplitude * math.sin(math.radians(example.phase_deg)) * u
    assert tuple(placed.center) == pytest.approx(tuple(np.asarray(led) - shift))
    kept = (placed.amplitude, placed.period, tuple(placed.direction))
    assert kept == (example.amplitude, example.period, tuple(example.direction))
    for name in ("oscillate", "path"):
        begins = starting(MOTIONS, name, fig9_object, at=led).build(x0).state(0.0).position
        assert tuple(begins) == pytest.approx(tuple(x0 + led)), name
    assert tuple(starting(MOTIONS, "oscillate", example, at=led).center) == tuple(example.center)
    assert tuple(starting(MOTIONS, "oscillate", fig9_object, at=(0.0, 0.2, 0.1)).center) == tuple(example.center)
