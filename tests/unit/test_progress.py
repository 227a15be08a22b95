"""What a browser gives back as a lesson's progress (app.ui.progress): the lesson's own values,
exercises and answers are kept, clamped to their ranges; anything else — other names, wrong types,
NaN, huge or broken JSON — is dropped without an error."""
from __future__ import annotations

import json

from app.lessons import load_lessons
from app.ui import progress as P

LESSONS = load_lessons()
PID = LESSONS["pid"]                 # sliders, choices, an exercise with an answer box (the 5th)


def test_round_trip():
    p = P.Progress({"Kp": 18.23, "antiwindup": "clamp"}, {0, 2}, {4: 0.0256})
    q = P.decode(PID, P.encode(p))
    assert (q.values, q.done, q.answers) == (p.values, p.done, p.answers)
    assert P.key("pid") == "armlab.progress.pid"


def test_values_are_clamped_and_foreign_names_dropped():
    text = json.dumps({"values": {"Kp": 1e9, "Kd": -3, "step": 2.5, "antiwindup": "backcalc",
                                  "evil": 1, "__class__": 2, "prefilter": "sideways", "Ki": "12"},
                       "done": [0, 4, 99, -1, True, "1"], "answers": {"4": 0.1, "0": 3.0, "x": 1, "4 ": 2}})
    q = P.decode(PID, text)
    kp, kd = PID.slider("Kp"), PID.slider("Kd")
    assert q.values == {"Kp": kp.max, "Kd": kd.min, "step": 2.5, "antiwindup": "backcalc"}
    assert q.done == {0, 4}
    assert q.answers == {4: 0.1}             # exercise 1 has no answer box


def test_malformed_input_gives_an_empty_progress():
    for text in (None, 3, "", "{", "[1, 2]", "null", json.dumps({"values": [1]}),
                 '{"values": {"Kp": NaN}}', '{"values": {"Kp": Infinity}}', "x" * (P.MAX_CHARS + 1)):
        q = P.decode(PID, text)
        assert (q.values, q.done, q.answers) == ({}, set(), {}), text
