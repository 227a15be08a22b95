"""Markdown tables and notes: the readout (linear model vs simulated robot), the J_eff note, the
exercises, the Routh conditions, the PID's three forms, the symmetric optimum, the motor model."""
from __future__ import annotations

import math

import numpy as np

from app.analysis import linear
from app.analysis.joint_loop import REDUCTION_LIMIT
from app.analysis.routh import RouthResult
from app.figures.common import GREEN, RED, _complex, fmt
from app.figures.data import MotorReadout, PIDForms, Readout, SymmetricOptimum
from app.figures.motion import J_SCALE, J_UNIT
from app.mathml import markdown_with_mathml


_SYM = {key: markdown_with_mathml(tex) for key, tex in {
    "zeta": r"$\zeta$", "wn": r"$\omega_n$", "eps": r"$\varepsilon_{\mathrm{pos}}$",
    "jeff": r"$J_{\mathrm{eff}}$"}.items()}


def pct(x: float | None, unit: str = "") -> str:
    """An overshoot in percent: below 0.005 % it is the step metric's rounding, shown as 0."""
    return fmt(0.0 if x is not None and math.isfinite(x) and abs(x) < 5e-3 else x, unit=unit)


def readout(r: Readout) -> str:
    """Markdown table: ζ, ω_n, overshoot, settling time, ε_pos — linear model vs simulated
    (r.sim None: the simulation is not ready)."""
    sm = r.sim
    pending = "…" if sm is None else "—"

    def sim(key: str, scale: float = 1.0, unit: str = "") -> str:
        if sm is None:
            return pending
        if not sm.get("stable", True):
            return "unstable"
        v = sm.get(key)
        return (pct if key == "overshoot_pct" else fmt)(None if v is None else scale * v, unit=unit)

    zw = r.zeta_wn
    eps_sim = sim("final_error")
    zeta = fmt(zw[0]) if zw else "—"
    if zw is None and r.dominant_pole is not None:
        zeta = f"— (first-order dominant: real pole at {fmt(r.dominant_pole)} rad/s)"
    rows = [
        ("", "linear model", "simulated robot"),
        ("---", "---", "---"),
        (_SYM["zeta"], zeta, "—"),
        (f"{_SYM['wn']} [rad/s]", fmt(zw[1]) if zw else "—", "—"),
        ("overshoot [%]", pct(r.overshoot_pct) if r.stable else "unstable", sim("overshoot_pct")),
        ("settling time, 2 % [s]", fmt(r.settling_time) if r.stable else "unstable", sim("settling_time")),
        (f"{_SYM['eps']} [rad]", fmt(r.eps_pos) if r.eps_pos is not None else "unstable", eps_sim),
        ("peak voltage [V]", "—", sim("peak_voltage")),
    ]
    table = "\n".join(f"| {a_} | {b_} | {c_} |" for a_, b_, c_ in rows)
    poles = ", ".join(_complex(p) for p in r.poles)
    lines = [table, "", f"Closed-loop poles: {poles} rad/s."]
    if not r.stable:
        lines.append("**The linear model is unstable** for these gains.")
    lines.append(f"Load on the joint at the target: d₀ = {fmt(r.d0)} N·m (gravity); simulated "
                 f"ε is θ* − θ at the end of the run.")
    return "\n".join(lines)


def inertia_note(least: float, mean: float, worst: float, r: float, scale: float = 1.0,
                 unit: str = "kg·m²") -> str:
    """The true range of J_eff(q) over the joint's travel [kg·m²], in the slider's units, and 1/r."""
    return (f"True {_SYM['jeff']}(q) over the joint ranges: {fmt(least / scale)} … {fmt(worst / scale)} "
            f"(mean {fmt(mean / scale)}) {unit}; 1/r = {fmt(1 / r)}.")


def j_eff_note(a, scale: float = 1.0, unit: str = "kg·m²") -> str:
    """inertia_note of an analysis with .j_eff (min, mean, worst) and .actuator.r: kept for
    app/ui/session.py, which calls it so (to go when the session calls inertia_note)."""
    j = a.j_eff
    return inertia_note(j.min, j.mean, j.worst, a.actuator.r, scale, unit)


def _poly_text(c: np.ndarray) -> str:
    n = c.size - 1
    terms = []
    for i, x in enumerate(c):
        p = n - i
        s = "" if p == 0 else ("s" if p == 1 else f"s{str(p).translate(str.maketrans('0123456789', '⁰¹²³⁴⁵⁶⁷⁸⁹'))}")
        terms.append(f"{fmt(float(x))} {s}".rstrip())
    return " + ".join(terms).replace("+ −", "− ")


def routh_markdown(c: np.ndarray, r: RouthResult, model: str) -> str:
    """The characteristic polynomial a_n sⁿ + … + a_0 (coefficients c) of the `model` motor model
    and its Routh conditions (r = linear.routh(loop)), each with its value and whether it holds."""
    if c[0] < 0:
        c = -c
    rows = ["| condition | value | |", "|---|---|---|"]
    for text, value, ok in r.conditions:
        mark = f'<span style="color:{GREEN}">✓</span>' if ok else f'<span style="color:{RED}">✗</span>'
        rows.append(f"| {text.replace('·', ' · ')} | {fmt(value)} | {mark} |")
    verdict = ("**stable**: every condition holds" if r.stable else
               f"**not stable**: {r.rhp_roots} root(s) in the right half plane" if r.rhp_roots else
               "**marginal**: a root on the imaginary axis")
    return "\n".join([f"Characteristic polynomial ({model} model, coefficients a_n … a_0):",
                      "", f"{_poly_text(c)}", "", *rows, "", f"Routh: {verdict}."])


def pid_forms_table(f: PIDForms) -> str:
    """Markdown: the current gains in the three forms (or why a form does not exist)."""
    p = f.parallel
    rows = ["| form | gains |", "| --- | --- |",
            f"| parallel | K_p = {fmt(p.Kp)} V/rad, K_i = {fmt(p.Ki)} V/(rad·s), K_d = {fmt(p.Kd)} V·s/rad |"]
    if f.standard is not None:
        s = f.standard
        rows.append(f"| standard | k = {fmt(s.k)} V/rad, T_i = {fmt(s.Ti)} s, T_d = {fmt(s.Td)} s |")
    else:
        rows.append("| standard | — (no integral action) |")
    if f.series is not None:
        s = f.series
        rows.append(f"| series | k' = {fmt(s.k)} V/rad, T_i' = {fmt(s.Ti)} s, T_d' = {fmt(s.Td)} s |")
    else:
        rows.append("| series | — does not exist |")
    out = "\n".join(rows)
    if f.standard is not None:
        out += "\n\nZeros of D(s): " + ", ".join(_complex(z) for z in f.standard.zeros()) + " rad/s."
    if f.standard is not None and f.standard.Td > 0:
        out += (f" The parameters suggest corners at 1/T_i = {fmt(1 / f.standard.Ti)} and 1/T_d = "
                f"{fmt(1 / f.standard.Td)} rad/s: true only of a series controller.")
    if f.refusal:
        out += f"\n\n*Series form refused:* {f.refusal}."
    return out


def symmetric_optimum_text(so: SymmetricOptimum, b: linear.BodeData | None) -> str:
    """Markdown: the symmetric optimum `so` on the joint model, and the phase margin of the current
    loop (b: its Bode data, None without a loop)."""
    now = f"{fmt(b.pm)}° at ω_c = {fmt(b.wcp)} rad/s" if b is not None and math.isfinite(b.pm) else "—"
    return (f"Joint model: K_v = K_m/(R B_eff) = {fmt(so.Kv)} rad/(V·s), T_1 = J_eff/B_eff = "
            f"{fmt(1000 * so.T1)} ms.\n\n"
            f"With a = {fmt(so.a)}: k' = {fmt(so.series.k)} V/rad, T_i' = a² T_1 = {fmt(1000 * so.series.Ti)} ms, "
            f"i.e. K_p = {fmt(so.parallel.Kp)} V/rad, K_i = {fmt(so.parallel.Ki)} V/(rad·s), K_d = 0; "
            f"ω_c = 1/(a T_1) = {fmt(so.wc)} rad/s, phase margin atan((a²−1)/(2a)) = {fmt(so.pm_deg)}°.\n\n"
            f"Phase margin of the current loop: {now}.")


def motor_readout(m: MotorReadout) -> str:
    """Markdown: B_eff and its two parts, the time constants, the notes' ratio, the poles, the
    verdict, and the closed loop of the lesson's gains with both motor models."""
    act, J, c, chk = m.actuator, m.J, m.comparison, m.check
    emf = act.Kb * act.Km / act.R
    tau_mech = J / act.Bm if act.Bm > 0 else math.inf
    full_poles, full_stable = m.poles_full, m.full_stable
    if chk.pole_ratio < 1.0:
        poles = f"electrical {fmt(chk.electrical_pole.real)}, mechanical {fmt(chk.mechanical_pole.real)} rad/s"
    else:
        poles = f"a complex pair {_complex(chk.electrical_pole)}, {_complex(chk.electrical_pole.conjugate())} rad/s"
    verdict = (f'<span style="color:{GREEN}">**holds**</span>' if c.holds else
               f'<span style="color:{RED}">**does not hold**</span>')
    rows = [
        "| | value |", "|---|---|",
        f"| B_m (friction) | {fmt(act.Bm)} N·m·s/rad |",
        f"| K_b K_m / R (back-emf) | {fmt(emf)} N·m·s/rad |",
        f"| **B_eff** = B_m + K_b K_m / R | **{fmt(act.B_eff)}** N·m·s/rad ({fmt(100 * emf / act.B_eff)} % back-emf) |",
        f"| J = J_eff (design) | {fmt(J / J_SCALE)} {J_UNIT} |",
        f"| L/R (electrical) | {fmt(1e3 * act.L / act.R)} ms |",
        f"| J/B_m · J/B_eff (mechanical) | {fmt(1e3 * tau_mech)} ms · {fmt(1e3 * J / act.B_eff)} ms |",
        f"| (L/R)/(J/B_m), the notes' test | {fmt(c.ratio)} (want < {REDUCTION_LIMIT:g}) |",
        f"| \\|mech. pole\\| / \\|elec. pole\\| | {fmt(chk.pole_ratio)} (want < {REDUCTION_LIMIT:g}) |",
    ]
    red = ", ".join(_complex(p) for p in m.poles_reduced)
    full = ", ".join(_complex(p) for p in full_poles)
    lines = ["\n".join(rows), "",
             f"Motor poles: {poles}. The reduced model {verdict}.", "",
             f"Closed loop at K_p = {fmt(m.Kp)} V/rad, K_d = {fmt(m.Kd)} V·s/rad: reduced model "
             f"{red}; full model {full} rad/s" + ("." if full_stable else " — **the full model is UNSTABLE**.")]
    return "\n".join(lines)


def _given(lesson, name: str, value) -> str:
    """"K_p = 40" for a slider, "Controller: pd" for a choice."""
    if isinstance(value, str):
        label = next((c.label for c in lesson.choices if c.name == name), name)
        return f"{label}: {value}"
    return f"{lesson.slider(name).symbol} = {fmt(value / lesson.slider(name).scale)}"


def exercises(lesson, states) -> list[tuple[str, bool]]:
    """Per exercise (app.page.exercises.evaluate's states): Markdown — the question and where
    the current run stands on each condition (and the typed answer) — and whether the run meets it."""
    out = []
    for st in states:
        if st.missing:
            need = ", ".join(_given(lesson, n, st.given[n]) for n in st.missing)
            state = f"○ First set {need}."
        elif st.waiting:
            state = "… waiting for the simulation"
        elif len(st.conditions) == 1 and st.answer is None:
            c = st.conditions[0]
            shown = fmt(c.value, unit=c.unit)
            if st.passed:
                state = f'<span style="color:{GREEN}">**✓ Done:**</span> {c.label} = {shown}.'
            else:
                state = f"○ Not yet: {c.label} = {shown}; wanted {c.wanted} {c.unit}".rstrip() + "."
        else:                        # several conditions and/or a typed answer: one line each
            lines = [_condition(c) for c in st.conditions]
            if st.answer is not None:
                lines.append(_answer(st.answer))
            head = [f'<span style="color:{GREEN}">**✓ Done.**</span>'] if st.passed else []
            state = "\n\n".join(head + lines)
        out.append((f"**Exercise {st.number}.** {st.question}\n\n{state}", st.passed))
    return out


def _condition(c) -> str:
    wanted = f"{c.wanted} {c.unit}".rstrip()
    return f"{'✓' if c.passed else '○'} {c.label} = {fmt(c.value, unit=c.unit)} (wanted {wanted})"


def _answer(ans) -> str:
    if ans.typed is None:
        return f"○ Type your answer in the box {ans.label}."
    mark = "✓ Right" if ans.passed else "○ Not yet right"
    return f"{mark}: your answer {ans.label} = {fmt(ans.typed, digits=6)}."