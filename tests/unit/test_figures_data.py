"""The figures as pure functions of the data they draw: app/figures imports nothing of an
experiment, the page or the UI, and each figure called with hand-made data (no experiment, no
simulation) draws exactly those numbers."""
from __future__ import annotations

import ast
import math
from pathlib import Path

import control as ct
import numpy as np
import plotly.graph_objects as go
import pytest

from app import figures
from app.figures.data import Frame, Run

FIGURES = Path(__file__).resolve().parents[2] / "app" / "figures"
FORBIDDEN = ("app.experiments", "app.ui", "app.page")


def _imports(path: Path) -> list[str]:
    """Every module path an import of the file names (relative imports resolved in app.figures)."""
    out = []
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            out += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:                                   # from . import x: within app.figures
                base = "app.figures" + (f".{base}" if base else "")
            out.append(base)
            out += [f"{base}.{a.name}" for a in node.names]
    return out


@pytest.mark.parametrize("path", sorted(FIGURES.glob("*.py")), ids=lambda p: p.name)
def test_figures_import_nothing_of_experiments_page_or_ui(path):
    bad = [m for m in _imports(path) if any(m == f or m.startswith(f + ".") for f in FORBIDDEN)]
    assert not bad, f"{path.name} imports {bad}"


def test_the_import_check_sees_imports(tmp_path):
    p = tmp_path / "probe.py"
    p.write_text("from app.experiments.joint_step import Analysis\nimport app.ui.scene\n"
                 "def f():\n    from app.page import variants\n")
    assert _imports(p) == ["app.experiments.joint_step", "app.experiments.joint_step.Analysis", "app.ui.scene",
                           "app.page", "app.page.variants"]


def trace(spec: dict, name: str) -> dict:
    return next(t for t in spec["data"] if t.get("name") == name)


def valid(spec: dict) -> dict:
    go.Figure(figures.figure(spec).to_dict())      # plotly's own validation
    figures.to_json(spec)                          # no NaN, no ∞
    return spec


FRAME = Frame(joint=1, step=0.5, duration=1.0, v_max=12.0, dt=0.01)
T = np.linspace(0.0, 1.0, 101)
FIRST_ORDER = 0.5 * -np.expm1(-T / 0.1)            # 0.5 (1 − e^{−t/0.1})


def test_step_plot_of_a_first_order_curve_draws_that_curve_and_the_step():
    spec = valid(figures.step_response_spec(figures.StepPlot(FRAME, T, FIRST_ORDER, stable=True, eps_pos=None)))
    pred = trace(spec, "linear model")
    np.testing.assert_array_equal(pred["x"], T)
    np.testing.assert_array_equal(pred["y"], FIRST_ORDER)
    ref = trace(spec, "reference θ*")
    np.testing.assert_array_equal(ref["x"], [0.0, 0.0, 1.0])
    np.testing.assert_array_equal(ref["y"], [0.0, 0.5, 0.5])
    assert [t["name"] for t in spec["data"]] == ["reference θ*", "linear model"]     # no run: no simulated curve
    assert spec["layout"]["title"]["text"] == "Step response of joint 2 (motor side)"
    assert [n["text"] for n in spec["layout"]["annotations"]] == ["±v_max = 12 V"]
    assert sorted(s["y0"] for s in spec["layout"]["shapes"]) == [-12.0, 12.0]
    assert spec["layout"]["yaxis2"]["range"] == [-15.0, 15.0]
    assert spec["layout"]["xaxis2"]["range"] == [0, 1.0]


def test_step_plot_with_a_run_draws_the_run_and_says_it_saturated():
    v = np.where(T < 0.05, 12.0, 1.0)
    run = Run(T, FIRST_ORDER, v, metrics={"stable": True, "saturated": True, "saturated_time": 0.05})
    spec = valid(figures.step_response_spec(
        figures.StepPlot(FRAME, T, FIRST_ORDER, stable=True, eps_pos=0.1, run=run)))
    np.testing.assert_array_equal(trace(spec, "simulated robot")["y"], FIRST_ORDER)
    np.testing.assert_array_equal(trace(spec, "voltage v")["y"], v)
    texts = [n["text"] for n in spec["layout"]["annotations"]]
    assert "saturated for 50 ms: the linear model does not hold there" in texts
    (sat,) = [n for n in spec["layout"]["annotations"] if n["text"].startswith("saturated")]
    # in the voltage plot, just above +v_max, which the clipped voltage never passes: on no data
    assert (sat["xref"], sat["yref"], sat["y"], sat["yanchor"]) == ("x2 domain", "y2", FRAME.v_max, "bottom")
    assert np.max(v) <= FRAME.v_max
    assert "ε_pos (linear) = 0.1 rad" in texts
    stale = valid(figures.step_response_spec(
        figures.StepPlot(FRAME, T, FIRST_ORDER, stable=True, eps_pos=None, run=run, stale=True)))
    assert trace(stale, "simulated robot (previous values)")["line"]["color"] == "#adb5bd"
    assert not any("saturated" in n["text"] for n in stale["layout"]["annotations"])


def test_an_unstable_prediction_is_cut_where_it_leaves_the_plot():
    y = 0.5 * np.exp(5 * T)                         # leaves ±4·step = ±2 at t = ln(4)/5
    spec = valid(figures.step_response_spec(figures.StepPlot(FRAME, T, y, stable=False, eps_pos=None)))
    pred = trace(spec, "linear model")
    assert np.all(np.abs(pred["y"]) <= 2.0) and pred["x"][-1] < math.log(4) / 5
    assert spec["layout"]["annotations"][0]["text"] == "linear model: UNSTABLE (Routh) — it diverges"


def test_voltage_shades_the_saturated_samples():
    sat = (T >= 0.2) & (T < 0.3)
    run = Run(T, FIRST_ORDER, np.where(sat, 12.0, 3.0), saturated=sat)
    spec = valid(figures.voltage_spec(FRAME, 0.0, run))
    np.testing.assert_array_equal(trace(spec, "v, simulated")["y"], run.v)
    rects = [s for s in spec["layout"]["shapes"] if s["type"] == "rect"]
    assert len(rects) == 1
    assert math.isclose(rects[0]["x0"], 0.2) and math.isclose(rects[0]["x1"], 0.3)   # last saturated sample + dt
    assert any(n["text"] == "saturated 100 ms of 1000 ms" for n in spec["layout"]["annotations"])


def test_tracking_error_is_the_reference_minus_the_angle():
    ref = 2.0 * T
    run = Run(T, ref - 0.01 * (1 - np.exp(-T / 0.05)), np.zeros_like(T), theta_ref=ref)
    spec = valid(figures.tracking_error_spec(1.0, run, 0.01, "ramp"))
    np.testing.assert_allclose(trace(spec, "simulated: 0.01 rad at the end")["y"], ref - run.theta, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(trace(spec, "course formula: 0.01 rad")["y"], [0.01, 0.01])


def test_pole_zero_map_of_given_transfer_functions():
    tacho = ct.tf([6.0], [1.0, 5.0, 6.0])                          # poles −2, −3
    pd = ct.tf([3.0, 6.0], [1.0, 5.0, 6.0])                        # zero −2
    spec = valid(figures.pole_zero_spec((("tacho", tacho), ("pd", pd)), -2.0))
    np.testing.assert_allclose(sorted(trace(spec, "poles, velocity feedback")["x"]), [-3.0, -2.0])
    np.testing.assert_allclose(trace(spec, "zeros, PD on the error")["x"], [-2.0])
    assert spec["layout"]["annotations"][0]["text"] == "−1/T_d = −2 rad/s"


def test_error_vs_gain_draws_the_given_curves_and_points():
    kp = np.geomspace(1.0, 100.0, 5)
    g = figures.ErrorVsGain(kp, 0.1 / kp, 0.2 / kp, rate=2.0, Kp=10.0, Kd=0.5, d0=1.5,
                            points_pos=[(10.0, 0.011)], current=(0.011, None))
    spec = valid(figures.error_vs_gain_spec(g))
    np.testing.assert_array_equal(trace(spec, "ε_pos, formula")["y"], 0.1 / kp)
    np.testing.assert_array_equal(trace(spec, "ε_vel, formula (θ̇₁ = 2 rad/s)")["y"], 0.2 / kp)
    assert list(trace(spec, "ε_pos, simulated")["y"]) == [0.011]
    assert spec["layout"]["title"]["text"] == "Steady errors against K_p (K_d = 0.5, d₀ = 1.5 N·m)"
    assert spec["layout"]["yaxis"]["type"] == "log"


def test_readout_of_given_numbers():
    r = figures.Readout(zeta_wn=(0.7, 30.0), poles=np.array([-21 + 21.4j, -21 - 21.4j]), stable=True,
                        overshoot_pct=4.6, settling_time=0.19, eps_pos=0.002, dominant_pole=None, d0=1.2)
    text = figures.readout(r)
    assert "| overshoot [%] | 4.6 | … |" in text
    assert "| settling time, 2 % [s] | 0.19 | … |" in text
    assert "Closed-loop poles: −21 + 21.4j, −21 − 21.4j rad/s." in text
    assert "d₀ = 1.2 N·m" in text
    done = figures.readout(figures.Readout(**{**r.__dict__, "sim": {"stable": True, "overshoot_pct": 5.0,
                                                                    "settling_time": 0.2, "final_error": 0.001,
                                                                    "peak_voltage": 11.0}}))
    assert "| overshoot [%] | 4.6 | 5 |" in done and "| peak voltage [V] | — | 11 |" in done


def test_bode_without_a_loop_says_so():
    spec = valid(figures.bode_spec(None, True))
    assert spec["data"] == [] and spec["layout"]["annotations"][0]["text"] == "no loop: K_p = K_d = K_i = 0"
