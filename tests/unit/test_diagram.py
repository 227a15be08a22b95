"""The block diagram of the loop (app/figures/diagram.py, view "block_diagram"): which blocks,
labels and paths each controller structure has — the course's PD law with velocity feedback
(−K_d θ̇ from the tachometer), PD and PID on the error, PID with −K_d θ̇, state feedback with
and without an observer — the drive's ±v_max saturation and d entering through r in every one,
and that the figure stays byte for byte the same while a slider moves (no numbers in it).
No browser."""
from __future__ import annotations

import contextlib
import re

import plotly.graph_objects as go
import pytest

import app.ui.views  # noqa: F401
from app.lessons import VIEW_NAMES, load_lessons
from app.experiments import joint_step
from app import figures
from app.figures import diagram as fd
from app.figures.diagram import RAD, Structure, block_diagram_spec
from app.experiments.joint_step.plots import structure as structure_of
from app.ui.views import PLOTS, VIEWS, ViewContext
from app.ui.views.diagram import BlockDiagramView

ALL = fd.ERROR_LAWS + fd.STATE_LAWS
KP, KD, KI = "K<sub>p</sub>", "K<sub>d</sub>", "K<sub>i</sub>"


@pytest.fixture(scope="module")
def lessons():
    return load_lessons()


def analysis(lesson, **values):
    return joint_step.analyse(joint_step.from_lesson(lesson, {**lesson.initial_values(), **values}))


# --- reading a spec back ------------------------------------------------------------------------
def items(spec: dict, prefix: str) -> list[dict]:
    lay = spec["layout"]
    return [o for o in lay["shapes"] + lay["annotations"] if o.get("name", "").startswith(prefix)]


def names(spec: dict) -> set[str]:
    lay = spec["layout"]
    return {o["name"] for o in lay["shapes"] + lay["annotations"]}


def text_of(spec: dict, name: str) -> str:
    """The text drawn by element `name` (a block's label, fractions as 'num / den')."""
    return " / ".join(a["text"] for a in spec["layout"]["annotations"]
                      if a["name"] == name and not a.get("showarrow") and a["text"])


def centre(spec: dict, name: str) -> tuple[float, float]:
    box = next(o for o in items(spec, name) if o.get("type") in ("rect", "circle"))
    return (box["x0"] + box["x1"]) / 2, (box["y0"] + box["y1"]) / 2


def sign(spec: dict, junction: str, side: str) -> str | None:
    hit = [a["text"] for a in spec["layout"]["annotations"] if a["name"] == f"sum:{junction}:{side}"]
    return hit[0] if hit else None


def arrives(spec: dict, lane: str) -> tuple[float, float]:
    """Where the lane's last arrow head points."""
    heads = [o for o in items(spec, lane) if o.get("showarrow") and o["name"] == lane]
    return heads[-1]["x"], heads[-1]["y"]


def leaves(spec: dict, lane: str) -> tuple[float, float]:
    """Where the lane starts (its first drawn point)."""
    first = next(o for o in items(spec, lane) if o["name"] == lane)
    if first.get("type") == "path":
        return tuple(map(float, re.findall(r"-?[\d.]+,-?[\d.]+", first["path"])[0].split(",")))
    return first["ax"], first["ay"]


def main_tap(spec: dict, before: str, after: str) -> tuple[float, float]:
    """The stretch of the main path (y = 0) between two blocks: (x_from, x_to)."""
    x0 = max(o["x1"] for o in items(spec, f"block:{before}") if o.get("type") == "rect")
    x1 = min(o["x0"] for o in items(spec, f"block:{after}") if o.get("type") == "rect")
    return x0, x1


# --- every structure: valid, with the drive, the plant and d -----------------------------------
@pytest.mark.parametrize("controller", ALL)
def test_every_structure_draws_the_drive_the_plant_and_d(controller):
    spec = block_diagram_spec(Structure(controller))
    go.Figure(figures.figure(spec).to_dict())          # plotly's own validation
    figures.to_json(spec)                              # no NaN
    n = names(spec)
    # the saturation block with its ±v_max, the motor in the course's reduced form, 1/s
    assert {"block:sat", "label:vmax", "block:Km/R", "block:plant", "block:integrator"} <= n
    assert text_of(spec, "label:vmax") == "±v<sub>max</sub>"
    assert text_of(spec, "block:Km/R") == "K<sub>m</sub> / R"
    assert text_of(spec, "block:plant") == "1 / J<sub>eff</sub> s + B<sub>eff</sub>"
    assert text_of(spec, "block:integrator") == "1 / s"
    # the order along the main path: v → saturation → K_m/R → Σ(− r d) → plant → θ̇ → 1/s → θ
    xs = [centre(spec, k)[0] for k in ("block:sat", "block:Km/R", "sum:d", "block:plant", "block:integrator")]
    assert xs == sorted(xs)
    assert text_of(spec, "signal:v") == "v" and text_of(spec, "signal:θ*") == "θ*" and text_of(spec, "signal:θ") == "θ"
    # d enters through r, subtracted at the torque junction, from above
    assert text_of(spec, "signal:d") == "d" and text_of(spec, "block:r") == "r"
    xd, yd = centre(spec, "sum:d")
    assert arrives(spec, "wire:rd") == pytest.approx((xd, yd + RAD))
    assert centre(spec, "block:r")[1] > 0 and centre(spec, "block:r")[0] == pytest.approx(xd)
    assert sign(spec, "d", "above") == "−" and sign(spec, "d", "left") == "+"
    # the position is fed back to the first junction, negatively (directly or through K₁ / an observer)
    assert sign(spec, "e", "below") == "−"
    # symbols only: no decimal number anywhere in the drawing
    assert not [a["text"] for a in spec["layout"]["annotations"] if re.search(r"\d[.,]\d", a["text"])]


def test_block_diagram_is_cached_per_structure():
    assert block_diagram_spec(Structure("tacho")) is block_diagram_spec(Structure("tacho"))
    assert block_diagram_spec(Structure("tacho")) != block_diagram_spec(Structure("pid"))


def test_unknown_controller_is_refused():
    with pytest.raises(ValueError, match="no block diagram"):
        block_diagram_spec(Structure("bang_bang"))


# --- the controller laws ----------------------------------------------------------------------
def test_tacho_feeds_kd_back_from_theta_dot():
    """v = K_p ε − K_d θ̇: K_p alone on the error, K_d on a path from θ̇ (between the plant and
    1/s) into a second junction, negatively."""
    spec = block_diagram_spec(Structure("tacho"))
    assert text_of(spec, "block:C") == KP
    assert text_of(spec, "block:Kd") == KD
    assert text_of(spec, "signal:ε") == "ε"
    x0, x1 = main_tap(spec, "plant", "integrator")
    xl, yl = leaves(spec, "lane:θ̇→v")
    assert x0 < xl < x1 and yl == 0.0                   # taps θ̇, not θ
    xv, yv = centre(spec, "sum:v")
    assert arrives(spec, "lane:θ̇→v") == pytest.approx((xv, yv - RAD))
    assert sign(spec, "v", "below") == "−"
    assert centre(spec, "block:Kd")[1] < 0               # under the main path
    # θ itself goes back to the error junction with no gain on the way
    xt, _ = leaves(spec, "lane:θ→e")
    assert xt > main_tap(spec, "plant", "integrator")[1]
    xe, ye = centre(spec, "sum:e")
    assert arrives(spec, "lane:θ→e") == pytest.approx((xe, ye - RAD))
    assert not items(spec, "block:K1")


def test_pd_puts_kp_plus_kd_s_on_the_error():
    """C(s) = K_p + K_d s on ε, no velocity path, no second junction; the filter when asked."""
    spec = block_diagram_spec(Structure("pd"))
    assert text_of(spec, "block:C") == f"{KP} + {KD}s"
    assert not items(spec, "block:Kd") and not items(spec, "lane:θ̇") and not items(spec, "sum:v")
    filt = block_diagram_spec(Structure("pd", filtered=True))
    assert text_of(filt, "block:C") == f"{KP} + {KD}s/(1+τs)"
    wide = lambda s: next(o["x1"] - o["x0"] for o in items(s, "block:C") if o.get("type") == "rect")  # noqa: E731
    assert wide(filt) > wide(spec)                        # the block grows with its text


def test_p_is_kp_alone():
    spec = block_diagram_spec(Structure("p"))
    assert text_of(spec, "block:C") == KP
    assert KD not in figures.to_json(spec)


def test_pid_has_ki_over_s_on_the_error_and_kd_on_theta_dot():
    spec = block_diagram_spec(Structure("pid"))
    assert text_of(spec, "block:C") == f"{KP} + {KI}/s"
    assert text_of(spec, "block:Kd") == KD
    x0, x1 = main_tap(spec, "plant", "integrator")
    assert x0 < leaves(spec, "lane:θ̇→v")[0] < x1
    assert not items(spec, "wire:antiwindup")


def test_pid_on_the_error_has_all_three_terms_in_one_block():
    spec = block_diagram_spec(Structure("pid_error", filtered=True))
    assert text_of(spec, "block:C") == f"{KP} + {KI}/s<br>+ {KD}s/(1+τs)"
    assert not items(spec, "block:Kd") and not items(spec, "sum:v")


@pytest.mark.parametrize("controller", ["state_feedback", "lqr"])
def test_state_feedback_has_n_k1_and_k2(controller):
    """v = N θ* − K₁ θ − K₂ θ̇: N on the reference, K₁ on θ, K₂ on θ̇, no error block."""
    spec = block_diagram_spec(Structure(controller))
    assert text_of(spec, "block:N") == "N"
    assert text_of(spec, "block:K1") == "K<sub>1</sub>" and text_of(spec, "block:K2") == "K<sub>2</sub>"
    assert not items(spec, "block:C") and not items(spec, "signal:ε")
    assert centre(spec, "block:N")[0] < centre(spec, "sum:e")[0]
    x0, x1 = main_tap(spec, "plant", "integrator")
    assert x0 < leaves(spec, "lane:θ̇→v")[0] < x1
    assert leaves(spec, "lane:θ→e")[0] > x1
    assert ("LQR" if controller == "lqr" else "poles placed") in spec["layout"]["title"]["text"]


def test_observer_estimates_from_theta_and_v():
    """The gains act on θ̂ and dθ̂/dt from an observer fed with the measured θ and the applied
    v (after the saturation); nothing goes straight from θ or θ̇ to the junctions."""
    spec = block_diagram_spec(Structure("observer"))
    assert "block:observer" in names(spec)
    assert not items(spec, "lane:θ→e") and not items(spec, "lane:θ̇→v")
    ox, oy = centre(spec, "block:observer")
    assert oy < 0
    x_sat = max(o["x1"] for o in items(spec, "block:sat") if o.get("type") == "rect")
    x_km = min(o["x0"] for o in items(spec, "block:Km/R") if o.get("type") == "rect")
    assert x_sat < leaves(spec, "lane:v→observer")[0] < x_km            # v as applied
    assert leaves(spec, "lane:θ→observer")[0] > main_tap(spec, "plant", "integrator")[1]
    for lane, junction, gain in (("lane:θ̂→e", "e", "K1"), ("lane:θ̂̇→v", "v", "K2")):
        xj, yj = centre(spec, f"sum:{junction}")
        assert arrives(spec, lane) == pytest.approx((xj, yj - RAD))
        assert gain in {o["name"].split(":")[1] for o in items(spec, "block:K")}
    assert text_of(spec, "signal:θ̂") == "θ̂" and text_of(spec, "signal:dθ̂/dt") == "dθ̂/dt"


# --- optional parts -----------------------------------------------------------------------------
def test_gravity_feedforward_enters_the_voltage_junction():
    for c in ("tacho", "pd", "lqr"):
        spec = block_diagram_spec(Structure(c, gravity_ff=True))
        assert text_of(spec, "block:ff") == "r R / K<sub>m</sub>" and text_of(spec, "signal:g") == "g(q)"
        xv, yv = centre(spec, "sum:v")
        assert arrives(spec, "wire:ff") == pytest.approx((xv, yv + RAD))
        assert sign(spec, "v", "above") == "+"
    assert "block:ff" not in names(block_diagram_spec(Structure("tacho")))


def test_antiwindup_path_from_the_saturation_to_the_controller():
    for aw, word in (("clamp", "clamp"), ("backcalc", "back-calculation")):
        spec = block_diagram_spec(Structure("pid", antiwindup=aw))
        assert leaves(spec, "wire:antiwindup")[0] == pytest.approx(centre(spec, "block:sat")[0])
        assert arrives(spec, "wire:antiwindup")[0] == pytest.approx(centre(spec, "block:C")[0])
        assert word in text_of(spec, "label:antiwindup")


def test_measurement_noise_is_added_to_theta_on_its_way_back():
    spec = block_diagram_spec(Structure("pd", noise=True))
    assert "sum:noise" in names(spec) and text_of(spec, "signal:n") == "n"
    assert centre(spec, "sum:noise")[1] < 0
    assert "sum:noise" in names(block_diagram_spec(Structure("observer", noise=True)))
    assert "sum:noise" not in names(block_diagram_spec(Structure("pd")))


# --- from the lessons: the structure, and the figure constant under the sliders -----------------
def test_every_lesson_but_the_motor_one_shows_the_diagram(lessons):
    """Every joint-step lesson (the diagram draws one joint's loop; joint-track has none yet)."""
    assert "block_diagram" in VIEW_NAMES and "block_diagram" in PLOTS and VIEWS["block_diagram"] is BlockDiagramView
    for le in lessons.values():
        if le.scenario.experiment != "joint-step":
            continue
        plots = [v for v in le.views if v in PLOTS]
        if le.id == "actuated-joint":
            assert "block_diagram" not in le.views and "motor_diagram" in le.views
        else:
            assert plots.index("block_diagram") == 1, f"{le.id}: the diagram right after the first plot: {plots}"


@pytest.mark.parametrize("lesson_id, want", [
    ("geared-joint", Structure("pid")),
    ("accuracy", Structure("tacho")),
    ("effective-inertia", Structure("tacho")),
    ("pd-tacho", Structure("pd", filtered=True, noise=True)),      # τ and noise are sliders
    ("pid", Structure("pid")),
    ("state-space", Structure("lqr")),
])
def test_lesson_structure(lessons, lesson_id, want):
    le = lessons[lesson_id]
    adjustable = {s.name for s in le.sliders} | {c.name for c in le.choices}
    assert structure_of(analysis(le), adjustable) == want


SLIDER_PAIRS = {
    "geared-joint": (dict(Kp=20, Kd=0.05, Ki=0), dict(Kp=60, Kd=0.2, Ki=500, r=0.02)),
    "pd-tacho": (dict(Kp=40, Kd=0.3, tau=0.0, noise=0.0), dict(Kp=10, Kd=1.0, tau=0.01, noise=0.005)),
    "pid": (dict(Kp=12, Ki=400), dict(Kp=30, Ki=0, Kd=0.2)),
    "state-space": (dict(Q_theta=1000, R_u=1), dict(Q_theta=50000, R_u=0.1, Q_omega=1)),
    "accuracy": (dict(Kp=10, v_max=40), dict(Kp=80, Kd=0.2, v_max=500)),
}


class _Plotly:
    def __init__(self):
        self._plotly_json_str = None

    def remove(self):
        pass


class _Gui:
    def add_plotly(self, fig, aspect, config):
        self.handle = _Plotly()
        return self.handle


class _Client:
    def __init__(self):
        self.gui = _Gui()


@pytest.mark.parametrize("lesson_id", list(SLIDER_PAIRS))
def test_the_figure_does_not_change_when_a_slider_moves(lessons, lesson_id):
    """Two slider settings of one structure: the same JSON, and the view sends it once."""
    le = lessons[lesson_id]
    a, b = (analysis(le, **v) for v in SLIDER_PAIRS[lesson_id])
    client = _Client()
    view = BlockDiagramView(ViewContext(client, le, contextlib.nullcontext, lambda title: contextlib.nullcontext()))
    view.linear(a)
    first = client.gui.handle._plotly_json_str
    view.linear(b)
    assert view.sends == 1
    assert client.gui.handle._plotly_json_str == first
    drawn = [figures.to_json(block_diagram_spec(structure_of(x, view.adjustable))) for x in (a, b)]
    assert drawn[0] == drawn[1]


def test_the_figure_changes_with_the_structure(lessons):
    """The anti-windup dropdown changes the loop: the view redraws, once per change."""
    le = lessons["pid"]
    client = _Client()
    view = BlockDiagramView(ViewContext(client, le, contextlib.nullcontext, lambda title: contextlib.nullcontext()))
    view.linear(analysis(le))
    view.linear(analysis(le, antiwindup="clamp"))
    view.linear(analysis(le, antiwindup="clamp", Kp=30))
    assert view.sends == 2
    assert "anti-windup" in client.gui.handle._plotly_json_str
