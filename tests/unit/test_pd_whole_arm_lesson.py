"""The I.4.1 lesson pd-whole-arm (the planar 2R arm under PD and PD + ĝ, torque mode): its rest
point, Lyapunov function, quantities, figures, views and exercises against independent
computations — the 2R arm's gravity, inertia and potential written out by hand from the URDF's
numbers. Tolerances are stated where they are used."""
from __future__ import annotations

import math

import numpy as np
import plotly.graph_objects as go
import pytest
from scipy.optimize import fsolve

from app import figures
from app.experiments.joint_track.lyapunov import hold_lyapunov, largest_rise, lyapunov
from app.experiments.joint_track.rest import plant_of, rest_error, rest_error_sweep
from app.experiments.registry import get
from app.figures import whole_arm as fw
from app.lessons import load_lessons
from app.page.exercises import evaluate
from app.ui.views import whole_arm as views
from fake_view import fake_context

LESSONS = load_lessons()
LESSON = LESSONS["pd-whole-arm"]
TRACK = get("joint-track")

# planar2r.urdf / planar2r.yaml, by hand
G0 = 9.81
M1, L1, C1, I1 = 3.0, 0.5, 0.25, 0.06296875
M2, L2, C2, I2 = 2.0, 0.4, 0.2, 0.026866666666666674
Z0 = 0.7                                             # joint 1's height above the world frame
ARMATURE = (200e-6 * 50**2, 33e-6 * 30**2)           # J_m / r², r = 1/G
B_LINK = (0.817e-3 * 50**2, 71.2e-6 * 30**2)         # B_m / r²


def gravity(q, payload=0.0):
    """g(q) of the 2R arm in its vertical plane (q1 above the horizontal), a point payload at the tip."""
    c1, c12 = math.cos(q[0]), math.cos(q[0] + q[1])
    g2 = (M2 * C2 + payload * L2) * G0 * c12
    return np.array([(M1 * C1 + M2 * L1 + payload * L1) * G0 * c1 + g2, g2])


def inertia(q, payload=0.0):
    """D(q) with the rotors' J_m/r² on the diagonal."""
    c2 = math.cos(q[1])
    d22 = M2 * C2**2 + I2 + payload * L2**2
    d12 = d22 + (M2 * C2 + payload * L2) * L1 * c2
    d11 = M1 * C1**2 + I1 + M2 * (L1**2 + C2**2 + 2 * L1 * C2 * c2) + I2 + payload * (L1**2 + L2**2 + 2 * L1 * L2 * c2)
    return np.array([[d11 + ARMATURE[0], d12], [d12, d22 + ARMATURE[1]]])


def potential(q, payload=0.0):
    s1, s12 = math.sin(q[0]), math.sin(q[0] + q[1])
    return G0 * (M1 * (Z0 + C1 * s1) + M2 * (Z0 + L1 * s1 + C2 * s12) + payload * (Z0 + L1 * s1 + L2 * s12))


def request(**changes):
    a = TRACK.analyse(TRACK.from_lesson(LESSON, {**LESSON.initial_values(), **changes}))
    return a


def run(**changes):
    a = request(**changes)
    s = TRACK.simulation(a)
    return a, s, evaluate(LESSON, a, s, TRACK.values_of(a))


def hand_rest(q_star, Kp, payload=0.0, compensated=False):
    """ε of K_p ε = g(q* − ε) − ĝ(q* − ε) by scipy's fsolve on the hand-written gravity."""
    def f(e):
        q = q_star - e
        return Kp * e - (gravity(q, payload) - (gravity(q) if compensated else 0.0))
    return fsolve(f, gravity(q_star, payload) / Kp, xtol=1e-13)


# --- the hand model is the simulated one -----------------------------------------------------------
def test_the_hand_model_is_the_robot_file():
    """g, D (with armature) and U by hand against pinocchio's on the simulated arm: 1e-12 relative."""
    a = request(payload=0.7)
    plant = plant_of(a.exp)
    for q in ([0.0, 0.0], [0.7, -1.2], [-0.3, 2.0]):
        q = np.array(q)
        assert np.allclose(plant.gravity(q), gravity(q, 0.7), rtol=1e-12, atol=1e-12)
        V = lyapunov(plant, [0.0], [q], [np.array([0.4, -0.9])], q, [0.0, 0.0], True)[0]
        qd = np.array([0.4, -0.9])
        assert V == pytest.approx(0.5 * qd @ inertia(q, 0.7) @ qd + potential(q, 0.7), rel=1e-12)
    assert [act.link_viscous for act in a.exp.robot.actuators] == pytest.approx(B_LINK, rel=1e-12)


# --- the rest point -------------------------------------------------------------------------------------
@pytest.mark.parametrize("controller, payload", [("pd", 0.0), ("pd", 1.0), ("pd-gravity", 1.0), ("pd-gravity", 0.3)])
@pytest.mark.parametrize("Kp", [50.0, 200.0, 2000.0])
def test_the_rest_error_is_the_fixed_point_of_the_hand_gravity(controller, payload, Kp):
    """rest_error (Newton on pinocchio) against fsolve on the hand-written g: 1e-10 rad."""
    a = request(controller=controller, payload=payload, Kp=Kp)
    want = hand_rest(np.zeros(2), Kp, payload, compensated=controller == "pd-gravity")
    assert np.allclose(rest_error(a.exp), want, atol=1e-10)


def test_exact_gravity_compensation_rests_at_q_star():
    a = request(controller="pd-gravity", payload=0.0)
    assert np.max(np.abs(rest_error(a.exp))) < 1e-15


def test_the_rest_error_shrinks_like_one_over_kp():
    """Over the K_p slider, K_p ε₁ → g₁(q*) = (m₁c₁ + m₂l₁ + m₂c₂) g = 21.09 N·m: within 10 % at
    K_p = 200 and 0.5 % at 2000; the sweep is the function itself at each K_p (1e-12 rad)."""
    a = request()
    sw = rest_error_sweep(a.exp, (50.0, 2000.0))
    assert sw.pd_gravity is None                      # ĝ = g: nothing to draw for PD + ĝ
    g1 = gravity(np.zeros(2))[0]
    assert g1 == pytest.approx(21.0915, abs=1e-4)
    i200, i2000 = np.argmin(abs(sw.kp - 200)), -1
    assert sw.kp[i2000] * sw.pd[i2000, 0] == pytest.approx(g1, rel=5e-3)
    assert np.all(np.diff(sw.pd[:, 0]) < 0)
    assert sw.kp[i200] * sw.pd[i200, 0] == pytest.approx(g1, rel=0.10)
    for i in (0, 17, 40):
        assert np.allclose(sw.pd[i], hand_rest(np.zeros(2), sw.kp[i]), atol=1e-10)
    sw = rest_error_sweep(request(payload=1.0).exp, (50.0, 2000.0))
    for i in (0, 40):
        assert np.allclose(sw.pd_gravity[i], hand_rest(np.zeros(2), sw.kp[i], 1.0, compensated=True), atol=1e-10)


@pytest.mark.parametrize("controller, payload", [("pd", 0.0), ("pd-gravity", 0.0), ("pd-gravity", 1.0), ("pd", 1.0)])
def test_the_simulated_arm_ends_at_the_rest_point(controller, payload):
    """At the lesson's values (K_p = 200, K_d = 20, T_move = 1 s, 4 s held) the run's final error
    is the fixed point within 1e-8 rad; the quantities say the same."""
    a, s, _ = run(controller=controller, payload=payload)
    eps = hand_rest(np.zeros(2), 200.0, payload, compensated=controller == "pd-gravity")
    assert np.allclose(s.metrics["final_error"], eps, atol=1e-8)
    q = TRACK.quantities
    assert q["rest_gap"].get(a, s) < 1e-8
    assert q["rest_error_j1"].get(a, s) == pytest.approx(abs(eps[0]), abs=1e-10)
    assert q["rest_error_j2"].get(a, s) == pytest.approx(abs(eps[1]), abs=1e-10)


# --- the Lyapunov function -------------------------------------------------------------------------------
@pytest.mark.parametrize("controller, payload", [("pd", 0.0), ("pd-gravity", 0.0), ("pd-gravity", 1.0), ("pd", 1.0)])
def test_V_against_an_independent_sum_and_never_rising(controller, payload):
    """V over the hold against ½ q̇ᵀD q̇ + ½ εᵀK_p ε + U − Û by hand at every 50th sample (1e-10
    relative); its largest rise over the hold ≤ 1e-12 J (round-off; V is 30–35 J with U); it falls
    by more than 0.1 J; V_rest is its value at the hand rest point."""
    a, s, _ = run(controller=controller, payload=payload)
    h = hold_lyapunov(a.exp, s.result, plant_of(a.exp), a.loops)
    comp = controller == "pd-gravity"
    for k in range(0, len(h.t), 50):
        i = np.flatnonzero(s.result.t == h.t[k])[0]
        q, qd = s.result.q[i], s.result.qd[i]
        e = -q
        want = 0.5 * qd @ inertia(q, payload) @ qd + 0.5 * 200.0 * e @ e + potential(q, payload) - \
            (potential(q) if comp else 0.0)
        assert h.V[k] == pytest.approx(want, rel=1e-10, abs=1e-12)
    assert s.metrics["V_increase"] <= 1e-12
    assert TRACK.quantities["V_increase"].get(a, s) == s.metrics["V_increase"]
    assert h.V[0] - h.V[-1] > 0.1
    eps = hand_rest(np.zeros(2), 200.0, payload, compensated=comp)
    V_rest = 0.5 * 200.0 * eps @ eps + potential(-eps, payload) - (potential(-eps) if comp else 0.0)
    assert h.V_rest == pytest.approx(V_rest, rel=1e-10, abs=1e-12)
    assert h.V[-1] - h.V_rest == pytest.approx(0.0, abs=1e-9)


def test_with_a_payload_V_needs_its_potential():
    """PD + ĝ with 1 kg the model ignores: without U − Û (the payload's potential) the energy
    ½ q̇ᵀD q̇ + ½ εᵀK_p ε rises over the hold by more than 0.02 J (the falling payload does work);
    with it, never (≤ 1e-12 J)."""
    a, s, _ = run(controller="pd-gravity", payload=1.0)
    res, hold = s.result, s.result.t >= a.exp.T_move
    bare = lyapunov(plant_of(a.exp), res.t[hold], res.q[hold], res.qd[hold], np.zeros(2), a.exp.Kp, False)
    assert largest_rise(bare) > 0.02
    assert s.metrics["V_increase"] <= 1e-12


def test_dV_dt_is_the_damping_power():
    """V(t₁) − V(t₂) = ∫ q̇ᵀ(K_d + B)q̇ dt over the hold (trapezoid on the 1 ms samples): within 2 %
    of the drop (the sampling and the integration step)."""
    a, s, _ = run()
    h = hold_lyapunov(a.exp, s.result, plant_of(a.exp), a.loops)
    res, hold = s.result, s.result.t >= a.exp.T_move
    qd = res.qd[hold]
    power = np.sum(qd**2 * (np.array(a.exp.Kd) + np.array(B_LINK)), axis=1)
    dissipated = float(np.sum(0.5 * (power[1:] + power[:-1]) * np.diff(res.t[hold])))
    assert h.V[0] - h.V[-1] == pytest.approx(dissipated, rel=0.02)


# --- the figures and views -------------------------------------------------------------------------------
def assert_valid(spec: dict) -> None:
    go.Figure(figures.figure(spec).to_dict())      # plotly's own validation
    figures.to_json(spec)                          # raises on NaN / ∞


def test_the_lyapunov_figure_draws_V_above_its_rest_and_never_rising():
    """The V trace is V − V_rest (floored at 1e-9 of its start), non-increasing sample to sample
    up to 1e-12 J; the note gives V_increase."""
    a, s, _ = run()
    h = hold_lyapunov(a.exp, s.result, plant_of(a.exp), a.loops)
    spec = fw.lyapunov_spec(h.t, h.V - h.V_rest, h.kinetic, h.rise, float(h.V[0]))
    assert_valid(spec)
    v = next(t for t in spec["data"] if t["name"] == "V − V_rest")
    y = np.asarray(v["y"])
    assert np.all(np.diff(y) <= 1e-12)
    assert y[0] == pytest.approx(h.V[0] - h.V_rest, rel=1e-12)
    assert "largest rise of V over the hold" in spec["layout"]["annotations"][0]["text"]


def test_the_rest_error_figure_marks_the_simulated_end_on_the_curve():
    """Curves in mrad = 1000 × the sweep; the diamonds at K_p = 200 are the run's final error,
    within 1e-5 mrad (1e-8 rad) of the hand fixed point at 200."""
    a, s, _ = run(controller="pd-gravity", payload=1.0)
    sw = rest_error_sweep(a.exp, (50.0, 2000.0))
    spec = fw.rest_error_spec(sw.kp, sw.pd, sw.pd_gravity, (1, 2), 200.0, np.array(s.metrics["final_error"]))
    assert_valid(spec)
    names = [t["name"] for t in spec["data"]]
    assert {"joint 1 · PD alone", "joint 1 · PD + ĝ", "joint 2 · PD alone", "joint 2 · PD + ĝ"} <= set(names)
    line = next(t for t in spec["data"] if t["name"] == "joint 1 · PD + ĝ")
    assert np.allclose(line["y"], 1000 * np.abs(sw.pd_gravity[:, 0]))
    eps = hand_rest(np.zeros(2), 200.0, 1.0, compensated=True)
    marks = [t for t in spec["data"] if t["mode"] == "markers"]
    assert [m["x"][0] for m in marks] == [200.0, 200.0]
    assert np.allclose([m["y"][0] for m in marks], 1000 * np.abs(eps), atol=1e-5)


def test_the_rise_is_written_even_at_round_off():
    assert fw.rise_text(2.1316e-14, 33.5) == "2.1×10⁻¹⁴ J (round-off)"
    assert fw.rise_text(0.0, 33.5) == "0 J"
    assert fw.rise_text(0.25, 33.5) == "0.25 J"


def _ctx():
    return fake_context(LESSON)


def test_the_views_draw_the_lessons_run():
    """The three views at the lesson's values: the rest-error chart spans the K_p slider, the V
    chart starts at T_move, the readout gives the predicted and simulated errors in mrad."""
    a, s, _ = run(payload=0.5)
    shown = {}
    for cls in (views.RestErrorView, views.LyapunovView):
        v = cls(_ctx())
        v.show = lambda spec, name=cls.__name__: shown.__setitem__(name, spec)
        v.linear(a)
        v.simulated(a, s)
    kp = next(t for t in shown["RestErrorView"]["data"] if t["name"] == "joint 1 · PD alone")["x"]
    assert (kp[0], kp[-1]) == pytest.approx((50.0, 2000.0))
    v = next(t for t in shown["LyapunovView"]["data"] if t["name"] == "V − V_rest")
    assert v["x"][0] == pytest.approx(a.exp.T_move, abs=1e-9)
    panel = views.RestReadoutView(_ctx())
    text = panel.text(a, s)
    eps = hand_rest(np.zeros(2), 200.0, 0.5)
    assert f"| ε predicted [mrad] | {figures.fmt(1000 * eps[0])} | {figures.fmt(1000 * eps[1])} |" in text
    assert "e = q* − q at the end [mrad]" in text and "largest rise" in text


# --- the exercises ---------------------------------------------------------------------------------------
def test_exercise_1_kp_from_the_one_over_kp_law():
    """From the reading at K_p = 200 (ε₁ = 104.8 mrad), 1/K_p scaling gives K_p = 1048 → 1050 on
    the slider: passes; 900 and 1200 do not."""
    a, s, st = run(controller="pd", payload=0.0)
    e200 = s.metrics["final_error"][0]
    assert e200 == pytest.approx(0.1048, abs=2e-4) and not st[0].passed
    kp = round(200 * e200 / 0.020 / 10) * 10
    assert kp == 1050
    assert run(controller="pd", payload=0.0, Kp=kp)[2][0].passed
    for wrong in (900, 1200):
        assert not run(controller="pd", payload=0.0, Kp=wrong)[2][0].passed


def test_exercise_2_payload_from_its_weight_torque():
    """ε₁ ≈ m g (l₁ + l₂) / K_p = 10 mrad → m = 0.2265 kg → 0.23 on the slider: passes; 0.2 and 0.26 do not."""
    m = 0.010 * 200 / (G0 * (L1 + L2))
    assert m == pytest.approx(0.2265, abs=1e-4)
    assert run(controller="pd-gravity", Kp=200, payload=round(m, 2))[2][1].passed
    for wrong in (0.2, 0.26):
        assert not run(controller="pd-gravity", Kp=200, payload=wrong)[2][1].passed


def test_exercise_3_pd_must_hold_the_arm_and_the_payload():
    """PD + ĝ at K_p = 200 with 1 kg leaves 44.08 mrad (the exercise's target); PD alone needs
    K_p ≈ 200 (g₁ + Δg₁)/Δg₁ = 678 → 680: passes; 600 and 760 do not."""
    _, s, _ = run(controller="pd-gravity", payload=1.0)
    assert s.metrics["final_error"][0] == pytest.approx(0.044, abs=2e-4)
    g, dg = gravity(np.zeros(2))[0], gravity(np.zeros(2), 1.0)[0] - gravity(np.zeros(2))[0]
    kp = round(200 * (g + dg) / dg / 10) * 10
    assert kp == 680
    assert run(controller="pd", payload=1.0, Kp=kp)[2][2].passed
    for wrong in (600, 760):
        assert not run(controller="pd", payload=1.0, Kp=wrong)[2][2].passed
