"""``record`` read back: the recording names the arm's URDF links and turns them by the simulated joint
angles at the frame times, plays in simulated time, turns the sphere orange while the LED is inside, grows
its plot in step, and stays within its size budget; ``vbic-demo record``'s bad input is one line, status 2."""

import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from test_cli import vbic

from vbic_demo.record import Recording, record
from vbic_demo.record.plot_layout import nice_range, nice_step
from vbic_demo.record.plot_nodes import PIECE_FRAMES
from vbic_demo.run import runner
from vbic_demo.scenario import preset
from vbic_demo.scenario.resources import robot

import recordings

FPS = 30.0
MB = 1_000_000


@pytest.fixture(scope="module")
def fig4():
    """Fig. 4's K_o = 100 N/m case, 10 s (the LED enters the sphere five times), and the same run alone."""
    rec = record("fig4", "K_o = 100 N/m", seconds=10.0, fps=FPS)
    run = runner.run_case(preset.load("fig4").cases[2], 10.0)
    return rec, recordings.read(rec.viser_bytes()), run


def _frame_period(dt: float) -> float:
    return round(1.0 / (FPS * dt)) * dt  # frames on control steps: 33 ms at dt = 1 ms


def test_the_arm_nodes_turn_by_the_simulated_joint_angles(fig4):
    rec, data, run = fig4
    links = [j.find("child").get("link") for j in ET.parse(robot("planar4").urdf).getroot().iter("joint")]
    turns = recordings.by_node(data, "SetOrientationMessage")
    for k, link in enumerate(links[:4]):  # joint k + 1 turns link k + 1 about z by q_{k+1} relative to its parent
        (node,) = [name for name in turns if name.endswith(f"/{link}")]
        times = np.array([t for t, _ in turns[node]])
        angle = np.array([2.0 * math.atan2(m["wxyz"][3], m["wxyz"][0]) for _, m in turns[node]])
        assert np.ptp(angle) > 0.01, f"{link} does not move"
        q = np.interp(times, run.column("t"), run.column(f"q{k + 1}"))
        np.testing.assert_allclose(np.unwrap(angle), q, atol=1e-5)
        # one message per frame while it turns, on the frame times (simulated time)
        steps = times / _frame_period(0.001)
        np.testing.assert_allclose(steps, np.round(steps), atol=1e-6)


def test_it_plays_in_simulated_time(fig4):
    rec, data, run = fig4
    period = _frame_period(0.001)
    assert data["durationSeconds"] == pytest.approx(rec.frames * period)  # the last frame shows for Δ too
    assert abs(data["durationSeconds"] - 10.0) <= period
    assert rec.frames == math.floor(10.0 / period + 1e-9) + 1


def test_the_led_moves_as_the_object_and_the_sphere_is_orange_while_inside(fig4):
    rec, data, run = fig4
    t = run.column("t")
    led = dict((s, m["position"]) for s, m in recordings.by_node(data, "SetPositionMessage")["/led"])  # (last at s)
    times = np.array(sorted(led))
    xy = np.array([led[s][:2] for s in times])
    np.testing.assert_allclose(xy[:, 0], np.interp(times, t, run.column("xo")), atol=1e-9)
    np.testing.assert_allclose(xy[:, 1], np.interp(times, t, run.column("yo")), atol=1e-9)
    shown = recordings.by_node(data, "SetSceneNodeVisibilityMessage")
    (orange,) = [name for name in shown if name.endswith("/sphere_in")]
    switches = [(s, m["visible"]) for s, m in shown[orange] if s > 0.0]
    assert len(switches) >= 8  # in and out, five times in 10 s
    frame_inside = np.interp(np.arange(rec.frames) * _frame_period(0.001), t, run.column("inside")) > 0.5
    for s, visible in switches:
        assert visible == frame_inside[round(s / _frame_period(0.001))]  # frame f is drawn at f·Δ


def test_the_plot_grows_in_step_with_the_motion(fig4):
    rec, data, run = fig4
    period = _frame_period(0.001)
    shown = recordings.by_node(data, "SetSceneNodeVisibilityMessage")
    pieces = sorted((name for name in shown if "/plot/curve0/piece" in name), key=lambda n: int(n.rsplit("piece")[1]))
    assert len(pieces) == (rec.frames - 1) // PIECE_FRAMES
    for p, name in enumerate(pieces):
        first_shown = min(s for s, m in shown[name] if m["visible"])
        # piece p holds frames p·15 … (p + 1)·15: it shows with frame (p + 1)·15 (drawn at its time), not before
        assert first_shown == pytest.approx((p + 1) * PIECE_FRAMES * period)


def test_a_ten_second_planar_recording_is_within_budget(fig4):
    rec, _, _ = fig4
    assert len(rec.viser_bytes()) <= 4 * MB
    assert len(rec.html().encode()) <= 4 * MB


def test_the_page_is_self_contained(fig4):
    rec, _, _ = fig4
    page = rec.html()
    assert recordings.embedded(page) == rec.viser_bytes()
    assert "https://" not in page and 'src="http' not in page
    assert rec._repr_html_().startswith("<iframe srcdoc=")


def test_nice_ticks():
    for span in (0.013, 0.9, 7.0, 55.0, 1234.0):
        step = nice_step(span)
        mantissa = step / 10 ** math.floor(math.log10(step))
        assert round(mantissa, 9) in (1.0, 2.0, 5.0) and span / step <= 6 < span / (step / 2.0) * 1.0001 + 6
    lo, hi, step = nice_range(np.array([-73.2, 18.4]))
    assert lo <= -73.2 and hi >= 18.4 and (hi - lo) / step <= 6


def test_bad_case_seconds_fps_and_preset_are_typed_errors():
    from vbic_demo.exceptions import CaseError, ParameterError, PresetError

    with pytest.raises(CaseError, match="case"):
        record("fig4", 3)
    with pytest.raises(ParameterError, match="seconds"):
        record("fig4", seconds=float("nan"))
    with pytest.raises(ParameterError, match="fps"):
        record("fig4", fps=0)
    with pytest.raises(PresetError, match="virtual.r"):
        record("fig4", set={"virtual.r": -1.0})


@pytest.mark.parametrize(
    "args, names",
    [
        (["fig4", "--out", "x.txt"], "--out"),
        (["nope", "--out", "x.html"], "nope"),
        (["fig4", "--case", "7", "--out", "x.html"], "--case"),
        (["fig4", "--case", "K_o = 7", "--out", "x.html"], "--case"),
        (["fig4", "--fps", "0", "--out", "x.html"], "--fps"),
        (["fig4", "--seconds", "inf", "--out", "x.html"], "--seconds"),
        (["fig4", "--set", "virtual.K=oops", "--out", "x.html"], "virtual.K"),
        (["fig4", "--out", "no/such/folder/x.html"], "--out"),
        (["fig4"], "--out"),
        (["fig4", "--seconds", "0", "--out", "x.html"], "--seconds"),
        (["fig4", "--seconds", "601", "--out", "x.html"], "--seconds"),
        (["fig4", "--fps", "121", "--out", "x.viser"], "--fps"),
        (["fig4", "--set", "virtual.nope=1", "--out", "x.html"], "virtual.nope"),
        (["fig4", "--bogus", "--out", "x.html"], "--bogus"),
        # B_e + B_o = 20 − 100 < 0 inside the sphere (eq. 14): the run diverges, the line says why
        (["fig4", "--set", "virtual.B=[-100,-100]", "--seconds", "2", "--out", "x.html"], "B_e + B_o"),
    ],
)
def test_cli_bad_input_is_one_line_and_status_2(tmp_path, args, names):
    done = vbic(tmp_path, "record", *args)
    assert done.returncode == 2
    assert len(done.stderr.strip().splitlines()) == 1 and names in done.stderr
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_cli_writes_the_page_or_the_bare_recording(tmp_path):
    done = vbic(tmp_path, "record", "fig9", "--seconds", "1", "--fps", "10", "--out", "fig9.viser")
    assert done.returncode == 0, done.stderr
    data = recordings.read((tmp_path / "fig9.viser").read_bytes())
    assert abs(data["durationSeconds"] - 1.0) <= 38 * 0.0026  # 10 frames/s at dt = 2.6 ms: 38 steps apart
    done = vbic(tmp_path, "record", "fig9", "--case", "1", "--seconds", "1", "--out", "fig9.html")
    assert done.returncode == 0, done.stderr
    assert recordings.read(recordings.embedded((tmp_path / "fig9.html").read_text()))["durationSeconds"] > 0.9
    assert isinstance(record("fig9", 0, seconds=0.1), Recording)
