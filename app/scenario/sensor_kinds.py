"""``[sensor] kind``: profiles of real position sensors (the paper's conclusion: "instead of a visual
sensor like a camera system, 3D position sensors such as a magnetic sensor and ultrasonic sensor
can be used"). A profile fills the ``[sensor]`` keys the preset leaves out; every key it sets
may be given in the preset (or ``--set``) instead. The values and their sources are in
docs/paper-readings.md (*Other position sensors*).

    camera:     a video-rate camera, 30 Hz, one frame (33 ms) late, ±3 mm (the paper's PSD, Sec. V);
                needs a line of sight (``[sensor] camera`` places it)
    magnetic:   an AC magnetic tracker, 240 Hz, 3.5 ms late, ±1.3 mm (0.76 mm RMS); no line of sight
    ultrasonic: time-of-flight ranging, 16 Hz (a 60 ms cycle), ±3 mm + 2 mm per m of range, the
                flight time range / 343 m/s as further latency; needs a line of sight

Absent, ``kind`` leaves the keys as they are (today's model: a perfect sensor by default).
"""

from __future__ import annotations

from .schema import Table

__all__ = ["KINDS", "PROFILES", "SOUND_SPEED", "apply_profile", "needs_line_of_sight"]

SOUND_SPEED = 343.0  # m/s, in air at 20 °C
PROFILES: dict[str, dict] = {
    "camera": {"rate": 30.0, "latency": 1.0 / 30.0, "noise": 0.003},
    "magnetic": {"rate": 240.0, "latency": 0.0035, "noise": 0.0013},
    "ultrasonic": {"rate": 16.0, "latency": 0.0, "noise": 0.003, "noise_per_m": 0.002, "time_of_flight": True},
}
KINDS = tuple(PROFILES)


def apply_profile(top: Table) -> None:
    """Fill ``[sensor]``'s absent keys from its ``kind``'s profile (the table is replaced by a copy);
    an unknown kind is one line naming ``sensor.kind``."""
    raw = top.data.get("sensor")
    if not isinstance(raw, dict) or "kind" not in raw:
        return
    kind = raw["kind"]
    if kind not in PROFILES:
        top.fail("sensor.kind", f"{kind!r} is not one of {', '.join(KINDS)}")
    top.data = {**top.data, "sensor": {**PROFILES[kind], **raw}}  # (the raw file, shared by sweeps, untouched)


def needs_line_of_sight(spec) -> bool:
    """A magnetic tracker sees through objects and arm alike; a camera and an ultrasonic sensor do not."""
    return getattr(spec, "kind", None) != "magnetic"
