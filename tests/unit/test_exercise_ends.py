"""No exercise passes by dragging one slider to an end of its range (or a choice to an option),
nor at the lesson's initial values: a check passes only by the understanding it asks for. Each
exercise is probed at the initial values with its given values applied, then with every slider
it does not give at its min and at its max, one at a time, and every choice at each option."""
from __future__ import annotations

import pytest

from exercise_probe import LESSONS, passes_at_ends, probes

@pytest.mark.parametrize("lesson_id", list(LESSONS))
def test_no_exercise_passes_at_a_slider_end(lesson_id):
    found = passes_at_ends(lesson_id)
    print(f"\n{lesson_id}: {len(found)} passes at an end or at the initial values", *found, sep="\n  ")
    assert not found, "\n".join(found)


def test_the_probes_cover_every_slider_end():
    """The probe list itself: 1 + 2 per slider not given + the other options of each choice."""
    le = LESSONS["geared-joint"]
    assert len(probes("geared-joint", 0)) == 1 + 2 * (len(le.sliders) - len(le.exercises[0].given))
    names = [w for w, _ in probes("computed-torque", 1)]      # gives controller, gravity_only, T_move
    assert {"lut = 0 (min)", "lut = 400 (max)", "payload = 10 (max)"} <= set(names)
    assert not any(n.startswith(("controller", "T_move", "gravity_only")) for n in names)
    names = [w for w, _ in probes("pid", 0)]                  # a choice not given: each other option
    assert {"antiwindup = clamp", "antiwindup = backcalc"} <= set(names)
