"""Markdown tables and notes: the readout (linear model vs simulated robot), the J_eff note, the
exercises, the Routh conditions, the PID's three forms, the symmetric optimum, the motor model."""
from __future__ import annotations

import math

import numpy as np

from app.analysis import ziegler_nichols as zn
from app.analysis.joint_loop import REDUCTION_LIMIT
from app.analysis.routh import RouthResult
from app.figures.common import GREEN, RED, _complex, fmt
from app.figures.data import LoopModels, ModelStability, MotorReadout, PIDForms, Readout, SymmetricOptimum, ZieglerNicholsPanel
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
        if key != "peak_voltage" and not sm.get("stable", True):
            return "unstable"
        if key != "peak_voltage" and not sm.get("settled", True):
            return "not settled"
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
    if r.least is not None:
        J, z, w = r.least
        rows[4:4] = [(f"{_SYM['zeta']}, {_SYM['wn']} at the least {_SYM['jeff']} = {fmt(J)} kg·m²",
                      f"{fmt(z)}, {fmt(w)} rad/s", "—")]
    table = "\n".join(f"| {a_} | {b_} | {c_} |" for a_, b_, c_ in rows)
    poles = ", ".join(_complex(p) for p in r.poles)
    lines = [table, "", f"Closed-loop poles: {poles} rad/s."]
    if not r.stable:
        lines.append("**The linear model is unstable** for these gains.")
    if sm is not None and not sm.get("settled", True):
        lines.append(f"**Simulated robot: {sm.get('verdict_text', 'not settled')}** — a run that has not "
                     "settled has no overshoot, settling time or final error.")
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
    name = model if " " in model else f"{model} model"
    return "\n".join([f"Characteristic polynomial ({name}, coefficients a_n … a_0):",
                      "", f"{_poly_text(c)}", "", *rows, "", f"Routh: {verdict}."])


_GAIN_SYMBOL = {"Kp": ("K_p", "V/rad"), "Kd": ("K_d", "V·s/rad"), "Ki": ("K_i", "V/(rad·s)")}


def _model_name(m: ModelStability) -> str:
    if m.model == "reduced":
        return "reduced (L = 0)"
    full = f"full (L = {fmt(1000 * m.L)} mH)"
    return full if m.model == "full" else f"{full}, sampled every {fmt(1000 * m.period)} ms (as simulated)"


def ranges_text(m: ModelStability) -> str:
    sym, unit = _GAIN_SYMBOL[m.gain]
    if not m.intervals:
        return f"no {sym} > 0"
    parts = []
    for lo, hi in m.intervals:
        if math.isinf(hi) and m.searched_to is not None:
            parts.append((f"{sym} > {fmt(lo)}" if lo > 0 else f"every {sym}") + f" up to {fmt(m.searched_to)} at least")
        elif math.isinf(hi):
            parts.append(f"every {sym} > 0" if lo == 0 else f"{sym} > {fmt(lo)}")
        else:
            parts.append(f"{sym} < {fmt(hi)}" if lo == 0 else f"{fmt(lo)} < {sym} < {fmt(hi)}")
    return " or ".join(parts) + f" {unit}"


def _crossing_text(m: ModelStability) -> str:
    cross = [(k, w) for k, w in m.crossings if k > 0 and w > 0]
    return ", ".join(f"±{fmt(w)}j rad/s at {_GAIN_SYMBOL[m.gain][0]} = {fmt(k)}" for k, w in cross) or "—"


def stability_markdown(models: tuple[ModelStability, ...]) -> str:
    """Markdown table: per motor model, the range of the gain over which the loop is stable, where
    its poles cross the jω axis, and the verdict at the gain's current value."""
    sym = _GAIN_SYMBOL[models[0].gain][0]
    rows = [f"| model | stable for | jω crossing | at {sym} = {fmt(models[0].value)} |",
            "|---|---|---|---|"]
    for m in models:
        verdict = (f'<span style="color:{GREEN}">stable</span>' if m.stable
                   else f'<span style="color:{RED}">**unstable**</span>')
        rows.append(f"| {_model_name(m)} | {ranges_text(m)} | {_crossing_text(m)} | {verdict} |")
    return "\n".join(rows)


def stability_panel(models: tuple[ModelStability, ...]) -> str:
    """The Routh panel: the course's reduced model, then the same loop with the inductance L as the
    robot is simulated, and the ranges of the gain over which each is stable."""
    names = {"reduced": "the course's reduced model, L = 0",
             "full": f"full model, L = {fmt(1000 * models[-1].L)} mH, as simulated"}
    parts = [routh_markdown(m.poly, m.routh, names[m.model]) for m in models if m.routh is not None]
    return "\n\n".join([stability_markdown(models), *parts])


def ziegler_nichols_markdown(p: ZieglerNicholsPanel) -> str:
    """The experiment's state, and when the proportional loop oscillates, the three rules with the
    current K_p taken as K_u and the measured period as P_u."""
    head = (f"K_p = {fmt(p.Kp)} V/rad, K_i = {fmt(p.Ki)} V/(rad·s), K_d = {fmt(p.Kd)} V·s/rad. "
            f"Simulated run: {p.verdict or '…'}.")
    if p.Ki != 0 or p.Kd != 0:
        return head + "\n\nSet K_i = K_d = 0 to run the ultimate-gain experiment."
    if p.verdict is None:
        return head
    if p.period is None:
        return head + "\n\nNo oscillation over the second half of the run: K_p is below the ultimate gain."
    rows = [head, "", f"Oscillation period over the second half: **P = {fmt(p.period)} s** "
                      f"(ω = {fmt(2 * math.pi / p.period)} rad/s).", "",
            f"If this K_p is the ultimate gain (the oscillation neither grows nor dies out), "
            f"Ziegler–Nichols with K_u = {fmt(p.Kp)} V/rad, P_u = {fmt(p.period)} s gives:", "",
            "| rule | k = K_p | T_i [s] | T_d [s] | K_i | K_d |", "|---|---|---|---|---|---|"]
    for t in zn.tunings(p.Kp, p.period).values():
        ti = "—" if math.isinf(t.Ti) else fmt(t.Ti)
        rows.append(f"| {t.kind} | {fmt(t.Kp)} | {ti} | {fmt(t.Td) if t.Td else '—'} | {fmt(t.Ki)} | {fmt(t.Kd)} |")
    return "\n".join(rows)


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


def _or_dash(x: float | None, unit: str) -> str:
    return f"{fmt(x)}{unit}" if x is not None and math.isfinite(x) else "—"


def symmetric_optimum_text(so: SymmetricOptimum, m: LoopModels) -> str:
    """Markdown: the symmetric optimum `so` on the joint model, and the current loop on the
    reduced and the full model (m): phase margin, crossover, predicted overshoot."""
    pf = " (prefilter on)" if m.prefilter else ""
    return (f"Joint model: K_v = K_m/(R B_eff) = {fmt(so.Kv)} rad/(V·s), T_1 = J_eff/B_eff = "
            f"{fmt(1000 * so.T1)} ms.\n\n"
            f"With a = {fmt(so.a)}: k' = {fmt(so.series.k)} V/rad, T_i' = a² T_1 = {fmt(1000 * so.series.Ti)} ms, "
            f"i.e. K_p = {fmt(so.parallel.Kp)} V/rad, K_i = {fmt(so.parallel.Ki)} V/(rad·s), K_d = 0; "
            f"ω_c = 1/(a T_1) = {fmt(so.wc)} rad/s, phase margin atan((a²−1)/(2a)) = {fmt(so.pm_deg)}°.\n\n"
            "The current loop:\n\n"
            "| | reduced model | with L |\n|---|---|---|\n"
            f"| phase margin | {_or_dash(m.pm_reduced, '°')} | {_or_dash(m.pm_full, '°')} |\n"
            f"| crossover ω_c | {_or_dash(m.wc_reduced, ' rad/s')} | {_or_dash(m.wc_full, ' rad/s')} |\n"
            f"| overshoot of the step{pf} | {_or_dash(m.overshoot_reduced, ' %')} | {_or_dash(m.overshoot_full, ' %')} |")


def load_speed_drop(act) -> float:
    """Steady loss of motor speed per N·m of constant link load τ_l (motor side, rad/s): from
    J θ̈ = K_m i − B_m θ̇ − r τ_l and R i = v − K_b θ̇ at rest, Δθ̇_m = r R τ_l/(R B_m + K_b K_m)."""
    return act.r * act.R / (act.R * act.Bm + act.Kb * act.Km)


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
        f"| (L/R)/(J/B_m), the notes' L/R ≪ J_m/B_m with J | {fmt(c.ratio)} (want < {REDUCTION_LIMIT:g}) |",
        f"| \\|mech. pole\\| / \\|elec. pole\\| | {fmt(chk.pole_ratio)} (want < {REDUCTION_LIMIT:g}) |",
        f"| speed lost to a constant link load, r R/(R B_m + K_b K_m) | {fmt(load_speed_drop(act))} rad/s per N·m "
        f"(without back-emf: {fmt(act.r / act.Bm) if act.Bm > 0 else '∞'}) |",
    ]
    red = ", ".join(_complex(p) for p in m.poles_reduced)
    full = ", ".join(_complex(p) for p in full_poles)
    lines = ["\n".join(rows), "",
             f"Motor poles: {poles}. The reduced model {verdict}.", "",
             f"Closed loop at K_p = {fmt(m.Kp)} V/rad, K_d = {fmt(m.Kd)} V·s/rad: reduced model "
             f"{red}; full model {full} rad/s" + ("." if full_stable else " — **the full model is UNSTABLE**.")]
    return "\n".join(lines)


def _given(lesson, name: str, value) -> str:
    """"K_p = 40" for a slider, "Controller: PD" for a choice (as its dropdown shows it)."""
    if isinstance(value, str):
        choice = next((c for c in lesson.choices if c.name == name), None)
        return f"{choice.label}: {choice.label_of(value)}" if choice else f"{name}: {value}"
    return f"{lesson.slider(name).symbol} = {fmt(value / lesson.slider(name).scale)}"


def exercise_state(lesson, st, done: set[int] = frozenset(), sep: str = "\n\n") -> str:
    """Markdown: where the current run stands on one exercise (its conditions, its typed answer),
    behind "done earlier" when the student passed it before and the run no longer meets it; the
    lines joined by `sep`."""
    kept = ([f'<span style="color:{GREEN}">**✓ Done earlier** (kept);</span> the check below is live.']
            if st.number - 1 in done and not st.passed else [])
    if st.missing:
        need = ", ".join(_given(lesson, n, st.given[n]) for n in st.missing)
        lines = [f"○ First set {need}."]
    elif st.waiting:
        lines = ["… waiting for the simulation"]
    elif len(st.conditions) == 1 and st.answer is None:
        c = st.conditions[0]
        shown = _shown(c)
        if st.passed:
            lines = [f'<span style="color:{GREEN}">**✓ Done:**</span> {c.label} = {shown}.']
        else:
            lines = [f"○ Not yet: {c.label} = {shown}; wanted {c.wanted} {c.unit}".rstrip() + "."]
    else:                        # several conditions and/or a typed answer: one line each
        lines = [_condition(c) for c in st.conditions]
        if st.answer is not None:
            lines.append(_answer(st.answer))
        if st.passed:
            lines.insert(0, f'<span style="color:{GREEN}">**✓ Done.**</span>')
    return sep.join(kept + lines)


def exercises(lesson, states, done: set[int] = frozenset()) -> list[tuple[str, bool]]:
    """Per exercise (app.page.exercises.evaluate's states): Markdown — the question and where
    the current run stands on each condition (and the typed answer) — and whether the run meets it.
    `done`: the exercises (indices from 0) the student has already passed; one not met by the
    current run says so above its live check."""
    return [(f"**Exercise {st.number}.** {st.question}\n\n{exercise_state(lesson, st, done)}", st.passed)
            for st in states]


def working_on(states, done: set[int]) -> int | None:
    """The exercise (index from 0) the student is working on: the first one not done before this
    run whose given values the sliders hold (so one the run has just passed shows its ✓ once),
    else the first not done; None when all are done."""
    todo = [i for i in range(len(states)) if i not in done]
    ready = [i for i in todo if not states[i].missing]
    return ready[0] if ready else (todo[0] if todo else None)


def exercise_focus(lesson, states, done: set[int]) -> str:
    """Markdown, one short block for the top of the controls: the exercise being worked on and its
    live state (the full text stays in the Exercises folder)."""
    if not states:
        return ""
    i = working_on(states, done)
    if i is None:
        return f'<span style="color:{GREEN}">**✓ All {len(states)} exercises done.**</span>'
    st = states[i]
    return f"**Exercise {st.number} of {len(states)}** (below) · {exercise_state(lesson, st, done, sep=' · ')}"


def _shown(c) -> str:
    """A condition's value, or what its absence means ("—" when the quantity does not say)."""
    return fmt(c.value, unit=c.unit) if c.value is not None or not c.undefined else c.undefined


def _condition(c) -> str:
    wanted = f"{c.wanted} {c.unit}".rstrip()
    return f"{'✓' if c.passed else '○'} {c.label} = {_shown(c)} (wanted {wanted})"


def _answer(ans) -> str:
    if ans.typed is None:
        return f"○ Type your answer in the box {ans.label}."
    mark = "✓ Right" if ans.passed else "○ Not yet right"
    return f"{mark}: your answer {ans.label} = {fmt(ans.typed, digits=6)}."