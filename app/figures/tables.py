"""Markdown tables and notes: the readout (linear model vs simulated robot), the J_eff note, the exercises."""
from __future__ import annotations

import math

from app.analysis import linear
from app.experiments.joint_step import Analysis, Simulation
from app.figures.common import GREEN, _complex, fmt
from app.lessons import Lesson, markdown_with_mathml


_SYM = {key: markdown_with_mathml(tex) for key, tex in {
    "zeta": r"$\zeta$", "wn": r"$\omega_n$", "eps": r"$\varepsilon_{\mathrm{pos}}$",
    "jeff": r"$J_{\mathrm{eff}}$"}.items()}


def pct(x: float | None, unit: str = "") -> str:
    """An overshoot in percent: below 0.005 % it is the step metric's rounding, shown as 0."""
    return fmt(0.0 if x is not None and math.isfinite(x) and abs(x) < 5e-3 else x, unit=unit)


def readout(a: Analysis, s: Simulation | None) -> str:
    """Markdown table: ζ, ω_n, overshoot, settling time, ε_pos — linear model vs simulated."""
    m = a.metrics
    sm = s.metrics if s is not None else None
    pending = "…" if s is None else "—"

    def sim(key: str, scale: float = 1.0, unit: str = "") -> str:
        if sm is None:
            return pending
        if not sm.get("stable", True):
            return "unstable"
        v = sm.get(key)
        return (pct if key == "overshoot_pct" else fmt)(None if v is None else scale * v, unit=unit)

    zw = a.zeta_wn
    eps_sim = sim("final_error")
    zeta = fmt(zw[0]) if zw else "—"
    if zw is None and a.stable and a.poles.size > 2:
        zeta = f"— (first-order dominant: real pole at {fmt(linear.dominant_pole(a.loop).real)} rad/s)"
    rows = [
        ("", "linear model", "simulated robot"),
        ("---", "---", "---"),
        (_SYM["zeta"], zeta, "—"),
        (f"{_SYM['wn']} [rad/s]", fmt(zw[1]) if zw else "—", "—"),
        ("overshoot [%]", pct(m.overshoot_pct) if a.stable else "unstable", sim("overshoot_pct")),
        ("settling time, 2 % [s]", fmt(m.settling_time) if a.stable else "unstable", sim("settling_time")),
        (f"{_SYM['eps']} [rad]", fmt(a.eps_pos) if a.eps_pos is not None else "unstable", eps_sim),
        ("peak voltage [V]", "—", sim("peak_voltage")),
    ]
    table = "\n".join(f"| {a_} | {b_} | {c_} |" for a_, b_, c_ in rows)
    poles = ", ".join(_complex(p) for p in a.poles)
    lines = [table, "", f"Closed-loop poles: {poles} rad/s."]
    if not a.stable:
        lines.append("**The linear model is unstable** for these gains.")
    lines.append(f"Load on the joint at the target: d₀ = {fmt(a.d0)} N·m (gravity); simulated "
                 f"ε is θ* − θ at the end of the run.")
    return "\n".join(lines)


def j_eff_note(a: Analysis, scale: float = 1.0, unit: str = "kg·m²") -> str:
    """The true range of J_eff(q) over the joint's travel, in the slider's units."""
    j = a.j_eff
    return (f"True {_SYM['jeff']}(q) over the joint ranges: {fmt(j.min / scale)} … {fmt(j.worst / scale)} "
            f"(mean {fmt(j.mean / scale)}) {unit}; 1/r = {fmt(1 / a.actuator.r)}.")


def _given(lesson: Lesson, name: str, value) -> str:
    """"K_p = 40" for a slider, "Controller: pd" for a choice."""
    if isinstance(value, str):
        label = next((c.label for c in lesson.choices if c.name == name), name)
        return f"{label}: {value}"
    return f"{lesson.slider(name).symbol} = {fmt(value / lesson.slider(name).scale)}"


def exercises(lesson: Lesson, states) -> list[tuple[str, bool]]:
    """Per exercise (app.page.exercises.evaluate's states): Markdown — the question and where
    the current run stands — and whether the run meets it."""
    out = []
    for st in states:
        shown = fmt(st.value, unit=st.unit)
        if st.missing:
            need = ", ".join(_given(lesson, n, st.given[n]) for n in st.missing)
            state = f"○ First set {need}."
        elif st.waiting:
            state = "… waiting for the simulation"
        elif st.passed:
            state = f'<span style="color:{GREEN}">**✓ Done:**</span> {st.label} = {shown}.'
        else:
            state = f"○ Not yet: {st.label} = {shown}; wanted {st.wanted} {st.unit}".rstrip() + "."
        out.append((f"**Exercise {st.number}.** {st.question}\n\n{state}", st.passed))
    return out
