"""`armlab run joint-step`: the JSON a grader reads, its numbers against the course's formulas,
and the refusals (exit status 2, the allowed range, no traceback)."""
import json
import subprocess
import sys

import pytest

from app.cli import main


def run_json(capsys, *args):
    assert main(["run", "joint-step", *args, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_json_has_every_key_the_issue_names(capsys):
    out = run_json(capsys, "--robot", "pendulum")
    for key in ("Kp", "Kd", "Ki", "r", "J_eff", "B_eff", "Km", "Kb", "R", "L", "Jm", "Bm", "step", "d0"):
        assert isinstance(out["params"][key], float), key
    for key in ("final_error", "overshoot_pct", "settling_time", "rise_time", "peak_voltage", "saturated", "stable"):
        assert key in out["metrics"], key
    for key in ("poles", "zeta", "wn", "eps_pos"):
        assert key in out["prediction"], key
    assert "motor side" in out["params"]["convention"]


def test_params_follow_the_course_formulas(capsys):
    p = run_json(capsys, "--robot", "puma560", "--joint", "2")["params"]
    assert p["B_eff"] == pytest.approx(p["Bm"] + p["Kb"] * p["Km"] / p["R"], rel=1e-12)
    assert p["r"] == pytest.approx(1 / 107.815, rel=1e-12)               # r = 1/|G|, published G
    # the default Kd is the ζ = 1 value: (B_eff + Kd Km/R)² = 4 J_eff Kp Km/R
    a1 = p["B_eff"] + p["Kd"] * p["Km"] / p["R"]
    assert a1**2 == pytest.approx(4 * p["J_eff"] * p["Kp"] * p["Km"] / p["R"], rel=1e-9)


def test_puma_joint2_gravity_error_matches_eps_pos(capsys):
    """PD with tachometer on PUMA joint 2 under gravity, friction off: the simulated error at rest
    equals ε_pos = r d_0/(K_p K_m/R) (the other joints move a little, d_0 is taken at the target)."""
    out = run_json(capsys, "--robot", "puma560", "--joint", "2", "--set", "coulomb=0", "--duration", "1.5")
    p, m, pr = out["params"], out["metrics"], out["prediction"]
    eps = p["r"] * p["d0"] / (p["Kp"] * p["Km"] / p["R"])
    assert pr["eps_pos"] == pytest.approx(eps, rel=1e-9)
    assert m["stable"] is True
    assert m["final_error"] == pytest.approx(eps, rel=0.01)
    assert pr["zeta"] == pytest.approx(1.0, abs=1e-9)


def test_pid_removes_the_gravity_error(capsys):
    out = run_json(capsys, "--robot", "puma560", "--joint", "2", "--controller", "pid", "--set", "coulomb=0", "--duration", "3")
    assert out["prediction"]["eps_pos"] == 0.0
    assert abs(out["metrics"]["final_error"]) < 1e-3 * abs(out["params"]["step"])


def test_set_overrides_and_unstable_is_reported(capsys):
    """A PID whose Ki lies beyond the Routh bound (B_eff + Kd Km/R) Kp / J_eff is predicted and
    simulated unstable, and the JSON carries null rather than NaN."""
    base = run_json(capsys, "--robot", "pendulum", "--controller", "pid")["params"]
    ki_max = (base["B_eff"] + base["Kd"] * base["Km"] / base["R"]) * base["Kp"] / base["J_eff"]
    out = run_json(capsys, "--robot", "pendulum", "--controller", "pid", "--set", f"Ki={3 * ki_max}", "--duration", "3")
    assert out["params"]["Ki"] == pytest.approx(3 * ki_max)
    assert out["prediction"]["stable"] is False
    assert out["metrics"]["stable"] is False and out["metrics"]["t_unstable"] is not None


@pytest.mark.parametrize("args, needle", [
    (["--set", "Kq=1"], "unknown parameter 'Kq'; allowed: Kp, Kd"),
    (["--set", "Kp=abc"], "Kp must be a number"),
    (["--set", "Kp=-1"], "allowed 0 … 10000 V/rad"),
    (["--set", "r=0.001"], "allowed 0.005 … 1"),
    (["--set", "step=900"], "outside its limits"),
    (["--joint", "9"], "joint 9 does not exist"),
    (["--robot", "nosuch"], "unknown robot 'nosuch'; allowed:"),
])
def test_refusals_exit_2_with_the_allowed_range(args, needle):
    proc = subprocess.run([sys.executable, "-m", "app.cli", "run", "joint-step", *args, "--json"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert needle in proc.stderr
    assert "Traceback" not in proc.stderr and proc.stdout == ""


def test_ramp_error_matches_eps_vel(capsys):
    """θ* = θ̇_1 t on the pendulum under gravity: ε_vel = ((K_d K_m/R + B_eff) θ̇_1 + r d_0)/(K_p K_m/R),
    d_0 taken where the ramp ends."""
    out = run_json(capsys, "--robot", "pendulum", "--reference", "ramp", "--set", "rate=3", "--set", "coulomb=0")
    p = out["params"]
    kmr = p["Km"] / p["R"]
    eps = ((p["Kd"] * kmr + p["B_eff"]) * 3.0 + p["r"] * p["d0"]) / (p["Kp"] * kmr)
    assert out["prediction"]["eps_vel"] == pytest.approx(eps, rel=1e-9)
    assert out["metrics"]["final_error"] == pytest.approx(eps, rel=2e-3)
    assert out["metrics"]["overshoot_pct"] is None


def test_gravity_feedforward_cancels_the_gravity_error(capsys):
    plain = run_json(capsys, "--robot", "puma560", "--joint", "2", "--set", "coulomb=0")["metrics"]["final_error"]
    comp = run_json(capsys, "--robot", "puma560", "--joint", "2", "--set", "coulomb=0", "--set", "gravity_ff=1")
    assert abs(comp["metrics"]["final_error"]) < 1e-6 * abs(plain)
    assert comp["prediction"]["eps_pos"] == 0.0


def test_antiwindup_from_the_command_line(capsys):
    args = ("--robot", "pendulum", "--controller", "pid", "--set", "step=50", "--duration", "4")
    none = run_json(capsys, *args)["metrics"]
    back = run_json(capsys, *args, "--antiwindup", "backcalc")["metrics"]
    assert none["saturated"] and back["saturated"]
    assert back["overshoot_pct"] < none["overshoot_pct"] - 20
    # in 2 s the wound-up integrator is still swinging the joint: no step metrics, and it says so
    short = run_json(capsys, *args[:-2], "--duration", "2")["metrics"]
    assert short["verdict"] == "not_settled" and short["verdict_text"] == "not settled within the run"
    assert short["overshoot_pct"] is None and short["final_error"] is None and short["end_error"] is not None
    assert run_json(capsys, *args[:-2], "--duration", "2", "--antiwindup", "backcalc")["metrics"]["settled"]


def test_state_feedback_places_the_poles_asked_for(capsys):
    out = run_json(capsys, "--robot", "puma560", "--joint", "2", "--controller", "state_feedback",
                   "--set", "wn_des=60", "--set", "zeta_des=0.7", "--set", "coulomb=0")
    assert out["prediction"]["zeta"] == pytest.approx(0.7, rel=1e-9)
    assert out["prediction"]["wn"] == pytest.approx(60.0, rel=1e-9)
    # K₁ = ω_n² J_eff R/K_m, K₂ = (2ζω_n J_eff − B_eff) R/K_m on the reduced model
    p = out["params"]
    assert p["Kp"] == pytest.approx(60.0**2 * p["J_eff"] * p["R"] / p["Km"], rel=1e-9)
    assert p["Kd"] == pytest.approx((2 * 0.7 * 60.0 * p["J_eff"] - p["B_eff"]) * p["R"] / p["Km"], rel=1e-9)
    assert out["metrics"]["final_error"] == pytest.approx(out["prediction"]["eps_pos"], rel=0.01)


def test_lqr_gain_has_its_closed_form(capsys):
    """For x = [θ, θ̇], Q = diag(q, 0), R = ρ on the type-1 joint: K₁ = √(q/ρ)."""
    out = run_json(capsys, "--robot", "pendulum", "--controller", "lqr", "--set", "Q_theta=400", "--set", "R_u=0.25")
    assert out["params"]["Kp"] == pytest.approx((400 / 0.25) ** 0.5, rel=1e-9)
    assert out["metrics"]["stable"] is True


def test_observer_based_loop_reaches_the_target(capsys):
    out = run_json(capsys, "--robot", "pendulum", "--controller", "observer", "--set", "wn_des=80", "--set", "coulomb=0")
    m, p = out["metrics"], out["params"]
    assert m["stable"] is True
    # gravity is not in the observer's model: the error stays within a few ε_pos of the target
    assert abs(m["final_error"]) < 0.05 * abs(p["step"])


@pytest.mark.parametrize("controller", ["tacho", "pid", "state_feedback", "observer"])
def test_rest_state_is_an_equilibrium_of_the_simulated_robot(controller):
    """The arm starts where its loops hold it against gravity: held there, it does not move."""
    import numpy as np

    from app.experiments import joint_step
    from app.physics.simulator import Simulator
    from app.references import Step

    exp, loops = joint_step.resolve(joint_step.load("puma560", joint=1, controller=controller, coulomb=0.0))
    q0 = exp.robot.q_home()
    ctrl = joint_step.make_joint_controller(exp, loops)
    q, i, preload = joint_step.rest_state(exp, loops, q0, ctrl)
    joint_step.preload_controller(ctrl, preload)
    res = Simulator(exp.robot, "voltage", dt=1e-3).run(ctrl, Step(q0, q0), 1.0, q0=q, i0=i)
    assert np.max(np.abs(res.q - q)) < 1e-9
    if controller == "observer":       # the estimate stays where it started, off the true state
        assert np.max(np.abs(ctrl.estimate - preload)) < 1e-9
        theta = q / np.array([a.r for a in exp.robot.actuators])
        assert np.max(np.abs(preload - np.stack([theta, 0 * theta], axis=1))) > 1e-3   # the unmodelled load
    if controller == "pid":
        assert np.max(np.abs(q - q0)) == 0.0        # the integrator holds the load: no sag
    else:
        assert np.max(np.abs(q - q0)) > 1e-4        # the gravity sag, the course's ε_pos
