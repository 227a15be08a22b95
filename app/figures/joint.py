"""Figures of the actuated joint (course I.1): the full motor model against the reduced one, the
effective inertia J_eff(q) along a motion, the parts of the disturbance d_k and the gear-ratio
sweep. Pure functions of the page's data (app.experiments.joint_step) → plotly specs / Markdown, as in
app/figures/common.py; the numbers come from app.analysis.motor_models and app.analysis.coupling.
"""
from __future__ import annotations

import dataclasses
import functools
import math
import weakref
from dataclasses import dataclass

import control as ct
import numpy as np

from app.analysis import coupling, linear
from app.analysis.joint_loop import REDUCTION_LIMIT, reduction_check
from app.analysis.motor_models import MotorComparison
from app.physics.motor import Actuator
from app.figures.common import BLUE, GREEN, GREY, ORANGE, RED, _axis, _note, _spec, _thin, _complex, fmt
from app.analysis.step import step_response
from app.experiments.joint_step import Analysis, Simulation
from app.experiments.joint_step.motion import motion

PURPLE = "#7048e8"
SWEEP_POINTS = 200           # gear ratios of the sweep, 1/200 … 1
J_UNIT, J_SCALE = "10⁻⁴ kg·m²", 1e-4


# --- the motor: full third-order model against the reduced second-order one -----------------
@functools.lru_cache(maxsize=64)
def motor_comparison(a: Actuator, J: float, n: int = 400) -> MotorComparison:
    """What app.analysis.motor_models.compare_motor_models(a, J, n) returns — the same time and
    frequency grids, the same numbers (a unit test compares them) — fifty times faster: the
    speed steps by one matrix exponential (model.step_response) and the Bode diagram by
    evaluating the polynomials at jω, instead of python-control's general routines."""
    den = np.array([a.L * J, a.L * a.Bm + a.R * J, a.R * a.Bm + a.Kb * a.Km])   # Ω_m/V = K_m/den
    poles = np.sort_complex(np.roots(den).astype(complex))
    slow = min(abs(p.real) for p in poles)
    fast = max(abs(p) for p in poles)
    t = np.linspace(0.0, 6.0 / slow, n)
    y_full = step_response(ct.tf([a.Km], den), t)
    y_red = (a.Km / a.R) / a.B_eff * -np.expm1(-a.B_eff / J * t)
    omega = np.logspace(math.log10(slow / 100), math.log10(fast * 100), 300)
    s = 1j * omega
    h_full = a.Km / (np.polyval(den, s) * s)                       # Θ_m/V = Ω_m/(V s)
    h_red = (a.Km / a.R) / ((J * s + a.B_eff) * s)
    check = reduction_check(a, J)
    return MotorComparison(
        t=t, speed_full=y_full, speed_reduced=y_red, omega=omega,
        mag_full_db=20 * np.log10(np.abs(h_full)), mag_reduced_db=20 * np.log10(np.abs(h_red)),
        phase_full_deg=np.degrees(np.unwrap(np.angle(h_full))),
        phase_reduced_deg=np.degrees(np.unwrap(np.angle(h_red))),
        ratio=check.ratio, holds=check.holds, poles_full=poles, pole_reduced=-a.B_eff / J,
        max_speed_gap=float(np.max(np.abs(y_full - y_red)) / y_red[-1]))


def final_speed(a: Actuator) -> float:
    """Ω_m/V at s = 0 for 1 V: K_m/(R B_m + K_b K_m) = (K_m/R)/B_eff [rad/s] (both models)."""
    return a.Km / (a.R * a.Bm + a.Kb * a.Km)


def speed_without_back_emf(a: Actuator, J: float, t: np.ndarray) -> np.ndarray:
    """θ̇_m(t) for 1 V if the rotor made no back-emf (K_b = 0, L → 0): J θ̈ + B_m θ̇ = K_m/R."""
    if a.Bm == 0:
        return a.Km / (a.R * J) * t
    return a.Km / (a.R * a.Bm) * -np.expm1(-a.Bm / J * t)


def _comparison(an: Analysis) -> tuple[Actuator, float, MotorComparison]:
    act, J = an.actuator, an.exp.J_eff
    return act, J, motor_comparison(act, J)


def motor_speed_step_spec(an: Analysis) -> dict:
    """θ̇_m(t) for a 1 V step [rad/s]: the full model (R, L), the reduced one (L = 0, B_eff), and
    the rotor without its back-emf; the final speed K_m/(R B_m + K_b K_m) marked."""
    act, J, c = _comparison(an)
    final = final_speed(act)
    top = 1.3 * max(final, float(np.max(c.speed_full)))
    t_ms = 1e3 * c.t
    no_emf = speed_without_back_emf(act, J, c.t)
    keep = no_emf <= top
    cut = int(np.argmin(keep)) if not keep.all() else len(keep)
    t_full, full = _thin(t_ms, c.speed_full)
    t_red, red = _thin(t_ms, c.speed_reduced)
    data = [
        {"type": "scatter", "x": t_full, "y": full, "mode": "lines",
         "name": "full model (R, L)", "line": {"color": BLUE, "width": 2.5}},
        {"type": "scatter", "x": t_red, "y": red, "mode": "lines",
         "name": "reduced model (L = 0, B_eff)", "line": {"color": ORANGE, "width": 2.5, "dash": "dash"}},
        {"type": "scatter", "x": t_ms[:cut + 1], "y": np.minimum(no_emf[:cut + 1], top),
         "mode": "lines", "name": "without back-emf (K_b = 0)", "line": {"color": GREY, "width": 1.8, "dash": "dot"}},
    ]
    verdict = ("reduction holds" if c.holds else "reduction does NOT hold")
    notes = [
        {"text": f"K_m/(R B_m + K_b K_m) = {fmt(final)} rad/s", "xref": "x domain", "yref": "y", "x": 1.0,
         "y": final, "xanchor": "right", "yanchor": "bottom", "showarrow": False,
         "font": {"size": 12, "color": GREEN}},
        _note(f"{verdict} · largest gap {fmt(100 * c.max_speed_gap)} % of the final speed", y=0.06,
              color=GREEN if c.holds else RED),
    ]
    notes[-1]["yanchor"] = "bottom"
    layout = {
        "title": "Motor speed for a 1 V step (load J = J_eff)",
        "xaxis": _axis("t [ms]", range=[0, float(t_ms[-1])]),
        "yaxis": _axis("θ̇_m [rad/s]", range=[0, top]),
        "shapes": [{"type": "line", "xref": "x domain", "yref": "y", "x0": 0, "x1": 1, "y0": final, "y1": final,
                    "line": {"color": GREEN, "width": 1, "dash": "dot"}}],
        "annotations": notes, "margin": {"l": 62, "r": 16, "t": 70, "b": 46},
    }
    return _spec(data, layout)


def motor_bode_spec(an: Analysis) -> dict:
    """|Θ_m/V| [dB] and arg Θ_m/V [deg] of both models, with the motor's poles (electrical and
    mechanical, from joint_loop.reduction_check) marked where they act."""
    act, J, c = _comparison(an)
    chk = reduction_check(act, J)
    w = c.omega
    data = []
    for y, ax, show in ((c.mag_full_db, "y", True), (c.phase_full_deg, "y2", False)):
        data.append({"type": "scatter", "x": w, "y": y, "mode": "lines", "name": "full model (R, L)",
                     "legendgroup": "full", "showlegend": show, "line": {"color": BLUE, "width": 2.5},
                     "xaxis": "x" if ax == "y" else "x2", "yaxis": ax})
    for y, ax, show in ((c.mag_reduced_db, "y", True), (c.phase_reduced_deg, "y2", False)):
        data.append({"type": "scatter", "x": w, "y": y, "mode": "lines", "name": "reduced model",
                     "legendgroup": "red", "showlegend": show,
                     "line": {"color": ORANGE, "width": 2.5, "dash": "dash"},
                     "xaxis": "x" if ax == "y" else "x2", "yaxis": ax})
    shapes, notes = [], []
    marks = ([(abs(chk.mechanical_pole), "mechanical pole", GREEN), (abs(chk.electrical_pole), "electrical pole", RED)]
             if chk.pole_ratio < 1.0 else [(abs(chk.electrical_pole), "complex pole pair |p|", RED)])
    for i, (wp, label, colour) in enumerate(marks):
        shapes += [{"type": "line", "xref": ax, "yref": f"{ya} domain", "x0": wp, "x1": wp, "y0": 0, "y1": 1,
                    "line": {"color": colour, "width": 1.2, "dash": "dash"}} for ax, ya in (("x", "y"), ("x2", "y2"))]
        notes.append({"text": f"{label} {fmt(wp)} rad/s", "xref": "x", "yref": "y domain", "x": math.log10(wp),
                      "y": 0.04 + 0.14 * i, "xanchor": "left", "yanchor": "bottom", "showarrow": False,
                      "font": {"size": 11, "color": colour}, "bgcolor": "rgba(255,255,255,0.8)"})
    lo = float(min(np.min(c.phase_full_deg), np.min(c.phase_reduced_deg)))
    layout = {
        "title": "Bode diagram of the motor, Θ_m/V",
        "xaxis": _axis("", type="log", anchor="y", matches="x2", showticklabels=False),
        "yaxis": _axis("|Θ_m/V| [dB]", domain=[0.54, 1.0]),
        "xaxis2": _axis("ω [rad/s]", type="log", anchor="y2"),
        "yaxis2": _axis("arg [deg]", domain=[0.0, 0.44], range=[min(lo, -270) - 10, -80], dtick=45),
        "shapes": shapes, "annotations": notes, "margin": {"l": 62, "r": 16, "t": 70, "b": 46},
    }
    return _spec(data, layout)


@functools.lru_cache(maxsize=64)
def _full_model_loop(loop: linear.JointLoop) -> tuple[np.ndarray, bool]:
    """Closed-loop poles and stability of the same loop with the full (R, L) motor model."""
    full = dataclasses.replace(loop, model="full")
    return linear.closed_loop_poles(full), linear.is_stable(full)


def motor_readout(an: Analysis) -> str:
    """Markdown: B_eff and its two parts, the time constants, the notes' ratio, the poles, the
    verdict, and the closed loop of the lesson's gains with both motor models."""
    act, J, c = _comparison(an)
    chk = reduction_check(act, J)
    emf = act.Kb * act.Km / act.R
    tau_mech = J / act.Bm if act.Bm > 0 else math.inf
    full_poles, full_stable = _full_model_loop(an.loop)
    if chk.pole_ratio < 1.0:
        poles = f"electrical {fmt(chk.electrical_pole.real)}, mechanical {fmt(chk.mechanical_pole.real)} rad/s"
    else:
        poles = f"a complex pair {_complex(chk.electrical_pole)}, {_complex(chk.electrical_pole.conjugate())} rad/s"
    verdict = ('<span style="color:#2b8a3e">**holds**</span>' if c.holds else
               '<span style="color:#d6336c">**does not hold**</span>')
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
    red = ", ".join(_complex(p) for p in an.poles)
    full = ", ".join(_complex(p) for p in full_poles)
    lines = ["\n".join(rows), "",
             f"Motor poles: {poles}. The reduced model {verdict}.", "",
             f"Closed loop at K_p = {fmt(an.loop.Kp)} V/rad, K_d = {fmt(an.loop.Kd)} V·s/rad: reduced model "
             f"{red}; full model {full} rad/s" + ("." if full_stable else " — **the full model is UNSTABLE**.")]
    return "\n".join(lines)


def _unstable_note(s: Simulation) -> list[dict]:
    if s.result.stable:
        return []
    return [_note("simulated robot: UNSTABLE — " + (s.result.reason or "it diverges"), y=0.9)]


def j_eff_motion_spec(an: Analysis, s: Simulation) -> dict:
    """J_eff(q(t)) = J_m + r² d_kk(q(t)) of the joint along the simulated motion, with the mean,
    worst case and least value over the joint ranges (joint_step.j_eff_range); below, the joints."""
    k = an.exp.joint
    m = motion(an, s)
    rng = an.j_eff
    data, notes = [], _unstable_note(s)
    if m is not None:
        data.append({"type": "scatter", "x": m.t, "y": m.j_eff / J_SCALE, "mode": "lines",
                     "name": f"J_eff(q(t)), joint {k + 1}", "line": {"color": BLUE, "width": 2.5},
                     "xaxis": "x", "yaxis": "y"})
        moved = [j for j in range(m.q.shape[1]) if np.ptp(m.q[:, j]) > 1e-3]
        palette = [BLUE, ORANGE, GREEN, RED, PURPLE, GREY]
        for j in moved:
            data.append({"type": "scatter", "x": m.t, "y": np.degrees(m.q[:, j]), "mode": "lines",
                         "name": f"q{j + 1}", "line": {"color": palette[j % 6], "width": 1.6},
                         "xaxis": "x2", "yaxis": "y2"})
    t_end = float(s.t[-1]) if len(s.t) else an.exp.duration
    shapes = []
    for value, label, colour, dash in ((rng.worst, "worst case", RED, "dash"), (rng.mean, "mean", GREEN, "dash"),
                                       (rng.min, "least", GREY, "dot")):
        shapes.append({"type": "line", "xref": "x domain", "yref": "y", "x0": 0, "x1": 1,
                       "y0": value / J_SCALE, "y1": value / J_SCALE, "line": {"color": colour, "width": 1.4, "dash": dash}})
        notes.append({"text": f"{label} {fmt(value / J_SCALE)}", "xref": "x domain", "yref": "y", "x": 1.0,
                      "y": value / J_SCALE, "xanchor": "right", "yanchor": "bottom", "showarrow": False,
                      "font": {"size": 11, "color": colour}})
    spread = (rng.worst - rng.min) / rng.mean
    notes.append(_note(f"spread (max − min)/mean = {fmt(100 * spread)} %", y=1.0, color=GREY, x=0.0,
                       xanchor="left"))
    notes[-1]["font"]["size"] = 12
    notes[-1]["yref"] = "y domain"
    pad = 0.08 * (rng.worst - rng.min) + 0.02 * rng.mean
    layout = {
        "title": f"Effective inertia of joint {k + 1} along the motion",
        "xaxis": _axis("", anchor="y", matches="x2", showticklabels=False, range=[0, t_end]),
        "yaxis": _axis(f"J_eff [{J_UNIT}]", domain=[0.38, 1.0],
                       range=[(rng.min - pad) / J_SCALE, (rng.worst + 2 * pad) / J_SCALE]),
        "xaxis2": _axis("t [s]", anchor="y2", range=[0, t_end]),
        "yaxis2": _axis("q [deg]", domain=[0.0, 0.28], nticks=5),
        "shapes": shapes, "annotations": notes, "margin": {"l": 62, "r": 16, "t": 70, "b": 46},
    }
    return _spec(data, layout)


def disturbance_parts_spec(an: Analysis, s: Simulation) -> dict:
    """d_k(t) of the joint [N·m, link side] split as in the course: Σ_{j≠k} d_kj q̈_j (coupling),
    Σ_l c_kl q̇_l (Coriolis and centrifugal), g_k (gravity), their sum; and d_kk q̈_k, the part
    of the joint's own inertia that J_eff carries."""
    k, r = an.exp.joint, an.actuator.r
    m = motion(an, s)
    data, notes = [], _unstable_note(s)
    if m is not None:
        p = m.parts
        for y, name, colour, dash, width in (
                (p.gravity, "gravity g_k", GREEN, "solid", 2.0),
                (p.coupling, "coupling Σ d_kj q̈_j", RED, "solid", 2.0),
                (p.velocity, "Coriolis + centrifugal", PURPLE, "solid", 2.0),
                (p.total, "d_k (sum)", BLUE, "solid", 3.0),
                (m.own, "d_kk q̈_k (in J_eff)", GREY, "dot", 1.8)):
            data.append({"type": "scatter", "x": m.t, "y": y, "mode": "lines", "name": name,
                         "line": {"color": colour, "width": width, "dash": dash}})
        peak = float(np.max(np.abs(p.total)))
        ys = np.concatenate([p.gravity, p.coupling, p.velocity, p.total, m.own])
        lo, hi = float(np.min(ys)), float(np.max(ys))
        span = max(hi - lo, 1e-6)
        y_range = [lo - 0.05 * span, hi + 0.25 * span]     # room for the note above the curves
        notes.append(_note(f"on the motor: r·d_k up to {fmt(r * peak)} N·m (r = 1/{fmt(1 / r)}); j ≠ k",
                           y=1.0, color=BLUE))
        notes[-1]["yref"] = "y domain"
        notes[-1]["font"]["size"] = 12
    t_end = float(s.t[-1]) if len(s.t) else an.exp.duration
    layout = {
        "title": f"Disturbance d_k on joint {k + 1} (link side)",
        "xaxis": _axis("t [s]", range=[0, t_end]),
        "yaxis": _axis("torque [N·m]", **({"range": y_range} if m is not None else {})),
        "annotations": notes, "margin": {"l": 62, "r": 16, "t": 84, "b": 46},
    }
    return _spec(data, layout)


_R_TICKS = (1 / 200, 1 / 100, 1 / 50, 1 / 20, 1 / 10, 1 / 5, 1 / 2, 1.0)


def gear_sweep_data(an: Analysis) -> coupling.GearSweep:
    """coupling.gear_sweep from 1/200 to 1, with the lesson's r among the ratios."""
    r_now = an.actuator.r
    rs = np.union1d(np.geomspace(1 / 200, 1.0, SWEEP_POINTS), [r_now])
    return coupling.gear_sweep(an.exp.robot, an.exp.joint, rs)


def gear_sweep_spec(an: Analysis) -> dict:
    """Against r (log): the spread of J_eff(q), (max − min)/mean, and the rotor's share
    J_m/J_eff at the mean [%], the lesson's r marked."""
    g = gear_sweep_data(an)
    r_now = an.actuator.r
    i = int(np.argmin(np.abs(g.r - r_now)))
    data = [
        {"type": "scatter", "x": g.r, "y": 100 * g.spread, "mode": "lines", "name": "spread of J_eff(q)",
         "line": {"color": BLUE, "width": 2.5}},
        {"type": "scatter", "x": g.r, "y": 100 * g.rotor_share, "mode": "lines", "name": "rotor share J_m/J_eff",
         "line": {"color": ORANGE, "width": 2.5, "dash": "dash"}},
        {"type": "scatter", "x": [r_now, r_now], "y": [100 * g.spread[i], 100 * g.rotor_share[i]],
         "mode": "markers", "name": "this r", "marker": {"color": RED, "size": 10, "symbol": "diamond"}},
    ]
    shapes = [{"type": "line", "xref": "x", "yref": "paper", "x0": r_now, "x1": r_now, "y0": 0, "y1": 1,
               "line": {"color": RED, "width": 1.2, "dash": "dash"}},
              {"type": "line", "xref": "paper", "yref": "y", "x0": 0, "x1": 1, "y0": 10, "y1": 10,
               "line": {"color": GREY, "width": 1, "dash": "dot"}}]
    notes = [_note(f"r = 1/{fmt(1 / r_now)}: spread {fmt(100 * g.spread[i])} %, rotor {fmt(100 * g.rotor_share[i])} %",
                   y=0.5, color=RED, x=0.99)]
    layout = {
        "title": f"Gear ratio against coupling, joint {an.exp.joint + 1}",
        "xaxis": _axis("gear ratio r = θ_s/θ_m (log; 1 = direct drive)", type="log",
                       tickvals=list(_R_TICKS), ticktext=["1/200", "1/100", "1/50", "1/20", "1/10", "1/5", "1/2", "1"]),
        "yaxis": _axis("[%]", range=[0, 105]),
        "shapes": shapes, "annotations": notes, "margin": {"l": 62, "r": 16, "t": 70, "b": 46},
    }
    return _spec(data, layout)


# --- block diagram of the motor (course I.1), with the values of the lesson's joint ----------
def _box(x0: float, x1: float, y0: float, y1: float, colour: str = BLUE) -> dict:
    return {"type": "rect", "xref": "x", "yref": "y", "x0": x0, "x1": x1, "y0": y0, "y1": y1,
            "line": {"color": colour, "width": 2}, "fillcolor": "rgba(31,95,191,0.06)"}


def _sum(x: float, y: float, rad: float = 0.18) -> dict:
    return {"type": "circle", "xref": "x", "yref": "y", "x0": x - rad, "x1": x + rad, "y0": y - rad,
            "y1": y + rad, "line": {"color": "#495057", "width": 2}}


def _arrow(x0: float, y0: float, x1: float, y1: float, text: str = "", colour: str = "#495057") -> dict:
    return {"x": x1, "y": y1, "ax": x0, "ay": y0, "xref": "x", "yref": "y", "axref": "x", "ayref": "y",
            "showarrow": True, "arrowhead": 2, "arrowsize": 1.2, "arrowwidth": 1.8, "arrowcolor": colour,
            "text": text, "font": {"size": 12, "color": colour}}


def _label(x: float, y: float, text: str, size: int = 13, colour: str = "#222", **kw) -> dict:
    return {"x": x, "y": y, "xref": "x", "yref": "y", "text": text, "showarrow": False,
            "font": {"size": size, "color": colour}, **kw}


def motor_diagram_spec(an: Analysis) -> dict:
    """The motor of the course as a block diagram, v → Θ_m, with the back-emf loop (the
    'physical feedback') and the load r τ_l, each block labelled with the joint's values."""
    act, J = an.actuator, an.exp.J_eff
    y, yb = 2.6, 1.0                                   # main path, feedback path
    shapes = [_box(1.0, 2.6, y - 0.4, y + 0.4), _box(3.2, 4.2, y - 0.4, y + 0.4),
              _sum(0.5, y), _sum(4.9, y), _box(5.5, 7.3, y - 0.4, y + 0.4), _box(8.0, 8.8, y - 0.4, y + 0.4),
              _box(4.0, 5.4, yb - 0.35, yb + 0.35, RED)]
    # the back-emf loop, drawn as line segments, highlighted
    for x0, y0, x1, y1 in ((7.65, y, 7.65, yb), (7.65, yb, 5.4, yb), (4.0, yb, 0.5, yb)):
        shapes.append({"type": "line", "xref": "x", "yref": "y", "x0": x0, "y0": y0, "x1": x1, "y1": y1,
                       "line": {"color": RED, "width": 1.8}})
    up = {"yanchor": "bottom"}
    below = {"yanchor": "top"}
    notes = [
        _arrow(-0.2, y, 0.32, y), _label(-0.1, y + 0.08, "v", **up),
        _arrow(0.68, y, 1.0, y), _arrow(2.6, y, 3.2, y), _label(2.9, y + 0.08, "i_a", size=12, **up),
        _arrow(4.2, y, 4.72, y), _label(4.47, y + 0.08, "τ_m", size=12, **up),
        _arrow(5.08, y, 5.5, y), _arrow(7.3, y, 8.0, y), _label(7.62, y + 0.08, "θ̇_m", size=12, **up),
        _arrow(8.8, y, 9.6, y), _label(9.4, y + 0.08, "θ_m", **up),
        _arrow(0.5, yb, 0.5, y - 0.18, colour=RED), _label(0.3, y - 0.22, "−", colour=RED, **below),
        _arrow(4.9, y + 1.0, 4.9, y + 0.18), _label(4.9, y + 1.02, "r τ_l (the load, through the gear)", size=12, **up),
        _label(5.1, y + 0.2, "−", **up),
        _label(1.8, y, "1/(R + L s)"), _label(3.7, y, "K_m"), _label(6.4, y, "1/(B_m + J s)"),
        _label(8.4, y, "1/s"), _label(4.7, yb, "K_b", colour=RED),
        _label(2.2, yb + 0.08, "v_b = K_b θ̇_m", size=12, colour=RED, **up),
        _label(1.8, y - 0.45, f"R = {fmt(act.R)} Ω<br>L = {fmt(1e3 * act.L)} mH", size=11, colour=GREY, **below),
        _label(3.7, y - 0.45, f"{fmt(act.Km)}<br>N·m/A", size=11, colour=GREY, **below),
        _label(6.4, y - 0.45, f"B_m = {fmt(act.Bm)}<br>J = J_eff = {fmt(J)}", size=11, colour=GREY, **below),
        _label(4.7, yb - 0.38, f"{fmt(act.Kb)} V·s/rad", size=11, colour=RED, **below),
        _label(4.7, -0.45, f"SI units. Physical feedback: K_b K_m/R = {fmt(act.Kb * act.Km / act.R)} N·m·s/rad adds to "
                         f"B_m<br>B_eff = B_m + K_b K_m/R = {fmt(act.B_eff)} N·m·s/rad", size=12, colour=RED,
               yanchor="bottom"),
    ]
    hidden = {"visible": False, "fixedrange": True}
    layout = {
        "title": "The motor as a block diagram (physical feedback in red)",
        "xaxis": {**hidden, "range": [-0.3, 9.7]}, "yaxis": {**hidden, "range": [-0.5, 4.0]},
        "shapes": shapes, "annotations": notes, "showlegend": False,
        "margin": {"l": 8, "r": 8, "t": 40, "b": 8},
    }
    # the two summing junctions, as points to hover (what each one adds up)
    junctions = {"type": "scatter", "x": [0.5, 4.9], "y": [y, y], "mode": "markers", "name": "junctions",
                 "marker": {"size": 14, "color": "rgba(0,0,0,0)"}, "hoverinfo": "text",
                 "text": ["v − v_b drives the armature current", "τ_m − r τ_l accelerates the rotor"]}
    return _spec([junctions], layout)
