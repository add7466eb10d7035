"""The machine's load and the server's share of it (``web.machine_load``), and the frame pacing that reads
them (``frame_load.Load``): frames thin for what the server itself costs, never for other programs.

Known answers: the busy fraction and a worker's share of two ``/proc`` readings by hand; the period's
stretch that gives back the cores the server's own processes lack; stand-in machines (``machines.py``) whose
other programs keep every core busy thin nothing and show no notice, while the same lateness with the
server's own share as its cause thins; and, for a model machine (the physics a fixed core, the viser process
proportional to the frame rate), frames that settle where the server's share is at most MACHINE_HIGH and
not thinned below MACHINE_TARGET, whatever other programs add; frames a burst thinned come back.
"""

from __future__ import annotations

import pytest

from vbic_demo.web.live.machine_load import MachineLoad, Shares, process_ticks, read_ticks
from vbic_demo.web.live.scheduler import (
    FRAME_HZ,
    LOAD_WINDOW,
    MACHINE_HIGH,
    MACHINE_TARGET,
    MIN_FRAME_HZ,
    OWN_LATE_SHARE,
    PHYSICS_LAG_S,
    STARVED_FRAME_HZ,
    Load,
)

from machines import FedMachine


def stat_line(user, nice, system, idle, iowait, irq=0, softirq=0, steal=0) -> str:
    return f"cpu  {user} {nice} {system} {idle} {iowait} {irq} {softirq} {steal} 0 0\ncpu0 1 2 3 4 5 6 7 8 0 0\n"


def test_the_busy_fraction_is_one_minus_the_idle_share_of_the_ticks_between_two_readings(tmp_path):
    stat = tmp_path / "stat"
    stat.write_text(stat_line(100, 10, 50, 800, 40, 5, 5, 0))
    assert read_ticks(str(stat)) == (1010, 840)
    machine = MachineLoad(str(stat), pids=list)
    # +120 user, +30 system, +40 idle, +10 iowait, +10 steal: 210 ticks, 50 of them idle or waiting on I/O
    stat.write_text(stat_line(220, 10, 80, 840, 50, 5, 5, 10))
    assert machine() == Shares(pytest.approx(1.0 - 50 / 210), 0.0)
    assert machine() is None  # no tick since: nothing to tell


@pytest.mark.parametrize("text", ["", "intr 1 2 3\n", "cpu  1 2 x 4 5 6 7 8\n", "cpu 1 2\n"])
def test_an_unreadable_stat_tells_nothing(tmp_path, text):
    stat = tmp_path / "stat"
    stat.write_text(text)
    assert read_ticks(str(stat)) is None and MachineLoad(str(stat))() is None
    assert MachineLoad(str(tmp_path / "missing"))() is None


def windows(load: Load, process_busy: float, n: int = 1, late: float = 0.0, lag: float = 0.0) -> None:
    """``n`` load windows of a process ``process_busy`` of a core busy, each tick ``late`` periods late and its
    snapshots carrying worker lag ``lag`` (s)."""
    now = load.window_start
    for _ in range(n):
        now += LOAD_WINDOW
        if lag:
            load.physics_late(lag)
        load.add(process_busy * LOAD_WINDOW, now, late=late * load.period)


def test_the_server_s_share_takes_the_clock_ticks_of_its_registered_processes(tmp_path):
    """Both readings in clock ticks: +30 utime, +12 stime of a worker over +210 ticks of every core is
    42 / 210 = 0.2 of the machine; a process that vanished counts nothing, nor a name with ') ' in it."""
    stat, proc = tmp_path / "stat", tmp_path / "proc"
    (proc / "123").mkdir(parents=True)

    def worker(utime: int, stime: int) -> None:
        rest = " ".join(["S", "1", "1", "1", "0", "-1", "0", "0", "0", "0", "0", str(utime), str(stime), "0", "0"])
        (proc / "123" / "stat").write_text(f"123 (vbic) physics) {rest}\n")

    stat.write_text(stat_line(100, 10, 50, 800, 40))
    worker(7, 3)
    assert process_ticks(123, str(proc)) == 10 and process_ticks(999, str(proc)) is None
    machine = MachineLoad(str(stat), pids=lambda: [123, 999], proc=str(proc))
    stat.write_text(stat_line(220, 10, 80, 840, 50, 0, 0, 10))
    worker(37, 15)
    shares = machine()
    assert shares.machine == pytest.approx(1.0 - 50 / 210) and shares.workers == pytest.approx(42 / 210)


def test_a_server_whose_processes_fill_the_machine_stretches_the_period_by_the_share_to_give_back():
    """The process 0.6 of a core (0.3 of 2 cores), its workers 0.56 of the machine: its share 0.86, and
    (0.86 − TARGET) × 2 = 0.16 cores too many; thinning the frames by 0.6 / (0.6 − 0.16) = 1.364 gives
    them back. The panel says so, with the share."""
    machine = FedMachine(1.0, workers=0.56)
    load = Load(machine=machine, cores=2)
    windows(load, 0.6)
    factor = 0.6 / (0.6 - (0.86 - MACHINE_TARGET) * 2)
    assert load.own == pytest.approx(0.86) and load.frame_hz == pytest.approx(FRAME_HZ / factor)
    assert load.notice().startswith("server busy: it uses 86 % of the 2 cores")
    held = load.frame_hz
    machine.workers = 0.5 * (MACHINE_TARGET + MACHINE_HIGH) - 0.2  # between target and limit: the period holds
    windows(load, 0.4, 4)
    assert load.frame_hz == pytest.approx(held)
    machine.workers = MACHINE_TARGET - 0.3  # room again (other programs still fill the machine): up to FRAME_HZ
    windows(load, 0.3, 20)
    assert load.frame_hz == pytest.approx(FRAME_HZ) and load.notice() is None


def test_other_programs_keeping_every_core_busy_never_thin_the_frames_nor_show_a_notice():
    """A teacher's laptop: the browser keeps both cores busy (the machine 100 % busy), the server's process
    uses 5 % of a core and its workers 3 % of the machine, its ticks start 2 periods late and its workers run
    their quanta 2 PHYSICS_LAG_S late (they wait on the run queue behind the browser). None of that is the
    server's cost: the frames stay at FRAME_HZ, the status line says nothing about the server; frames a burst
    of its own had thinned come back."""
    load = Load(machine=FedMachine(1.0, workers=0.03), cores=2)
    windows(load, 0.05, 30, late=2.0, lag=2.0 * PHYSICS_LAG_S)
    assert load.own == pytest.approx(0.055) and load.machine == 1.0
    assert load.frame_hz == FRAME_HZ and load.notice() is None and not load.overloaded
    load.period = 1.0 / 15.0  # a burst (tabs connecting) thinned them
    windows(load, 0.05, 30, late=2.0, lag=0.9 * PHYSICS_LAG_S)
    assert load.frame_hz == pytest.approx(FRAME_HZ) and load.notice() is None


def test_late_ticks_and_workers_thin_the_frames_when_the_server_s_own_share_is_the_cause():
    """The same lateness with the server holding OWN_LATE_SHARE of the machine or more (its process 0.5 of a
    core, its workers half the machine: 0.75) is its own doing: the frames thin down to STARVED_FRAME_HZ,
    physics first, and the panel names the share; just below OWN_LATE_SHARE the same lateness thins nothing."""
    load = Load(machine=FedMachine(1.0, workers=0.5), cores=2)
    windows(load, 0.5, 20, late=2.0, lag=2.0 * PHYSICS_LAG_S)
    assert load.own == pytest.approx(0.75) and load.frame_hz == pytest.approx(STARVED_FRAME_HZ)
    assert load.overloaded and load.notice().startswith("server overloaded: it uses 75 % of the 2 cores")
    below = Load(machine=FedMachine(1.0, workers=OWN_LATE_SHARE - 0.25 - 0.01), cores=2)
    windows(below, 0.5, 20, late=2.0, lag=2.0 * PHYSICS_LAG_S)
    assert below.frame_hz == FRAME_HZ and below.notice() is None


def test_a_server_filling_the_machine_at_the_lowest_rate_is_overloaded():
    load = Load(machine=FedMachine(1.0, workers=0.8), cores=2)
    windows(load, 0.5, 12)  # the process itself keeps up (below HIGH_LOAD), the server's share does not
    assert load.frame_hz == pytest.approx(MIN_FRAME_HZ) and load.overloaded
    assert load.notice().startswith("server overloaded: it uses 100 % of the 2 cores")


def test_an_unknown_machine_leaves_the_pacing_to_the_process_s_cpu():
    load = Load(machine=FedMachine(None), cores=2)
    windows(load, 0.5, 10)
    assert load.frame_hz == pytest.approx(FRAME_HZ) and load.machine is None and load.own is None


@pytest.mark.parametrize("others", [0.0, 0.1, 0.9])
def test_frames_settle_where_the_server_s_share_is_between_target_and_high_whatever_else_runs(others):
    """60 tabs on 2 cores: the physics 1.0 core, the viser process 0.03 s of CPU per frame/s (60 tabs x 0.5 ms),
    other programs (the tabs' clients, a browser) ``others`` cores. At 30 frames/s the process is 0.9 busy (below
    HIGH_LOAD: it keeps up) and the server's share (1.0 + 0.9) / 2 = 95 %; the frames must fall until it is at
    most MACHINE_HIGH, but not below MACHINE_TARGET less one step up's share (1.1x the frames):
    f in [(2 TARGET − 1.0) / 0.033, (2 HIGH − 1.0) / 0.03] = [17.0, 23.3] frames/s, whatever ``others`` is."""
    c, physics, cores = 0.03, 1.0, 2
    machine = FedMachine(None, workers=physics / cores)
    load = Load(machine=machine, cores=cores)
    now = load.window_start
    for _ in range(60):
        machine.busy = min(1.0, (physics + others + c * load.frame_hz) / cores)
        now += LOAD_WINDOW
        load.add(c * load.frame_hz * LOAD_WINDOW, now)
    lowest, highest = (cores * MACHINE_TARGET - physics) / (1.1 * c), (cores * MACHINE_HIGH - physics) / c
    assert lowest - 1e-9 <= load.frame_hz <= highest


def test_frames_a_burst_thinned_come_back_while_the_server_s_share_stays_under_the_target():
    """The process 0.5 of a core (0.25 of 2 cores), the server's share MACHINE_TARGET − 0.04. One step back
    up raises the frame rate by 1.1 at most, adding 0.5 × 0.1 / 2 = 0.025 of the machine: still under the
    target, so the frames climb back to FRAME_HZ; at MACHINE_TARGET − 0.01 (+ 0.025 > the target) they hold."""
    load = Load(machine=FedMachine(1.0, workers=MACHINE_TARGET - 0.04 - 0.25), cores=2)
    load.period = 1.0 / 20.0
    windows(load, 0.5, 10)
    assert load.frame_hz == pytest.approx(FRAME_HZ)
    load = Load(machine=FedMachine(1.0, workers=MACHINE_TARGET - 0.01 - 0.25), cores=2)
    load.period = 1.0 / 20.0
    windows(load, 0.5, 10)
    assert load.frame_hz == pytest.approx(20.0)


def test_a_tick_that_waited_for_a_core_keeps_the_cadence_of_its_due_times():
    """The next tick is due a period after this one was due, not after it started: 10 ms of waiting for a
    core per wake-up (other programs on the cores) then costs no frames (a period after the start would give
    1 / (1/30 + 0.010) = 23 frames/s). More than a period late, or hurried, the cadence restarts at the start;
    a tick longer than the period is followed at once."""
    from vbic_demo.web.live.scheduler import Scheduler

    scheduler = Scheduler()
    period = scheduler.load.period
    scheduler._due = 1.0
    assert scheduler._next_due(1.010, 1.012) == pytest.approx(1.0 + period)
    assert scheduler._next_due(1.0 + 1.5 * period, 1.0 + 1.6 * period) == pytest.approx(1.0 + 2.5 * period)
    assert scheduler._next_due(1.001, 1.0 + 2.0 * period) == pytest.approx(1.0 + 2.0 * period)
    scheduler._due = float("-inf")  # hurried
    assert scheduler._next_due(2.0, 2.001) == pytest.approx(2.0 + period)
