"""The whole machine's load (``web.machine_load``) and the frame pacing that reads it (``scheduler.Load``).

Known answers: the busy fraction of two ``/proc/stat`` readings by hand; the period's stretch that gives
back the cores a full machine lacks; and, for a model machine (the physics a fixed core, the viser process
proportional to the frame rate), frames that settle where the machine is at most MACHINE_HIGH busy and
not thinned below MACHINE_TARGET; frames a burst thinned come back on a machine just under the target.
"""

from __future__ import annotations

import pytest

from vbic_demo.web.live.machine_load import MachineLoad, read_ticks
from vbic_demo.web.live.scheduler import (
    FRAME_HZ,
    LOAD_WINDOW,
    MACHINE_HIGH,
    MACHINE_TARGET,
    MIN_FRAME_HZ,
    Load,
)

from machines import FedMachine


def stat_line(user, nice, system, idle, iowait, irq=0, softirq=0, steal=0) -> str:
    return f"cpu  {user} {nice} {system} {idle} {iowait} {irq} {softirq} {steal} 0 0\ncpu0 1 2 3 4 5 6 7 8 0 0\n"


def test_the_busy_fraction_is_one_minus_the_idle_share_of_the_ticks_between_two_readings(tmp_path):
    stat = tmp_path / "stat"
    stat.write_text(stat_line(100, 10, 50, 800, 40, 5, 5, 0))
    assert read_ticks(str(stat)) == (1010, 840)
    machine = MachineLoad(str(stat))
    # +120 user, +30 system, +40 idle, +10 iowait, +10 steal: 210 ticks, 50 of them idle or waiting on I/O
    stat.write_text(stat_line(220, 10, 80, 840, 50, 5, 5, 10))
    assert machine() == pytest.approx(1.0 - 50 / 210)
    assert machine() is None  # no tick since: nothing to tell


@pytest.mark.parametrize("text", ["", "intr 1 2 3\n", "cpu  1 2 x 4 5 6 7 8\n", "cpu 1 2\n"])
def test_an_unreadable_stat_tells_nothing(tmp_path, text):
    stat = tmp_path / "stat"
    stat.write_text(text)
    assert read_ticks(str(stat)) is None and MachineLoad(str(stat))() is None
    assert MachineLoad(str(tmp_path / "missing"))() is None


def windows(load: Load, process_busy: float, n: int = 1) -> None:
    now = load.window_start
    for _ in range(n):
        now += LOAD_WINDOW
        load.add(process_busy * LOAD_WINDOW, now)


def test_a_full_machine_stretches_the_period_by_the_share_of_cores_to_give_back():
    """The process 0.6 of a core, the machine 0.86 busy on 2 cores: (0.86 − TARGET) × 2 = 0.16 cores too many;
    thinning the frames by 0.6 / (0.6 − 0.16) = 1.364 gives them back."""
    machine = FedMachine(0.86)
    load = Load(machine=machine, cores=2)
    windows(load, 0.6)
    factor = 0.6 / (0.6 - (0.86 - MACHINE_TARGET) * 2)
    assert load.frame_hz == pytest.approx(FRAME_HZ / factor)
    assert load.notice().startswith("server busy")
    held = load.frame_hz
    machine.busy = 0.5 * (MACHINE_TARGET + MACHINE_HIGH)  # between target and limit: the period holds
    windows(load, 0.4, 4)
    assert load.frame_hz == pytest.approx(held)
    machine.busy = MACHINE_TARGET - 0.1  # room again: back up to FRAME_HZ
    windows(load, 0.3, 20)
    assert load.frame_hz == pytest.approx(FRAME_HZ) and load.notice() is None


def test_frames_a_burst_thinned_come_back_on_a_machine_just_under_the_target():
    """The process 0.5 of a core, the machine MACHINE_TARGET − 0.04 busy on 2 cores. One step back up raises the
    frame rate by 1.1 at most, adding 0.5 × 0.1 / 2 = 0.025 of the machine: still under the target, so the frames
    climb back to FRAME_HZ (they had stayed at 20/s in one 30-tab bench: a fixed lower bound of 0.72 held them)."""
    load = Load(machine=FedMachine(MACHINE_TARGET - 0.04), cores=2)
    load.period = 1.0 / 20.0
    windows(load, 0.5, 10)
    assert load.frame_hz == pytest.approx(FRAME_HZ)
    load = Load(machine=FedMachine(MACHINE_TARGET - 0.01), cores=2)  # 0.77 + 0.025 > the target: held
    load.period = 1.0 / 20.0
    windows(load, 0.5, 10)
    assert load.frame_hz == pytest.approx(20.0)


def test_a_machine_full_at_the_lowest_rate_is_overloaded():
    load = Load(machine=FedMachine(0.99), cores=2)
    windows(load, 0.5, 12)  # the process itself keeps up (below HIGH_LOAD), the machine does not
    assert load.frame_hz == pytest.approx(MIN_FRAME_HZ) and load.overloaded
    assert load.notice().startswith("server overloaded")


def test_an_unknown_machine_leaves_the_pacing_to_the_process_s_cpu():
    load = Load(machine=FedMachine(None), cores=2)
    windows(load, 0.5, 10)
    assert load.frame_hz == pytest.approx(FRAME_HZ) and load.machine is None


def test_frames_settle_where_the_model_machine_is_between_low_and_high():
    """60 tabs on 2 cores: the physics 1.0 core, the tabs' clients 0.1, the viser process 0.03 s of CPU per
    frame/s (60 tabs × 0.5 ms). At 30 frames/s the process is 0.9 busy (below HIGH_LOAD: it keeps up) and the
    machine (1.0 + 0.1 + 0.9) / 2 = 100 %; the frames must fall until it is at most MACHINE_HIGH busy, but not
    below MACHINE_TARGET less one step up's share (1.1x the frames: 0.1 × 0.03 f / 2):
    f in [(2 TARGET − 1.1) / 0.033, (2 HIGH − 1.1) / 0.03] = [13.9, 20] frames/s, not at the floor."""
    c, fixed, cores = 0.03, 1.1, 2
    machine = FedMachine(None)
    load = Load(machine=machine, cores=cores)
    now = load.window_start
    for _ in range(60):
        machine.busy = (fixed + c * load.frame_hz) / cores
        now += LOAD_WINDOW
        load.add(c * load.frame_hz * LOAD_WINDOW, now)
    assert (cores * MACHINE_TARGET - fixed) / (1.1 * c) - 1e-9 <= load.frame_hz <= (cores * MACHINE_HIGH - fixed) / c
