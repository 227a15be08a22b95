"""The block diagram of the loop a lesson studies, drawn from its experiment: the controller of
the stepped joint (P, PD on the error, PD with tachometer feedback, PID, state feedback with or
without an observer), the drive (the voltage v through the ±v_max saturation), the joint in the
course's reduced form Θ(s) = (K_m/R)/(s(J_eff s + B_eff)) V(s) − 1/(s(J_eff s + B_eff)) r D(s),
and the feedback paths. Plotly shapes and annotations only, as motor_diagram.motor_diagram_spec.

The diagram shows symbols, never numbers: it depends on the loop's structure alone
(`Structure`), so a slider that moves a gain leaves it as it is, and PlotView.show sends it once.
An experiment reads the structure off its analysis (app.experiments.joint_step.plots.structure);
`block_diagram_spec` draws one, cached.
Every shape and annotation carries a `name` ("block:C", "lane:θ̇→v", …) that the tests read.
"""
from __future__ import annotations

import functools
import re
from dataclasses import dataclass

from app.figures.common import BLUE, GREEN, GREY, ORANGE, RED, _spec

INK, PURPLE = "#343a40", "#7048e8"
KP, KD, KI, KM = "K<sub>p</sub>", "K<sub>d</sub>", "K<sub>i</sub>", "K<sub>m</sub>"
JEFF, BEFF, VMAX = "J<sub>eff</sub>", "B<sub>eff</sub>", "v<sub>max</sub>"
K1, K2 = "K<sub>1</sub>", "K<sub>2</sub>"
THETA_DOT, THETA_HAT, THETA_HAT_DOT = "θ̇", "θ̂", "dθ̂/dt"   # a dot over θ̂ does not render

RAD = 0.18                  # summing junction radius (diagram units, ~40 px each at 480 px)
Y_NEAR, Y_FAR = -1.15, -2.0  # the two feedback lanes under the main path (y = 0)
H_BLOCK, H_FRAC, H_LANE = 0.6, 0.96, 0.56
FONT_BLOCK, FONT_SIGNAL, FONT_SMALL = 13, 14, 11

# The chart's height / width on the page (views_diagram sets it): lower than the other charts,
# since a loop is wide and flat. The y range is chosen for that shape, so that a diagram unit is
# as long across as up (no scaleanchor: plotly mis-sizes a constrained chart drawn in a hidden tab).
ASPECT = 0.5
MARGIN = {"l": 6, "r": 6, "t": 36, "b": 4}
TYPICAL_WIDTH = 480                    # px, the plot column at 1280×800

ERROR_LAWS = ("p", "pd", "tacho", "pid", "pid_error")
STATE_LAWS = ("state_feedback", "lqr", "observer")


@dataclass(frozen=True)
class Structure:
    """What the diagram depends on: the controller law (a joint-step CONTROLLERS name) and the
    optional parts drawn with it (an optional part is drawn when it is on or can be switched on)."""

    controller: str
    filtered: bool = False        # derivative filter K_d s/(1 + τ s) (pd, pid_error)
    antiwindup: str = "none"      # pid, pid_error: "clamp" | "backcalc" draws the path back
    gravity_ff: bool = False      # g(q) fed forward as the voltage r R g(q)/K_m
    noise: bool = False           # measurement noise n added to θ


# --- drawing primitives (diagram units: x to the right, y up, the main path on y = 0) ----------
class _Canvas:
    def __init__(self) -> None:
        self.shapes: list[dict] = []
        self.notes: list[dict] = []
        self.hover: list[tuple[float, float, str]] = []
        self.tops: dict[str, float] = {}           # y of each block's top edge

    def path(self, pts, name: str, colour: str = INK, dash: str = "solid", width: float = 1.6) -> None:
        d = "M" + " L".join(f"{x:.3f},{y:.3f}" for x, y in pts)
        self.shapes.append({"type": "path", "path": d, "xref": "x", "yref": "y", "name": name,
                            "line": {"color": colour, "width": width, "dash": dash}})

    def arrow(self, pts, name: str, colour: str = INK, dash: str = "solid") -> None:
        """A polyline whose last segment ends in an arrow head at pts[-1]."""
        if len(pts) > 2:
            self.path(pts[:-1], name, colour, dash)
        (x0, y0), (x1, y1) = pts[-2], pts[-1]
        self.notes.append({"x": x1, "y": y1, "ax": x0, "ay": y0, "xref": "x", "yref": "y", "axref": "x",
                           "ayref": "y", "showarrow": True, "arrowhead": 2, "arrowsize": 1.1,
                           "arrowwidth": 1.6, "arrowcolor": colour, "text": "", "name": name})

    def text(self, x: float, y: float, text: str, name: str, size: int = FONT_SIGNAL, colour: str = INK,
             **kw) -> None:
        self.notes.append({"x": x, "y": y, "xref": "x", "yref": "y", "text": text, "showarrow": False,
                           "font": {"size": size, "color": colour}, "name": name, **kw})

    def box(self, xc: float, y: float, w: float, h: float, name: str, colour: str, dash: str = "solid",
            fill: str | None = None) -> None:
        self.shapes.append({"type": "rect", "xref": "x", "yref": "y", "name": name,
                            "x0": xc - w / 2, "x1": xc + w / 2, "y0": y - h / 2, "y1": y + h / 2,
                            "line": {"color": colour, "width": 1.8, "dash": dash},
                            "fillcolor": fill or "rgba(255,255,255,0)"})

    def block(self, xc: float, y: float, w: float, label: str | tuple[str, str], key: str, hover: str,
              colour: str = BLUE, h: float | None = None) -> None:
        """A box with a transfer function: a text, or a fraction (numerator, denominator)."""
        name = f"block:{key}"
        if isinstance(label, tuple):
            num, den = label
            h = h or H_FRAC
            self.box(xc, y, w, h, name, colour, fill="rgba(31,95,191,0.05)")
            bar = min(w - 0.2, 0.14 * max(_glyphs(num), _glyphs(den)) + 0.12)
            self.path([(xc - bar / 2, y), (xc + bar / 2, y)], name, INK, width=1.2)
            self.text(xc, y + 0.03, num, name, FONT_BLOCK - 1, yanchor="bottom")
            self.text(xc, y - 0.03, den, name, FONT_BLOCK - 1, yanchor="top")
        else:
            h = h or (H_FRAC if "<br>" in label else H_BLOCK)
            self.box(xc, y, w, h, name, colour, fill="rgba(31,95,191,0.05)")
            self.text(xc, y, label, name, FONT_BLOCK)
        self.hover.append((xc, y, hover))
        self.tops[key] = y + h / 2

    def junction(self, xc: float, y: float, key: str, signs: dict[str, str], hover: str) -> None:
        """A summing junction; `signs` by the side an input arrives from (left, below, above)."""
        name = f"sum:{key}"
        self.shapes.append({"type": "circle", "xref": "x", "yref": "y", "name": name, "x0": xc - RAD,
                            "x1": xc + RAD, "y0": y - RAD, "y1": y + RAD, "line": {"color": INK, "width": 1.8}})
        where = {"left": (xc - RAD - 0.02, y + 0.04, "right", "bottom"),
                 "below": (xc - 0.07, y - RAD - 0.02, "right", "top"),
                 "above": (xc + 0.07, y + RAD + 0.02, "left", "bottom")}
        for side, sign in signs.items():
            x, yy, xa, ya = where[side]
            self.text(x, yy, sign, f"{name}:{side}", FONT_SIGNAL + 1, xanchor=xa, yanchor=ya)
        self.hover.append((xc, y, hover))


def _glyphs(html: str) -> int:
    """Characters drawn (tags dropped, subscripts counted as ~0.7 of a character)."""
    subs = sum(len(s) for s in re.findall(r"<sub>(.*?)</sub>", html))
    plain = re.sub(r"<[^>]+>", "", html)
    return round(len(plain) - 0.3 * subs)


# --- the controller laws ----------------------------------------------------------------------
def _derivative(filtered: bool) -> str:
    return f"{KD}s/(1+τs)" if filtered else f"{KD}s"


def _controller_block(st: Structure) -> tuple[str, str]:
    """(label, hover) of C(s), the block on the error ε."""
    c = st.controller
    if c in ("p", "tacho"):
        return KP, f"C(s) = K_p: v = K_p ε{' − K_d θ̇' if c == 'tacho' else ''}"
    if c == "pd":
        filt = ", the derivative filtered (time constant τ)" if st.filtered else ""
        return f"{KP} + {_derivative(st.filtered)}", f"C(s) = K_p + K_d s on the error: v = K_p ε + K_d dε/dt{filt}"
    if c == "pid":
        return f"{KP} + {KI}/s", "C(s) = K_p + K_i/s on the error; the derivative acts on θ̇ (−K_d θ̇)"
    if c == "pid_error":
        return f"{KP} + {KI}/s<br>+ {_derivative(st.filtered)}", \
            "C(s) = K_p + K_i/s + K_d s" + ("/(1 + τ s)" if st.filtered else "") + ": all three on the error ε"
    raise ValueError(f"no error controller {c!r}")


TITLES = {
    "p": "P control: v = K<sub>p</sub> ε",
    "pd": "PD on the error: v = K<sub>p</sub> ε + K<sub>d</sub> ε̇",
    "tacho": "PD with tachometer feedback: v = K<sub>p</sub> ε − K<sub>d</sub> θ̇",
    "pid": "PID: v = K<sub>p</sub> ε + K<sub>i</sub> ∫ε dt − K<sub>d</sub> θ̇",
    "pid_error": "PID on the error: v = K<sub>p</sub> ε + K<sub>i</sub> ∫ε dt + K<sub>d</sub> ε̇",
    "state_feedback": "State feedback (poles placed): v = N θ* − K<sub>1</sub> θ − K<sub>2</sub> θ̇",
    "lqr": "State feedback (LQR): v = N θ* − K<sub>1</sub> θ − K<sub>2</sub> θ̇",
    "observer": "With an observer: v = N θ* − K<sub>1</sub> θ̂ − K<sub>2</sub> dθ̂/dt",
}


@functools.lru_cache(maxsize=64)
def block_diagram_spec(st: Structure) -> dict:
    """The loop of structure `st` as a plotly spec (cached: one spec object per structure)."""
    if st.controller not in ERROR_LAWS + STATE_LAWS:
        raise ValueError(f"no block diagram for controller {st.controller!r}")
    cv = _Canvas()
    state = st.controller in STATE_LAWS
    velocity_fb = st.controller in ("tacho", "pid") or state
    at: dict[str, float] = {}                         # x of taps and junction centres
    x = 0.0

    def wire(length: float, label: str = "", key: str = "", tap: float | None = None) -> None:
        nonlocal x
        cv.arrow([(x, 0.0), (x + length, 0.0)], f"wire:{key or label}")
        if key == "ref":                          # the input, left of its arrow
            cv.text(x - 0.04, 0.0, label, f"signal:{label}", xanchor="right")
        elif label:                               # beside the tap's line, if there is one
            cv.text(x + length * (0.5 if tap is None else 0.78), 0.06, label, f"signal:{label}", yanchor="bottom")
        if tap is not None:
            at[key] = x + length * tap
        x += length

    def junction(key: str, signs: dict[str, str], hover: str) -> None:
        nonlocal x
        at[key] = x + RAD
        cv.junction(x + RAD, 0.0, key, signs, hover)
        x += 2 * RAD

    def block(key: str, w: float, label, hover: str, colour: str = BLUE) -> None:
        nonlocal x
        if isinstance(label, str):                # wide enough for its text at FONT_BLOCK
            w = max(w, 0.165 * max(_glyphs(line) for line in label.split("<br>")) + 0.3)
        at[key] = x + w / 2
        cv.block(x + w / 2, 0.0, w, label, key, hover, colour)
        x += w

    # --- the controller: θ* → … → v
    v_signs = {"left": "+"}
    if velocity_fb:
        v_signs["below"] = "−"
    if st.gravity_ff:
        v_signs["above"] = "+"
    if state:
        wire(0.45, "θ*", "ref")
        block("N", 0.5, "N", "N = K₁: the reference gain (no steady-state error on a step)")
        wire(0.4, key="Nref")
        junction("e", {"left": "+", "below": "−"}, "N θ* − K₁ θ̂" if st.controller == "observer" else "N θ* − K₁ θ")
        wire(0.35, key="e-v")
        fb = "K₁ θ̂ − K₂ dθ̂/dt" if st.controller == "observer" else "K₁ θ − K₂ θ̇"
        junction("v", v_signs, f"v = N θ* − {fb}" + (" + r R g(q)/K_m" if st.gravity_ff else ""))
    else:
        wire(0.45, "θ*", "ref")
        junction("e", {"left": "+", "below": "−"}, "ε = θ* − θ, the error (motor side)")
        wire(0.55, "ε", "eps")
        label, hover = _controller_block(st)
        block("C", 0.7, label, hover)
        if velocity_fb or st.gravity_ff:
            wire(0.4, key="C-v")
            law = "v = C(s) ε" + (" − K_d θ̇" if velocity_fb else "") + (" + r R g(q)/K_m" if st.gravity_ff else "")
            junction("v", v_signs, law)
    wire(0.62 if st.gravity_ff else 0.5, "v", "v")
    # the drive: saturation, then the joint's reduced model
    at["sat"] = x + 0.35
    cv.block(x + 0.35, 0.0, 0.7, "", "sat", "the drive saturates: |v| ≤ v_max", INK)
    sx = x + 0.35
    cv.path([(sx - 0.27, -0.17), (sx - 0.1, -0.17), (sx + 0.1, 0.17), (sx + 0.27, 0.17)], "block:sat", INK, width=2)
    cv.path([(sx - 0.3, 0.0), (sx + 0.3, 0.0)], "block:sat", GREY, width=0.8)
    cv.text(sx, -H_BLOCK / 2 - 0.03, f"±{VMAX}", "label:vmax", FONT_SMALL, GREY, yanchor="top")
    x += 0.7
    wire(0.4, key="v_applied", tap=0.5)
    plant_x0 = x - 0.18
    block("Km/R", 0.6, (KM, "R"), "K_m/R: the voltage as a torque (armature current i = v/R, L neglected)", INK)
    wire(0.35, key="Km-d")
    junction("d", {"left": "+", "above": "−"}, "K_m v/R − r d: the motor torque less the load, reflected through the gear")
    wire(0.35, key="d-plant")
    block("plant", 1.95, ("1", f"{JEFF} s + {BEFF}"), "1/(J_eff s + B_eff): the rotor with the link's inertia "
          "J_eff, braked by B_eff = B_m + K_b K_m/R", INK)
    wire(0.75, THETA_DOT, "thetadot", tap=0.45)
    block("integrator", 0.45, ("1", "s"), "1/s: θ̇ → θ", INK)
    plant_x1 = x + 0.12
    wire(0.7, key="theta", tap=0.4)
    cv.text(x + 0.04, 0.0, "θ", "signal:θ", xanchor="left")
    x_end = x + 0.3
    cv.box((plant_x0 + plant_x1) / 2, 0.0, plant_x1 - plant_x0, 1.3, "group:plant", GREY, dash="dot")
    cv.text(plant_x1, 0.67, "motor + gear", "label:plant", FONT_SMALL, GREY,
            xanchor="right", yanchor="bottom")

    # --- the disturbance d, through r, into the torque junction
    xd = at["d"]
    cv.arrow([(xd, 1.75), (xd, 1.25)], "wire:d", RED)
    cv.text(xd, 1.78, "d", "signal:d", FONT_SIGNAL, RED, yanchor="bottom")
    cv.block(xd, 1.0, 0.45, "r", "r", "d: the load on the joint (gravity, the other links, friction, d_ext), "
             "link side; r d on the motor axis", RED, h=0.48)
    cv.arrow([(xd, 0.76), (xd, RAD)], "wire:rd", RED)

    # --- gravity feedforward into the voltage junction
    if st.gravity_ff:
        xv = at["v"]
        y_ff = 1.25
        cv.arrow([(xv, y_ff + H_FRAC / 2 + 0.35), (xv, y_ff + H_FRAC / 2)], "wire:g", GREEN)
        cv.text(xv, y_ff + H_FRAC / 2 + 0.38, "g(q)", "signal:g", FONT_SIGNAL, GREEN, yanchor="bottom")
        cv.block(xv, y_ff, 0.7, ("r R", KM), "ff", "gravity feedforward: the voltage r R g(q)/K_m that holds g(q) at rest",
                 GREEN)
        cv.arrow([(xv, y_ff - H_FRAC / 2), (xv, RAD)], "wire:ff", GREEN)

    # --- anti-windup: the saturation's excess back to the integrator
    if st.antiwindup != "none":
        xc = at["C"]
        y = max(cv.tops["C"], H_BLOCK / 2) + 0.26
        cv.arrow([(sx, H_BLOCK / 2), (sx, y), (xc, y), (xc, cv.tops["C"])], "wire:antiwindup", ORANGE, dash="dash")
        what = {"clamp": "anti-windup<br>(clamp)", "backcalc": "anti-windup<br>(back-calculation)"}[st.antiwindup]
        cv.text(xc - 0.08, y + 0.02, what, "label:antiwindup", FONT_SMALL, ORANGE, xanchor="right", yanchor="bottom")

    # --- the feedback paths
    xt, xw = at["theta"], at["thetadot"]
    if st.controller == "observer":
        _observer(cv, at, xt, st.noise)
    else:
        far = [(xt, 0.0), (xt, Y_FAR)]
        if st.noise:
            _noise(cv, xt - 0.55, Y_FAR, far, "θ→e")
            far = [(xt - 0.55 - RAD, Y_FAR)]
        if state:
            _lane(cv, far, at["e"], Y_FAR, (K1, "K1", "K₁ θ: the position feedback"), "θ→e")
            _lane(cv, [(xw, 0.0), (xw, Y_NEAR)], at["v"], Y_NEAR, (K2, "K2", "K₂ θ̇: the velocity feedback"), "θ̇→v")
        else:
            _lane(cv, far, at["e"], Y_FAR, None, "θ→e")
            if velocity_fb:
                _lane(cv, [(xw, 0.0), (xw, Y_NEAR)], at["v"], Y_NEAR,
                      (KD, "Kd", "K_d θ̇: velocity feedback from the tachometer"), "θ̇→v")
    cv.text(x_end / 2, Y_FAR - 0.62, "motor side: θ = θ<sub>m</sub> = q/r · linear model of the course",
            "label:footnote", FONT_SMALL, GREY, yanchor="top")

    hx, hy, ht = zip(*cv.hover)
    hover = {"type": "scatter", "x": list(hx), "y": list(hy), "mode": "markers", "name": "blocks",
             "marker": {"size": 22, "color": "rgba(0,0,0,0)"}, "hoverinfo": "text", "text": list(ht),
             "showlegend": False}
    hidden = {"visible": False, "fixedrange": True}
    x0, x1 = -0.55, x_end + 0.1
    w_px = TYPICAL_WIDTH - MARGIN["l"] - MARGIN["r"]
    h_px = ASPECT * TYPICAL_WIDTH - MARGIN["t"] - MARGIN["b"]
    top, bottom = (2.6 if st.gravity_ff else 2.2), Y_FAR - 1.05      # the drawing's extent (the footnote's line under Y_FAR - 0.62)
    span = max((x1 - x0) * h_px / w_px, top - bottom)
    mid = (top + bottom) / 2
    layout = {
        "title": TITLES[st.controller],
        "xaxis": {**hidden, "range": [x0, x1]},
        "yaxis": {**hidden, "range": [mid - span / 2, mid + span / 2]},
        "shapes": cv.shapes, "annotations": cv.notes, "showlegend": False,
        "margin": MARGIN, "dragmode": False,
        "meta": {"structure": st.controller},
    }
    return _spec([hover], layout, place_notes=False)


def _lane(cv: _Canvas, start: list[tuple[float, float]], x_sum: float, y: float,
          gain: tuple[str, str, str] | None, key: str, xb: float | None = None) -> None:
    """A feedback path: from `start` (a tap going down to the lane y) left to x_sum, up into the
    junction there; `gain` (label, key, hover) puts a block on the way (at xb, default midway)."""
    name = f"lane:{key}"
    x_from = start[-1][0]
    if gain is None:
        cv.arrow(start + [(x_sum, y), (x_sum, -RAD)], name)
        return
    label, gkey, hover = gain
    xb = (x_from + x_sum) / 2 if xb is None else xb
    w = 0.6
    cv.arrow(start + [(xb + w / 2, y)], name)
    cv.block(xb, y, w, label, gkey, hover, BLUE, h=H_LANE)
    cv.arrow([(xb - w / 2, y), (x_sum, y), (x_sum, -RAD)], name)


def _noise(cv: _Canvas, xn: float, y: float, tap: list[tuple[float, float]], key: str) -> None:
    """The measurement noise n added to θ on its way back (a junction on the lane at height y)."""
    cv.arrow(tap + [(xn + RAD, y)], f"lane:{key}")
    cv.junction(xn, y, "noise", {"below": "+"}, "the measured θ: θ + n (measurement noise)")
    cv.arrow([(xn, y - 0.55), (xn, y - RAD)], "wire:n", GREY)
    cv.text(xn + 0.08, y - 0.45, "n", "signal:n", FONT_SIGNAL, GREY, xanchor="left")


def _observer(cv: _Canvas, at: dict[str, float], xt: float, noise: bool) -> None:
    """The observer under the joint: θ and the applied v in, θ̂ and dθ̂/dt out to K₁ and K₂."""
    x0, x1 = at["v_applied"] - 0.2, at["plant"] + 0.7
    y_hi, y_lo = Y_NEAR - 0.05, Y_FAR + 0.05          # its two outputs
    xc, yc, h = (x0 + x1) / 2, (y_hi + y_lo) / 2, 1.3
    name = "block:observer"
    cv.box(xc, yc, x1 - x0, h, name, PURPLE, fill="rgba(112,72,232,0.05)")
    cv.text(xc + 0.5, yc - 0.1, "observer", name, FONT_BLOCK + 1, PURPLE)
    cv.hover.append((xc, yc, "observer: estimates θ and θ̇ from the measured θ and the applied v "
                             "(its poles: obs_factor × the controller's)"))
    # inputs: θ from the output (plus the noise), v from after the saturation
    if noise:
        _noise(cv, xt - 0.55, yc, [(xt, 0.0), (xt, yc)], "θ→observer")
        cv.arrow([(xt - 0.55 - RAD, yc), (x1, yc)], "lane:θ→observer", PURPLE)
    else:
        cv.arrow([(xt, 0.0), (xt, yc), (x1, yc)], "lane:θ→observer", PURPLE)
    xv, y_top = at["v_applied"], yc + h / 2
    xm = x0 + 1.5                                    # right of the output ports' names
    cv.arrow([(xv, 0.0), (xv, y_top + 0.22), (xm, y_top + 0.22), (xm, y_top)], "lane:v→observer", PURPLE)
    # outputs to the gains, stacked in one column
    xb = (at["v"] + x0) / 2 + 0.1
    _lane(cv, [(x0, y_lo)], at["e"], y_lo, (K1, "K1", "K₁ θ̂: the estimated position fed back"), "θ̂→e", xb)
    _lane(cv, [(x0, y_hi)], at["v"], y_hi, (K2, "K2", "K₂ dθ̂/dt: the estimated velocity fed back"), "θ̂̇→v", xb)
    # the ports, named inside the box
    cv.text(x0 + 0.08, y_lo, THETA_HAT, "signal:θ̂", FONT_SIGNAL, PURPLE, xanchor="left")
    cv.text(x0 + 0.08, y_hi, THETA_HAT_DOT, "signal:dθ̂/dt", FONT_SIGNAL, PURPLE, xanchor="left")
    cv.text(x1 - 0.08, yc, "θ", "signal:θ→observer", FONT_SIGNAL, PURPLE, xanchor="right")
    cv.text(xm + 0.06, y_top - 0.04, "v", "signal:v→observer", FONT_SIGNAL, PURPLE, xanchor="left", yanchor="top")
