"""accuracy's "Ramp · three laws": the same ramp, K_p and K_d under velocity feedback, the PD on
the error and the PID — the simulated steady errors against the course's ε_vel of each."""
from __future__ import annotations

import pytest

from app import figures
from app.experiments import joint_step
from app.lessons import load_lessons
from app.ui.views import pd as views_pd

LESSON = load_lessons()["accuracy"]


@pytest.mark.parametrize("kd", [0.01, 0.3])
def test_three_laws_on_the_ramp(kd):
    a = joint_step.analyse(joint_step.from_lesson(LESSON, {**LESSON.initial_values(), "Kd": kd}))
    act, kp, rate = a.actuator, a.loop.Kp, a.exp.rate
    k = act.Km / act.R
    d0 = joint_step.ramp_load(a, rate)
    formulas = {"velocity feedback": ((kd * k + act.B_eff) * rate + act.r * d0) / (kp * k),
                "PD on the error": (act.B_eff * rate + act.r * d0) / (kp * k),
                "PID (velocity feedback)": 0.0}
    ends = {}
    for name, _, changes in views_pd.RAMP_LAWS:
        s = views_pd.extra_simulation(a, reference="ramp", **changes)
        assert s.metrics["stable"]
        ends[name] = float((s.theta_ref - s.theta)[-1])
        assert joint_step.eps_vel(joint_step.analyse(views_pd.run_request(a, changes))) == pytest.approx(
            formulas[name], rel=1e-9, abs=1e-12)
    assert ends["velocity feedback"] == pytest.approx(formulas["velocity feedback"], rel=5e-3)
    assert ends["PD on the error"] == pytest.approx(formulas["PD on the error"], rel=5e-3)
    # the brake the PD's feedforward cancels: K_d θ̇₁ / K_p
    assert formulas["velocity feedback"] - formulas["PD on the error"] == pytest.approx(kd * rate / kp, rel=1e-9)
    assert abs(ends["PID (velocity feedback)"]) < 0.01 * formulas["PD on the error"]


def test_the_chart_draws_each_law_with_its_formula():
    a = joint_step.analyse(joint_step.from_lesson(LESSON, {**LESSON.initial_values(), "Kd": 0.3}))
    curves = tuple((name, joint_step.plots.run(a, views_pd.extra_simulation(a, reference="ramp", **c)),
                    joint_step.eps_vel(joint_step.analyse(views_pd.run_request(a, c))), colour)
                   for name, colour, c in views_pd.RAMP_LAWS)
    spec = figures.tracking_errors_spec(a.exp.duration, curves, "t")
    names = [t["name"] for t in spec["data"]]
    assert sum(" at the end (formula " in n for n in names) == 3 and sum(": formula " in n for n in names) == 3
    assert any(n.startswith("PID (velocity feedback): formula 0") for n in names)
    shown = [t["name"] for t in spec["data"] if t.get("showlegend", True)]
    assert len(shown) == 3                                    # one legend entry a law


def test_the_pd_lead_the_pd_tacho_lesson_states():
    """K_p = 40, K_d = 0.3 on pd-tacho's pendulum: margins about 26° (K_p alone) and 54° (PD), the
    lead atan(ω_c T_d) about 29° at the PD's crossover; the filter takes the lead back at high ω."""
    import math

    from app.experiments.joint_step import plots

    le = load_lessons()["pd-tacho"]
    a = joint_step.analyse(joint_step.from_lesson(le, le.initial_values()))
    p = plots.pd_lead(a)
    assert (p.Kp, p.Kd, p.tau) == (40.0, 0.3, 0.0)
    assert p.p_only.pm == pytest.approx(26, abs=1) and p.pd.pm == pytest.approx(54, abs=1)
    lead = math.degrees(math.atan(p.pd.wcp * p.Kd / p.Kp))
    assert lead == pytest.approx(29, abs=1)
    assert float(__import__("numpy").interp(p.pd.wcp, p.pd.omega, p.lead_deg)) == pytest.approx(lead, abs=0.2)
    spec = figures.pd_lead_spec(p)
    assert "K_p alone 26.3°" in spec["layout"]["annotations"][0]["text"]
    f = plots.pd_lead(joint_step.analyse(joint_step.from_lesson(le, {**le.initial_values(), "tau": 0.005})))
    assert f.lead_deg[-1] < 1.0 < f.lead_deg.max()                # peaks, then falls back
    assert plots.pd_lead(joint_step.analyse(joint_step.from_lesson(le, {**le.initial_values(), "Kd": 0}))) is None
