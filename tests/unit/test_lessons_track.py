"""The chapter I.3 lessons (feedforward, computed torque) on joint-track: their requests, their
exercises passed by the understanding they ask for (values computed from the course's formulas)
and failed otherwise, and the parts of ξ₂ and the table's error against independent computations."""
from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from app.experiments.registry import get
from app.experiments.joint_track.parts import PART_NAMES, table_errors, xi2_parts
from app.lessons import load_lessons
from app.page.exercises import evaluate

LESSONS = load_lessons()
TRACK = get("joint-track")


def run(lesson_id: str, **changes):
    """(analysis, simulation, exercise states) of a lesson at its initial values with changes."""
    lesson = LESSONS[lesson_id]
    values = {**lesson.initial_values(), **changes}
    exp = TRACK.from_lesson(lesson, values)
    a = TRACK.analyse(exp)
    s = TRACK.simulation(a)
    return a, s, evaluate(lesson, a, s, TRACK.values_of(a))


def test_requests_of_the_lessons():
    ff = TRACK.from_lesson(LESSONS["feedforward"], LESSONS["feedforward"].initial_values())
    assert (ff.controller, ff.motion, ff.q_from, ff.q_to, ff.coulomb) == \
        ("feedforward", "quintic", "qz", (1.5, 0, 0, 0, 0, 0), 0.0)
    ct = TRACK.from_lesson(LESSONS["computed-torque"], LESSONS["computed-torque"].initial_values())
    assert (ct.controller, ct.q_from, ct.q_to, ct.lut, ct.coulomb, ct.payload) == \
        ("computed-torque", "qz", "qs", 0, 1.0, 0.0)


def _lag_T(a, k: int = 0, lag: float = 0.1, dq: float = 1.5) -> float:
    """The course's lag of the tacho loop, e = q̇*(K_d + R B_eff/K_m)/K_p at the quintic's top
    speed 15 Δq / (8 T): the T that makes it `lag`."""
    act = a.exp.robot.actuators[k]
    tau = (a.exp.Kd[k] + act.R * act.B_eff / act.Km) / a.exp.Kp[k]
    return tau * 15 * dq / (8 * lag)


def test_feedforward_exercise_1_the_lag_formula_finds_T_move():
    a, _, _ = run("feedforward", controller="pd")
    T = round(_lag_T(a) / 0.05) * 0.05                  # the slider's step
    assert 1.5 < T < 2.5
    _, s, st = run("feedforward", controller="pd", T_move=T)
    assert st[0].passed, st[0].value
    assert s.metrics["max_error"][0] == pytest.approx(0.1, rel=0.05)
    for wrong in (0.8, 4.0, round(T / 2 / 0.05) * 0.05):
        assert not run("feedforward", controller="pd", T_move=wrong)[2][0].passed
    assert not run("feedforward", controller="feedforward", T_move=T)[2][0].passed  # asks for pd


def test_feedforward_exercise_2_needs_the_pose_inertia():
    a, _, st = run("feedforward", T_move=2.0)
    assert not st[1].passed
    ratio = a.j_eff_start[0] / a.j_eff_mean[0]          # J_m + r² d_11(q) at qz over the mean
    assert ratio == pytest.approx(a.exp.robot.j_eff(0, a.exp.robot.poses["qz"]) / a.j_eff_mean[0])
    _, s, st = run("feedforward", T_move=2.0, ff_j_scale=round(ratio, 2))
    assert st[1].passed, st[1].value
    for scale in (0.5, 1.0, 2.0, round(ratio, 2) + 0.1, round(ratio, 2) - 0.1):
        assert not run("feedforward", T_move=2.0, ff_j_scale=scale)[2][1].passed


def test_feedforward_cuts_the_lag_by_orders_of_magnitude():
    e_pd = run("feedforward", controller="pd")[1].metrics["max_error"][0]
    e_ff = run("feedforward")[1].metrics["max_error"][0]
    assert e_pd / e_ff > 100


def test_computed_torque_exercise_1_gravity_alone_leaves_a_one_over_T_squared_push():
    """The premise (PD, with or without ξ₁, pushes the still shoulder ~2 mrad; full ξ₂ removes it),
    the 1/T² law of what gravity-only ξ₂ leaves, and the check at the T it predicts."""
    for c in ("pd", "feedforward"):
        e = run("computed-torque", coulomb=0, controller=c)[1].metrics["max_error"][1]
        assert e == pytest.approx(2e-3, rel=0.25), (c, e)
    e1 = run("computed-torque", coulomb=0, gravity_only=1)[1].metrics["max_error"][1]
    for T in (1.5, 2.0):                                # the push scales like 1/T² (within 10 %)
        e = run("computed-torque", coulomb=0, gravity_only=1, T_move=T)[1].metrics["max_error"][1]
        assert e * T**2 == pytest.approx(e1, rel=0.1), T
    T = round(np.sqrt(e1 / 9e-5) / 0.05) * 0.05        # the prediction, on the slider's grid
    assert 1.5 <= T <= 1.6
    assert run("computed-torque", coulomb=0, gravity_only=1, T_move=T)[2][0].passed
    for wrong in (1.0, 1.25, 2.0, 3.0, 0.5, round(T * T / 0.05) * 0.05):   # T² instead of T, the ends
        assert not run("computed-torque", coulomb=0, gravity_only=1, T_move=wrong)[2][0].passed, wrong
    st = run("computed-torque", coulomb=0, T_move=T)[2][0]   # full ξ₂: the error vanishes, the given is unmet
    assert not st.passed and st.missing == ("gravity_only",) and st.value < 0.1 * 9e-5


def test_computed_torque_exercise_2_table_size_from_the_h_squared_law():
    e10 = table_errors(TRACK.analyse(TRACK.from_lesson(LESSONS["computed-torque"],
                                                       LESSONS["computed-torque"].initial_values())).exp, (10,)).worst[0]
    assert e10 == pytest.approx(0.58, rel=0.03)        # the number the question quotes
    N = 1 + 9 * 5                                      # spacing h ∝ 1/(N − 1), 5× finer: 25× smaller
    for n in (N, N + 4):
        st = run("computed-torque", lut=n)[2][1]
        assert st.passed, (n, st.value)
    for n in (0, 10, 20, 100, 400):
        assert not run("computed-torque", lut=n)[2][1].passed, n


def test_computed_torque_exercise_3_the_sag_grows_with_the_payload():
    """Under computed torque the shoulder's error is proportional to the payload the model lacks;
    the heaviest payload for 3 mrad follows from the error at 5 kg."""
    e5 = run("computed-torque", coulomb=0, payload=5.0)[1].metrics["max_error"][1]
    for m in (2.0, 8.0):
        assert run("computed-torque", coulomb=0, payload=m)[1].metrics["max_error"][1] == pytest.approx(e5 * m / 5, rel=0.03)
    m = np.floor(3e-3 / (e5 / 5) / 0.1) * 0.1           # the heaviest on the slider's 0.1 kg grid
    assert 7.0 <= m <= 7.5
    assert run("computed-torque", coulomb=0, payload=m)[2][2].passed
    for wrong in (0.0, 5.0, 6.5, m + 0.2, 10.0):
        assert not run("computed-torque", coulomb=0, payload=wrong)[2][2].passed, wrong
    ff = run("computed-torque", coulomb=0, payload=m, controller="feedforward")
    assert not ff[2][2].passed and ff[1].metrics["max_error"][1] > 1.2 * 3e-3   # "it errs more"
    assert ff[1].metrics["worst_max_error"] > run("computed-torque", coulomb=0, payload=m)[1].metrics["worst_max_error"]


def test_xi2_parts_sum_to_the_inverse_dynamics_and_split_as_the_course_writes():
    exp = TRACK.analyse(TRACK.from_lesson(LESSONS["computed-torque"], LESSONS["computed-torque"].initial_values())).exp
    p = xi2_parts(exp)
    assert tuple(p.parts) == PART_NAMES
    ref_q = exp.robot.variant().model
    data = ref_q.createData()
    from app.experiments.joint_track.simulate import motion
    ref = motion(exp)[0]
    Q, QD, QDD = ref.sample_many(p.t)
    for i in range(0, len(p.t), 37):
        tau = pin.rnea(ref_q, data, Q[i], QD[i], QDD[i])
        assert np.allclose(p.total[i], tau, atol=1e-9)
        M = pin.crba(ref_q, data, Q[i])
        M = np.triu(M) + np.triu(M, 1).T
        assert np.allclose(p.parts["own inertia"][i], np.diag(M) * QDD[i], atol=1e-9)
        assert np.allclose(p.parts["gravity"][i], pin.computeGeneralizedGravity(ref_q, data, Q[i]), atol=1e-9)
    acts = exp.robot.actuators
    volts = np.array([a.R * a.r / a.Km for a in acts])
    d = p.total - p.parts["own inertia"]
    assert np.allclose(p.xi2(), d * volts)


def test_table_error_falls_as_one_over_n_squared():
    exp = TRACK.analyse(TRACK.from_lesson(LESSONS["computed-torque"], LESSONS["computed-torque"].initial_values())).exp
    te = table_errors(exp, (21, 41, 81, 161))
    ratios = te.worst[:-1] / te.worst[1:]
    assert np.all((ratios > 3.3) & (ratios < 4.8)), ratios


def test_table_error_is_the_lookup_tables_own_miss():
    """parts.table_errors interpolates all instants at once: the same numbers as the controller's
    LookupTable.torque, instant by instant, against rnea."""
    from app.control.inverse_dynamics import LookupTable
    from app.experiments.joint_track.simulate import motion

    exp = TRACK.analyse(TRACK.from_lesson(LESSONS["computed-torque"], LESSONS["computed-torque"].initial_values())).exp
    model = exp.robot.variant()
    ref, _, t_end = motion(exp)
    table = LookupTable(model, ref, 20, t_end=t_end)
    t = np.linspace(0, t_end, 1000)
    Q, QD, QDD = ref.sample_many(t)
    data = model.model.createData()
    miss = max(np.max(np.abs(table.torque(ti, None, None, None) - pin.rnea(model.model, data, q, qd, qdd)))
               for ti, q, qd, qdd in zip(t, Q, QD, QDD))
    assert table_errors(exp, (20,)).worst[0] == pytest.approx(miss, rel=1e-9)


def test_feedforward_lesson_says_where_the_drive_saturates():
    """The text: a move shorter than about 1.1 s saturates the 40 V drive, a longer one does not."""
    assert "about 1.1 s" in LESSONS["feedforward"].body
    assert run("feedforward", T_move=1.0)[1].metrics["saturated"]
    assert not run("feedforward", T_move=1.15)[1].metrics["saturated"]


def test_computed_torque_friction_the_moving_elbow_pays_the_still_shoulder_sticks():
    """The page's friction paragraph: with the robot file's dry friction the elbow's error is more
    than ten times what it is without; the shoulder, which does not move, sticks (error exactly
    zero) and is pushed by a few µrad once the friction is off; exercise 1 needs the friction off."""
    on, off = run("computed-torque")[1], run("computed-torque", coulomb=0)[1]
    assert on.metrics["max_error"][2] > 10 * off.metrics["max_error"][2]
    assert on.metrics["max_error"][1] == 0.0
    assert 1e-6 < off.metrics["max_error"][1] < 2e-5
    assert run("computed-torque", gravity_only=1)[2][0].missing == ("coulomb",)


def test_an_undefined_quantity_says_why_instead_of_a_dash():
    """computed-torque's exercise 2 before any table runs (N = 0): the state says no table runs,
    not "= —"; with a table it gives the number."""
    from app.figures.tables import exercise_state

    lesson = LESSONS["computed-torque"]
    st = run("computed-torque", lut=0)[2][1]
    assert st.conditions[0].value is None
    text = exercise_state(lesson, st)
    assert "= — (no table runs: N = 0, or ξ₂ from gravity only); wanted 0.0232 ± 0.0035 N·m." in text
    st = run("computed-torque", lut=10)[2][1]
    assert "no table runs" not in exercise_state(lesson, st) and "= 0.5" in exercise_state(lesson, st)
