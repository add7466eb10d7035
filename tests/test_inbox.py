"""A tab's inputs between two ticks are coalesced: the newest of each control, switches at most one per
SWITCH_EVERY s (the newest waiting one wins), and the handling time a session takes bounded by its budget.
A fake clock: nothing here depends on the machine's speed."""

from __future__ import annotations

from vbic_demo.web.panel import events as ev
from vbic_demo.web.session.inbox import INPUT_BURST, INPUT_DEBT, INPUT_SHARE, SWITCH_EVERY, Inbox


class Clock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


class Client:
    def __init__(self, client_id: int) -> None:
        self.client_id = client_id


def distinct(n: int) -> list:
    """``n`` events of ``n`` keys (the cameras of n clients)."""
    return [ev.CameraMoved(Client(i)) for i in range(n)]


def drained(inbox: Inbox) -> list:
    seen: list = []
    inbox.drain(seen.append)
    return seen


def test_a_flood_of_one_control_is_one_event_and_the_newest_of_each_control_keeps_its_order():
    inbox = Inbox(Clock())
    for i in range(20_000):  # 20,000 K_o values: the handler reads the sliders back, once is enough
        inbox.put(ev.ValuesEdited("impedance"))
        inbox.put(ev.LedDragged((0.001 * i, 0.0)))
    inbox.put(ev.SpeedEdited())
    inbox.put(ev.ValuesEdited("contact"))  # (the Contact folder has a handler of its own)
    inbox.put(ev.ValuesEdited("ke"))  # another slider: its handler too reads every slider back
    assert len(inbox) == 4 and inbox.replaced == 2 * 20_000 - 1
    assert drained(inbox) == [
        ev.LedDragged((19.999, 0.0)),  # the last position dragged to
        ev.SpeedEdited(),
        ev.ValuesEdited("contact"),
        ev.ValuesEdited("ke"),  # (it moved behind the others: it is the newest now)
    ]
    assert inbox.empty()


def test_toggles_cancel_and_a_chosen_entry_is_kept_when_a_slider_moves_after_it():
    inbox = Inbox(Clock())
    inbox.put(ev.PlayPressed())
    inbox.put(ev.PlayPressed())  # pause and play again: nothing to do
    inbox.put(ev.MotionEdited("circle"))
    inbox.put(ev.MotionEdited(None))  # one of the circle's sliders
    inbox.put(ev.SensorEdited("camera"))
    inbox.put(ev.SensorEdited(None))
    assert drained(inbox) == [ev.MotionEdited("circle"), ev.SensorEdited("camera")]


def test_switches_wait_their_turn_and_the_newest_waiting_one_wins():
    clock = Clock()
    inbox = Inbox(clock)
    inbox.put(ev.PresetChosen("Fig. 4"))
    assert drained(inbox) == [ev.PresetChosen("Fig. 4")]
    clock.now += 0.5 * SWITCH_EVERY
    inbox.put(ev.PresetChosen("Fig. 5"))
    inbox.put(ev.ValuesEdited("impedance"))  # (for the new preset's panel: it waits behind the switch)
    assert drained(inbox) == [] and len(inbox) == 2
    inbox.put(ev.PresetChosen("Fig. 6"))  # replaces Fig. 5 (and goes behind the slider)
    clock.now += 0.5 * SWITCH_EVERY
    assert drained(inbox) == [ev.ValuesEdited("impedance"), ev.PresetChosen("Fig. 6")]
    inbox.put(ev.ResetPressed())  # a Reset is a switch too
    assert drained(inbox) == []
    clock.now += SWITCH_EVERY
    assert drained(inbox) == [ev.ResetPressed()]


def test_a_session_s_handling_takes_at_most_its_budget_then_its_share_of_the_time():
    clock = Clock()
    inbox = Inbox(clock)
    cost = 0.2  # s each handler takes (the clock runs while it does)

    def handle(event) -> None:
        clock.now += cost

    for event in distinct(10):
        inbox.put(event)
    first = inbox.drain(handle)
    assert (first - 1) * cost < INPUT_BURST <= first * cost  # it stops once the burst is spent
    assert inbox.drain(handle) == 0  # nothing left of the budget, no time since
    debt = min(first * cost - INPUT_BURST, INPUT_DEBT)
    clock.now += debt / INPUT_SHARE * 0.99
    assert inbox.drain(handle) == 0  # the overdraw is paid back first ...
    clock.now += debt / INPUT_SHARE * 0.02
    assert inbox.drain(handle) == 1  # ... then the next one goes


def test_one_slow_input_delays_the_next_by_a_bounded_debt_and_a_switch_by_nothing():
    clock = Clock()
    inbox = Inbox(clock)
    inbox.put(ev.PresetChosen("Panda"))
    inbox.put(ev.ValuesEdited("impedance"))
    slow = lambda e: setattr(clock, "now", clock.now + 4.7)  # noqa: E731 (the first Panda on a busy machine)
    assert inbox.drain(slow) == 2  # the switch took nothing of the budget: the slider went right after it
    inbox.put(ev.ValuesEdited("impedance"))
    clock.now += 0.99 * INPUT_DEBT / INPUT_SHARE  # the slider's 4.7 s overdrew the budget: at most INPUT_DEBT
    assert inbox.drain(lambda e: None) == 0
    clock.now += 0.02 * INPUT_DEBT / INPUT_SHARE  # (0.4 s after it, not 4.7 / INPUT_SHARE = 19 s)
    assert inbox.drain(lambda e: None) == 1


def test_a_sustained_flood_takes_at_most_the_burst_and_its_share_of_the_time():
    clock = Clock()
    inbox = Inbox(clock)
    cost, period, seconds = 0.002, 1 / 60, 10.0  # 2 ms handlers, a tick every 1/60 s, for 10 s
    spent = 0.0

    def handle(event) -> None:
        nonlocal spent
        clock.now += cost
        spent += cost

    start, events = clock.now, distinct(20)
    while clock.now - start < seconds:
        for event in events:  # 20 keys, every tick
            inbox.put(event)
        inbox.drain(handle)
        clock.now += period
    assert spent <= INPUT_BURST + INPUT_SHARE * seconds + cost
    assert spent >= INPUT_SHARE * (seconds - spent) * 0.9  # (and it does get its share)
