"""One run of joint-step as `armlab run` prints it: params, simulated metrics, prediction."""
from __future__ import annotations

from dataclasses import dataclass

from app.analysis import linear
from app.experiments.joint_step.analysis import _metrics_horizon, _predicted_metrics, reference_response
from app.experiments.joint_step.design import end_load, prefilter_time, resolve
from app.experiments.joint_step.simulate import metrics, simulate
from app.experiments.joint_step.spec import STATE_SPACE, JointStep
from app.physics.simulator import SimResult


@dataclass(frozen=True)
class JointStepResult:
    """Everything one run of the experiment produced: the resolved experiment, the loop of the
    stepped joint (linear model), the simulation (t = 0 at the step) and the numbers."""

    exp: JointStep
    loop: linear.JointLoop
    sim: SimResult
    q_before: float
    d0: float
    params: dict
    metrics: dict
    prediction: dict

    def to_dict(self) -> dict:
        return {"params": self.params, "metrics": self.metrics, "prediction": self.prediction}


def run_joint_step(exp: JointStep) -> JointStepResult:
    """Resolve the defaults, simulate the robot, predict with the linear model."""
    exp, loops = resolve(exp)
    k = exp.joint
    act = exp.robot.actuators[k]
    d0, d_loop = end_load(exp)
    res, q_before = simulate(exp, loops)
    loop = loops[k]
    params = {
        "robot": exp.robot.name, "joint": k + 1, "controller": exp.controller,
        "convention": "motor side: θ = θ_m = q/r; gains in V/rad, V·s/rad, V/(rad·s); angles and errors in motor rad",
        "Kp": loop.Kp, "Kd": loop.Kd, "Ki": loop.Ki, "r": act.r, "J_eff": loop.J_eff, "B_eff": act.B_eff,
        "Km": act.Km, "Kb": act.Kb, "R": act.R, "L": act.L, "Jm": act.Jm, "Bm": act.Bm,
        "step": exp.step, "step_link_rad": act.r * exp.step, "d0": d0, "v_max": act.v_max,
        "duration": exp.duration, "period": exp.period, "dt": exp.dt, "coulomb": exp.coulomb,
        "stiction": exp.stiction, "reference": exp.reference,
    }
    for name in ("rate", "T_move", "tau", "antiwindup", "prefilter", "noise", "d_ext", "gravity_ff") + \
            (("wn_des", "zeta_des", "obs_factor", "observer_model", "Q_theta", "Q_omega", "R_u")
             if exp.controller in STATE_SPACE else ()):
        params[name] = getattr(exp, name)
    prediction = linear.prediction(loop, d0=d_loop, step=exp.step)
    if prefilter_time(exp) > 0 and prediction["stable"]:     # the step through the prefilter
        m = _predicted_metrics(loop, exp.step, _metrics_horizon(linear.closed_loop_poles(loop), exp.duration),
                               reference_response(exp, loop))
        prediction.update(overshoot_pct=m.overshoot_pct, settling_time=m.settling_time, rise_time=m.rise_time)
    if exp.reference == "ramp":
        prediction["eps_vel"] = linear.eps_vel(loop, d_loop, exp.rate)
    return JointStepResult(exp, loop, res, q_before, d0, params, metrics(exp, res, q_before), prediction)
