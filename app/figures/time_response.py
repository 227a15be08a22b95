"""Time responses: the step response (simulation over prediction, voltage), the two PD
structures side by side, the overlays of several runs (anti-windup, state-space designs), the
tracking error on a ramp and the motor's speed for a 1 V step."""
from __future__ import annotations

import numpy as np

from app.figures.common import (BLUE, GREEN, GREY, ORANGE, RED, _axis, _bounded, _limits, _note, _spec, _thin, figure,
                                fmt, reference_trace)
from app.figures.data import Frame, Run, StepPlot, StructureCompare

# the PD structures (app.experiments.joint_step CONTROLLERS' loop structures), as drawn
STRUCTURE_NAME = {"pd": "PD on the error", "tacho": "velocity feedback", "pid": "PID, velocity feedback",
                  "pid_error": "PID on the error"}
STRUCTURE_COLOUR = {"pd": ORANGE, "pid_error": ORANGE, "tacho": BLUE, "pid": BLUE}
STRUCTURE_WIDTH = {"pd": 2.0, "pid_error": 2.0, "tacho": 3.6, "pid": 3.6}   # the PD stays visible on the other


def step_response_spec(p: StepPlot) -> dict:
    """θ − θ*(0⁻) of the stepped joint [rad, motor side] against t [s]: the simulated robot
    (solid) over the linear model's prediction (dashed) and the reference; below, the
    armature voltage with the drive's limit. p.stale: the run belongs to earlier slider values
    (drawn in grey while the new simulation runs)."""
    fr, s, stale = p.frame, p.run, p.stale
    step = fr.step
    bound = 4.0 * max(abs(step), abs(p.eps_pos or 0.0), 1e-9)
    data: list[dict] = []
    notes: list[dict] = []
    data.append(reference_trace(fr))
    tp, yp, cut = _bounded(p.t, p.theta, bound)
    tp, yp = _thin(tp, yp)
    data.append({"type": "scatter", "x": tp, "y": yp, "mode": "lines", "name": "linear model",
                 "line": {"color": ORANGE, "width": 2.5, "dash": "dash"}, "xaxis": "x", "yaxis": "y"})
    if not p.stable:
        notes.append(_note("linear model: UNSTABLE (Routh)" + (" — it diverges" if cut else "")))
    if s is not None and len(s.t):
        ts, ys, cut_s = _bounded(s.t, s.theta, bound)
        ts_v, vs = _thin(s.t, s.v)
        ts, ys = _thin(ts, ys)
        colour = "#adb5bd" if stale else BLUE
        name = "simulated robot (previous values)" if stale else "simulated robot"
        data.append({"type": "scatter", "x": ts, "y": ys, "mode": "lines", "name": name,
                     "line": {"color": colour, "width": 2.5}, "xaxis": "x", "yaxis": "y"})
        data.append({"type": "scatter", "x": ts_v, "y": vs, "mode": "lines", "name": "voltage v",
                     "showlegend": False, "line": {"color": colour, "width": 1.8}, "xaxis": "x2", "yaxis": "y2"})
        if not stale:
            m = s.metrics
            if not s.stable:
                notes.append(_note("simulated robot: UNSTABLE — " + _why(s), y=0.90 if notes else 0.98))
            elif not s.settled:
                notes.append(_note("simulated robot: not settled within the run — no step metrics",
                                   y=0.90 if notes else 0.98, color=ORANGE))
            elif m.get("saturated"):
                # in the voltage plot, above +v_max, where the clipped voltage cannot reach
                notes.append({"text": f"saturated for {1000 * m['saturated_time']:.0f} ms: the linear model "
                                      f"does not hold there", "xref": "x2 domain", "yref": "y2", "x": 0.02,
                              "y": fr.v_max, "xanchor": "left", "yanchor": "bottom", "showarrow": False,
                              "font": {"size": 11, "color": ORANGE}})
    elif s is not None:
        notes.append(_note("simulated robot: UNSTABLE before the step — " + (s.reason or ""),
                           y=0.90 if notes else 0.98))
    if p.eps_pos and abs(p.eps_pos) > 0.005 * abs(step):
        notes.append(_note(f"ε_pos (linear) = {fmt(p.eps_pos, unit='rad')}", y=0.03, color=ORANGE,
                           x=0.99))
        notes[-1]["yanchor"] = "bottom"
        notes[-1]["yref"] = "y domain"
    notes.append({"text": f"±v_max = {fr.v_max:g} V", "xref": "x2 domain", "yref": "y2", "x": 1.0,
                  "y": fr.v_max, "xanchor": "right", "yanchor": "bottom", "showarrow": False,
                  "font": {"size": 11, "color": RED}})
    layout = {
        "title": f"Step response of joint {fr.joint + 1} (motor side)",
        "xaxis": _axis("", anchor="y", matches="x2", showticklabels=False, range=[0, fr.duration]),
        "yaxis": _axis("θ − θ*(0⁻) [rad]", domain=[0.36, 1.0]),
        "xaxis2": _axis("t [s]", anchor="y2", range=[0, fr.duration]),
        "yaxis2": _axis("v [V]", domain=[0.0, 0.26],
                        range=[-1.25 * fr.v_max, 1.25 * fr.v_max], nticks=5),
        "shapes": _limits(fr.v_max), "annotations": notes,
        "legend": {"orientation": "h", "x": 0, "y": 1.0, "yanchor": "bottom", "font": {"size": 12}},
        "margin": {"l": 62, "r": 16, "t": 70, "b": 46},
    }
    return _spec(data, layout)


def step_response(p: StepPlot):
    return figure(step_response_spec(p))


def structure_compare_spec(c: StructureCompare) -> dict:
    """θ − θ*(0⁻) of both structures at the same gains (simulated solid, linear dashed) and,
    below, their voltages."""
    fr = c.frame
    bound = 4.0 * max(abs(fr.step), 1e-9)
    data: list[dict] = [reference_trace(fr)]
    notes: list[dict] = []
    for cur in sorted(c.curves, key=lambda cur: -STRUCTURE_WIDTH[cur.structure]):   # velocity feedback first
        name, colour = STRUCTURE_NAME[cur.structure], STRUCTURE_COLOUR[cur.structure]
        width, sim = STRUCTURE_WIDTH[cur.structure], cur.run
        if cur.prediction is not None:
            tp, yp, _ = _bounded(c.t, cur.prediction, bound)
            tp, yp = _thin(tp, yp)
            data.append({"type": "scatter", "x": tp, "y": yp, "mode": "lines", "name": f"{name} · linear",
                         "line": {"color": colour, "width": 1.6, "dash": "dash"}, "xaxis": "x", "yaxis": "y"})
        else:
            notes.append(_note(f"{name}: linear model UNSTABLE", y=0.98 - 0.08 * len(notes)))
        if sim is None or not len(sim.t):
            continue
        ts, ys, _ = _bounded(sim.t, sim.theta, bound)
        ts, ys = _thin(ts, ys)
        tv, vs = _thin(sim.t, sim.v)
        data.append({"type": "scatter", "x": ts, "y": ys, "mode": "lines", "name": f"{name} · simulated",
                     "line": {"color": colour, "width": width}, "xaxis": "x", "yaxis": "y"})
        data.append({"type": "scatter", "x": tv, "y": vs, "mode": "lines", "name": f"v, {name}",
                     "showlegend": False, "line": {"color": colour, "width": 0.6 * width}, "xaxis": "x2", "yaxis": "y2"})
        if not sim.stable:
            notes.append(_note(f"{name}, simulated: UNSTABLE", y=0.98 - 0.08 * len(notes)))
    peaks = [float(np.max(np.abs(cur.run.v))) for cur in c.curves if cur.run is not None and len(cur.run.t)]
    v_top = 1.25 * min(fr.v_max, max(peaks + [0.05 * fr.v_max]))
    ztext = "zero of F_PD: none (K_d = 0)" if c.zero is None else f"zero of F_PD at {fmt(c.zero, unit='rad/s')}"
    notes.append(_note(ztext, y=0.03, color=ORANGE))
    notes[-1].update(yref="y domain", yanchor="bottom")
    layout = {
        "title": f"Same gains, two structures (K_p = {fmt(c.Kp)}, K_d = {fmt(c.Kd)})",
        "xaxis": _axis("", anchor="y", matches="x2", showticklabels=False, range=[0, fr.duration]),
        "yaxis": _axis("θ − θ*(0⁻) [rad]", domain=[0.38, 1.0]),
        "xaxis2": _axis("t [s]", anchor="y2", range=[0, fr.duration]),
        "yaxis2": _axis("v [V]", domain=[0.0, 0.27], range=[-v_top, v_top], nticks=5),
        "shapes": _limits(fr.v_max), "annotations": notes,
        "legend": {"orientation": "h", "x": 0, "y": 1.0, "yanchor": "bottom", "font": {"size": 11}},
        "margin": {"l": 62, "r": 16, "t": 92, "b": 46},
    }
    return _spec(data, layout)


# --- several runs over each other: anti-windup, state-space designs ----------------------------
AW_STYLE = {"none": (RED, "solid"), "clamp": (BLUE, "solid"), "backcalc": (GREEN, "dash")}
AW_NAME = {"none": "no anti-windup", "clamp": "clamping (conditional integration)",
           "backcalc": "back-calculation"}
DESIGN_NAME = {"state_feedback": "pole placement", "observer": "observer-based", "lqr": "LQR"}
DESIGN_STYLE = {"state_feedback": (BLUE, "solid"), "observer": (ORANGE, "dash"), "lqr": (GREEN, "solid")}


def _why(s: Run) -> str:
    """Why a run is unstable, in words: its verdict (on the stepped joint), else the simulator's reason."""
    text = s.metrics.get("verdict_text") or s.reason or "it diverges"
    return text.removeprefix("unstable: ")


def _tag(s: Run) -> str:
    """What the legend says of a run: unstable, not settled, its overshoot, or —."""
    m = s.metrics
    if not s.stable:
        return "unstable"
    if not s.settled:
        return "not settled"
    return f"overshoot {m['overshoot_pct']:.1f} %" if m.get("overshoot_pct") is not None else "—"


def _overlay_traces(frame: Frame, runs: dict[str, Run], styles: dict, names: dict, chosen: str, tail: str,
                    chosen_width: float, width: float) -> tuple[list[dict], list[tuple[str, bool]]]:
    """The reference, then per run θ on the first axes and v on the second, one legend entry a run;
    and per run (name, whether it left the plot)."""
    bound = 4.0 * max(abs(frame.step), 1e-9)
    data = [reference_trace(frame)]
    cuts = []
    for kind, s in runs.items():
        colour, dash = styles[kind]
        name = f"{names[kind]}: {_tag(s)}" + (f" ({tail})" if kind == chosen else "")
        t, y, cut = _bounded(s.t, s.theta, bound)
        t, y = _thin(t, y)
        tv, v = _thin(s.t, s.v)
        data.append({"type": "scatter", "x": t, "y": y, "mode": "lines", "name": name, "legendgroup": kind,
                     "line": {"color": colour, "width": chosen_width if kind == chosen else width, "dash": dash},
                     "xaxis": "x", "yaxis": "y"})
        data.append({"type": "scatter", "x": tv, "y": v, "mode": "lines", "name": name, "legendgroup": kind,
                     "showlegend": False, "line": {"color": colour, "width": 1.5, "dash": dash},
                     "xaxis": "x2", "yaxis": "y2"})
        cuts.append((kind, cut))
    return data, cuts


def antiwindup_spec(frame: Frame, runs: dict[str, Run], chosen: str) -> dict:
    """θ − θ*(0⁻) [rad] and v [V] of the same PID under saturation, one run per anti-windup
    (chosen: the lesson's setting)."""
    data, cuts = _overlay_traces(frame, runs, AW_STYLE, AW_NAME, chosen, "the lesson's setting", 3, 2)
    notes = []
    for kind, cut in cuts:
        if cut:
            notes.append(_note(f"{AW_NAME[kind]}: leaves the plot", y=0.98 - 0.08 * len(notes)))
    return _spec(data, _overlay_layout(f"Anti-windup: the same PID, voltage limited to ±{frame.v_max:g} V",
                                       frame.duration, frame.v_max, notes))


def state_space_spec(frame: Frame, runs: dict[str, Run], chosen: str) -> dict:
    """θ − θ*(0⁻) [rad] and v [V] of the simulated robot under each design (chosen: the
    lesson's controller)."""
    data, cuts = _overlay_traces(frame, runs, DESIGN_STYLE, DESIGN_NAME, chosen, "the lesson's controller", 2.5, 2.5)
    notes = []
    for kind, cut in cuts:
        if cut or not runs[kind].stable:
            notes.append(_note(f"{DESIGN_NAME[kind]}: UNSTABLE", y=0.98 - 0.08 * len(notes)))
    return _spec(data, _overlay_layout(f"Three state-space designs, step of joint {frame.joint + 1}",
                                       frame.duration, frame.v_max, notes))


def observer_factors_spec(frame: Frame, runs: dict[str, Run], gaps: dict[str, float | None], model: str,
                          chosen: str) -> dict:
    """θ − θ*(0⁻) [rad] and v [V] of the measured-state feedback (key "sf") and of the
    observer-based law at several observer factors (keys: the factor as text), the same K; gaps:
    max |θ − θ_sf| in % of the step per factor; model: the observer's model, for the title."""
    palette = [RED, ORANGE, GREEN, GREY, BLUE]
    styles = {"sf": (BLUE, "solid")}
    names = {"sf": "measured state"}
    for i, f in enumerate(k for k in runs if k != "sf"):
        styles[f] = (palette[i % len(palette)], "dash")
        gap = gaps.get(f)
        names[f] = f"×{f} (gap {'—' if gap is None else f'{gap:.2f} %'})"
    data, cuts = _overlay_traces(frame, runs, styles, names, chosen, "slider", 3, 2)
    notes = [_note(f"{names[k]}: UNSTABLE", y=0.98 - 0.08 * i)
             for i, (k, cut) in enumerate(cuts) if cut or not runs[k].stable]
    layout = _overlay_layout(f"Observer poles = factor × the loop's; model: {model}", frame.duration,
                             frame.v_max, notes)
    layout["legend"]["font"] = {"size": 10}
    return _spec(data, layout)


def _overlay_layout(title: str, duration: float, v_max: float, notes: list) -> dict:
    """Responses on top, voltages below with the ±v_max limits dotted: the overlay charts."""
    return {
        "title": title,
        "xaxis": _axis("", anchor="y", matches="x2", showticklabels=False, range=[0, duration]),
        "yaxis": _axis("θ − θ*(0⁻) [rad]", domain=[0.36, 1.0]),
        "xaxis2": _axis("t [s]", anchor="y2", range=[0, duration]),
        "yaxis2": _axis("v [V]", domain=[0.0, 0.26], range=[-1.25 * v_max, 1.25 * v_max], nticks=5),
        "shapes": _limits(v_max), "annotations": notes,
        "legend": {"orientation": "h", "x": 0, "y": 1.0, "yanchor": "bottom", "font": {"size": 11}},
        "margin": {"l": 62, "r": 16, "t": 118, "b": 46},
    }


# --- the tracking error on a ramp ----------------------------------------------------------
def tracking_error_spec(duration: float, s: Run | None, eps_formula: float | None, title: str) -> dict:
    """ε(t) = θ*(t) − θ(t) of a simulation [rad, motor side], with the course's steady value."""
    data: list[dict] = []
    notes: list[dict] = []
    if eps_formula is not None:
        data.append({"type": "scatter", "x": np.array([0.0, duration]), "y": np.array([eps_formula] * 2),
                     "mode": "lines", "name": f"course formula: {fmt(eps_formula, unit='rad')}",
                     "line": {"color": ORANGE, "width": 2, "dash": "dash"}})
    else:
        notes.append(_note("linear model unstable: no steady error"))
    if s is not None and len(s.t):
        e = s.theta_ref - s.theta
        bound = 10.0 * max(abs(eps_formula or 0.0), float(np.max(np.abs(e[: max(2, len(e) // 2)]))), 1e-9)
        ts, es, cut = _bounded(s.t, e, bound)
        ts, es = _thin(ts, es)
        data.append({"type": "scatter", "x": ts, "y": es, "mode": "lines",
                     "name": f"simulated: {fmt(float(e[-1]), unit='rad')} at the end",
                     "line": {"color": BLUE, "width": 2.5}})
        if not s.stable or cut:
            notes.append(_note("simulated robot: UNSTABLE", y=0.90))
    layout = {"title": title, "xaxis": _axis("t [s]", range=[0, duration]),
              "yaxis": _axis("ε = θ* − θ [rad, motor side]"), "annotations": notes,
              "margin": {"l": 66, "r": 16, "t": 70, "b": 46}}
    return _spec(data, layout)


def tracking_errors_spec(duration: float, curves: tuple[tuple[str, Run | None, float | None, str], ...],
                         title: str) -> dict:
    """Several ε(t) = θ*(t) − θ(t) over each other [rad, motor side]: per curve (name, run, the
    course's steady value or None when it has none, colour), the run solid and its steady value
    dashed in the same colour."""
    data: list[dict] = []
    notes: list[dict] = []
    ends = [abs(eps) for _, _, eps, _ in curves if eps is not None]
    for name, s, eps, colour in curves:
        formula = "no steady error (unstable)" if eps is None else f"formula {fmt(eps, unit='rad')}"
        if eps is not None:
            data.append({"type": "scatter", "x": np.array([0.0, duration]), "y": np.array([eps] * 2), "mode": "lines",
                         "name": f"{name}: {formula}", "legendgroup": name, "showlegend": False,
                         "line": {"color": colour, "width": 1.6, "dash": "dash"}})
        if s is None or not len(s.t):
            continue
        e = s.theta_ref - s.theta
        bound = 10.0 * max(max(ends, default=0.0), float(np.max(np.abs(e[: max(2, len(e) // 2)]))), 1e-9)
        ts, es, cut = _bounded(s.t, e, bound)
        ts, es = _thin(ts, es)
        data.append({"type": "scatter", "x": ts, "y": es, "mode": "lines", "legendgroup": name,
                     "name": f"{name}: {fmt(float(e[-1]), unit='rad')} at the end ({formula})",
                     "line": {"color": colour, "width": 2.5}})
        if not s.stable or cut:
            notes.append(_note(f"{name}: UNSTABLE", y=0.90 - 0.07 * len(notes)))
    layout = {"title": title, "xaxis": _axis("t [s]", range=[0, duration]),
              "yaxis": _axis("ε = θ* − θ [rad, motor side]"), "annotations": notes,
              "legend": {"orientation": "h", "x": 0, "y": 1.0, "yanchor": "bottom", "font": {"size": 11}},
              "margin": {"l": 66, "r": 16, "t": 96, "b": 46}}
    return _spec(data, layout)


# --- the motor alone: speed for a 1 V step -----------------------------------------------------
def motor_speed_step_spec(c, final: float, no_emf: np.ndarray) -> dict:
    """θ̇_m(t) for a 1 V step [rad/s] of the MotorComparison c: the full model (R, L), the reduced
    one (L = 0, B_eff), and the rotor without its back-emf (no_emf, on c.t); the final speed
    K_m/(R B_m + K_b K_m) = `final` marked."""
    top = 1.3 * max(final, float(np.max(c.speed_full)))
    t_ms = 1e3 * c.t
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
