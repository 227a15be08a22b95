"""The typed-entry rules of app/ui/entry.py on a fake clock: what viser's client sends for a key in
a slider's box (the parsed number after every key, nothing for "", "-", "."; viser's server drops a
value equal to the one it holds) and for a drag (values on the grid, 50 ms apart)."""
from __future__ import annotations

import random

import pytest

from app.lessons import load_lessons
from app.ui import entry as E
from app.ui.entry import Entry, Taken


class Clock:
    def __init__(self) -> None:
        self.t = 100.0

    def __call__(self) -> float:
        return self.t


def make(lo, hi, step, value):
    clock = Clock()
    return Entry(lo, hi, step, value, E.box_decimals(lo, hi, step, value), clock=clock), clock


def sent(text: str) -> float | None:
    """The number viser's client sends for the box's text (JavaScript's Number), None for none."""
    try:
        return float(text)
    except ValueError:
        return None


def type_keys(entry: Entry, clock: Clock, keys: str, gaps) -> list[Taken]:
    """Type `keys` into the box after select-all, one key every gap (s); what was taken on the way."""
    taken, held_by_server = [], entry.shown
    for i, gap in zip(range(1, len(keys) + 1), gaps):
        clock.t += gap
        taken.append(entry.poll())
        v = sent(keys[:i])
        if v is None or v == held_by_server:        # nothing sent, or dropped by viser as unchanged
            continue
        held_by_server = v
        taken.append(entry.receive(v))
    return [t for t in taken if t is not None]


def human(n: int, seed: int = 0) -> list[float]:
    rng = random.Random(seed)
    return [rng.uniform(0.10, 0.25) for _ in range(n)]


V_MAX = (20.0, 1000.0, 10.0, 40.0)         # accuracy's v_max [V]: minimum above 0, integer step


def test_partial_entries_below_the_minimum_are_held_and_the_pause_takes_the_number():
    e, clock = make(*V_MAX)
    assert type_keys(e, clock, "400.4", human(5)) == []     # "4" < 20: not clamped, not taken
    assert e.shown == 400.4 and e.held == 400.4
    clock.t = e.deadline - 0.01
    assert e.poll() is None                                 # still within the pause
    clock.t = e.deadline
    t = e.poll()
    assert t == Taken(400.4, 400.4) and not t.clamped
    assert e.poll() is None and e.held is None


def test_forty_typed_is_forty():
    e, clock = make(*V_MAX)
    e.shown = 200.0
    assert type_keys(e, clock, "40", [0.2, 0.2]) == []
    clock.t += E.PAUSE_S
    assert e.poll() == Taken(40.0, 40.0)


def test_an_out_of_range_number_is_clamped_once_after_the_pause():
    e, clock = make(*V_MAX)
    assert type_keys(e, clock, "5", [0.3]) == []
    clock.t += E.PAUSE_S
    t = e.poll()
    assert t == Taken(20.0, 5.0) and t.clamped
    assert e.shown == 20.0                                  # the box will show the clamp
    clock.t += 5
    assert e.poll() is None                                 # one clamp, one note
    assert type_keys(e, clock, "3000", human(4, 1)) == []   # "3" … "300" … "3000": nothing before the pause
    clock.t += E.PAUSE_S
    assert e.poll() == Taken(1000.0, 3000.0)


def test_leaving_the_box_takes_the_held_number_now():
    e, clock = make(*V_MAX)
    assert type_keys(e, clock, "4", [0.2]) == []
    clock.t += 0.3
    t = e.receive(20.0)                                     # Mantine's blur puts the minimum in the box
    assert t == Taken(20.0, 4.0) and t.clamped
    clock.t += E.PAUSE_S
    assert e.poll() is None


def test_a_bound_one_key_away_is_typing_not_the_blur():
    e, clock = make(*V_MAX)
    assert type_keys(e, clock, "20", [0.2, 0.2]) == []      # "2" then "20": the student typed 20
    clock.t += E.PAUSE_S
    t = e.poll()
    assert t == Taken(20.0, 20.0) and not t.clamped         # no note names a 2 nobody meant


def test_a_drag_is_taken_at_once_and_the_newest_wins():
    e, clock = make(*V_MAX)
    drag = [120.0, 170.0, 230.0, 260.0, 250.0, 200.0, 20.0, 30.0, 1000.0]   # 200 after 20: one key away, still a drag
    for v in drag:
        clock.t += 0.05
        assert e.receive(v) == Taken(v, v), v
    assert e.held is None and e.deadline is None


def test_a_drag_that_starts_on_a_digit_is_taken_from_its_second_message():
    e, clock = make(2.0, 100.0, 0.5, 10.0)                  # K_p [V/rad]
    clock.t += 2
    assert e.receive(4.0) is None                           # a click at 4, or the first key of 45
    for v in (4.5, 5.0, 5.5, 7.0):
        clock.t += 0.05
        assert e.receive(v) == Taken(v, v)


def test_a_click_on_a_digit_waits_for_a_second_key_then_is_taken():
    e, clock = make(2.0, 100.0, 0.5, 10.0)
    assert e.receive(4.0) is None
    clock.t += E.PAUSE_S - 0.01
    assert e.poll() is None
    clock.t += 0.02
    assert e.poll() == Taken(4.0, 4.0)


def test_in_range_partials_of_kp_are_not_computed():
    """The stray points at K_p = 4 and 5: "45" and "50" typed at a human pace."""
    for keys, want in (("45", 45.0), ("50", 50.0), ("4.5", 4.5), ("12.25", 12.25)):
        e, clock = make(2.0, 100.0, 0.5, 10.0)
        assert type_keys(e, clock, keys, human(len(keys), 2)) == [], keys
        clock.t += E.PAUSE_S
        assert e.poll() == Taken(want, want)


def test_arrow_keys_are_taken_at_once_even_off_the_grid():
    e, clock = make(*V_MAX)
    for v in (50.0, 60.0, 50.0):
        clock.t += 0.3
        assert e.receive(v) == Taken(v, v)
    type_keys(e, clock, "400.4", human(5, 3))
    clock.t += E.PAUSE_S
    assert e.poll() == Taken(400.4, 400.4)
    clock.t += 0.3
    assert e.receive(410.4) == Taken(410.4, 410.4)          # ArrowUp in the box, or on the thumb


def test_backspace_and_a_new_digit_are_typing():
    e, clock = make(2.0, 100.0, 0.5, 45.0)
    clock.t += 1
    assert e.receive(4.0) is None                           # Backspace on "45"
    clock.t += 0.2
    assert e.receive(40.0) is None
    clock.t += E.PAUSE_S
    assert e.poll() == Taken(40.0, 40.0)


def test_a_held_zero_waits_for_its_silent_point_and_zeros():
    """"0", ".", "0", "0", "5": the server hears 0, then nothing for three keys, then 0.005."""
    e, clock = make(0.005, 0.1, 0.0001, 0.0093)            # effective-inertia's r
    assert e.receive(0.0) is None
    clock.t += E.PAUSE_S + 0.1                              # slower than a pause, quicker than a held 0's
    assert e.poll() is None
    assert e.receive(0.005) is None
    clock.t += E.PAUSE_S
    assert e.poll() == Taken(0.005, 0.005)
    e.receive(0.0)
    clock.t += E.PAUSE_S + E.ZERO_S
    assert e.poll() == Taken(0.005, 0.0)                    # a 0 left alone is clamped in the end


@pytest.mark.parametrize("keys, want", [("0.85", 0.85), ("0.005", 0.01), ("12", 12.0)])
def test_inductance_in_mH(keys, want):
    """actuated-joint's L box (shown in mH, 0.01 … 50): "0" first, below the minimum."""
    e, clock = make(0.01, 50.0, 0.01, 4.8)
    assert type_keys(e, clock, keys, human(len(keys), 4)) == []
    clock.t += E.PAUSE_S
    t = e.poll()
    assert t.value == pytest.approx(want) and t.typed == pytest.approx(float(keys))


def test_server_moves_are_taken_at_once_and_their_echo_is_not():
    e, clock = make(*V_MAX)
    assert e.moved(170.0) == Taken(170.0, 170.0)
    assert e.moved(170.0) is None                           # the callback of the server's own write
    type_keys(e, clock, "4", [0.2])
    assert e.held == 4.0
    assert e.moved(4.0) is None                             # a late echo does not end the typing
    assert e.moved(300.0) == Taken(300.0, 300.0) and e.held is None


def test_box_decimals_let_a_point_be_typed_beside_an_integer_step():
    assert E.decimals_of(40.0) == 0 and E.decimals_of(0.005) == 3 and E.decimals_of(1e-5) == 5
    assert E.box_decimals(*V_MAX) == E.EXTRA_DECIMALS
    assert E.box_decimals(2.0, 100.0, 0.5, 10.0) == 1 + E.EXTRA_DECIMALS
    e, _ = make(0.0, 3000.0, 1.0, 400.0)                    # pid-tuning's K_i
    assert e.text(400.4) == "400.4" and e.text(400.0) == "400"


def _typed_numbers(lo, hi, step, decimals):
    """Numbers a student types into a box: the bounds, inside, below, above, a finer decimal."""
    fine = round(lo + 0.37 * (hi - lo), max(0, decimals - 1))
    out = [lo, hi, fine, round(lo + 0.5 * (hi - lo) + 0.5 * step, decimals), 3 * hi + 1]
    if lo > 0:
        out.append(round(lo / 2, decimals))
    return out


def test_every_box_of_every_lesson_takes_what_was_typed_and_nothing_before():
    """Every slider of every lesson, numbers typed at a human pace after select-all: nothing is
    taken while typing, the pause takes the number typed (clamped once if outside the range).
    One case of the module's documented limits is left out: a first key one step from the value
    before is taken like an arrow key."""
    cases = 0
    for lesson in load_lessons().values():
        for sl in lesson.sliders:
            lo, hi, step, v0 = (round(x / sl.scale, 12) for x in (sl.min, sl.max, sl.step, sl.initial))
            decimals = E.box_decimals(lo, hi, step, v0)
            for x in _typed_numbers(lo, hi, step, decimals):
                e, clock = make(lo, hi, step, v0)
                keys = e.text(x)
                first = sent(keys[0])
                if first is not None and abs(first - v0) <= step * (1 + 1e-6):
                    continue
                clock.t += 5
                assert type_keys(e, clock, keys, human(len(keys), cases)) == [], (lesson.id, sl.name, keys)
                clock.t += E.PAUSE_S + E.ZERO_S
                t = e.poll()
                assert t is not None and t.typed == float(keys), (lesson.id, sl.name, keys)
                assert t.value == min(max(float(keys), lo), hi)
                assert t.clamped == (not lo <= float(keys) <= hi)
                assert e.poll() is None
                cases += 1
    assert cases > 200
