"""The observer-based law of joint-step (controller "observer"): u = N θ* − K x̂, x̂ from a
discrete Luenberger observer per joint, whose model is the experiment's `observer_model`:

    reduced            J_eff θ̈ + B_eff θ̇ = (K_m/R) v               x = [θ, θ̇]
    reduced+gravity    the same, − r g(q) from the measured q a known input
    full+gravity       J_eff θ̈ = −B_m θ̇ + K_m i − r g(q),  L di/dt = v − R i − K_b θ̇,  x = [θ, θ̇, i]

K = [K₁, K₂] (0 on the current) and the observer poles obs_factor × the closed-loop poles of
the loop the model describes (the full model's three for full+gravity).
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from app.analysis import linear
from app.control import ObserverBasedFeedback
from app.control.state_space import design_observer, joint_state_space, joint_state_space_with_current
from app.experiments.joint_step.spec import JointStep


def knows_load(exp: JointStep) -> bool:
    return exp.observer_model != "reduced"


def _model(lp: linear.JointLoop, full: bool):
    """(the observer's model, the column of the link-side load torque d: θ̈ gets −r d/J_eff)."""
    act, J = lp.actuator, lp.J_eff
    if full:
        return joint_state_space_with_current(act, J), np.array([0.0, -act.r / J, 0.0])
    return joint_state_space(J, act.B_eff, act.Km / act.R), np.array([0.0, -act.r / J])


def observer_poles(lp: linear.JointLoop, factor: float, full: bool) -> np.ndarray:
    """factor × the closed-loop poles of K on the model (a double pole split by 5 %)."""
    poles = factor * linear.closed_loop_poles(replace(lp, model="full") if full else lp)
    if len(set(np.round(poles, 9))) < len(poles):
        poles = poles * np.linspace(1.0, 1.05, len(poles))
    return poles


def make_observer_feedback(exp: JointStep, loops: list[linear.JointLoop]) -> ObserverBasedFeedback:
    full = exp.observer_model == "full+gravity"
    observers = []
    for lp in loops:
        sys, E = _model(lp, full)
        observers.append(design_observer(sys, exp.period, observer_poles(lp, exp.obs_factor, full),
                                         E if knows_load(exp) else None))
    K = np.array([[lp.Kp, lp.Kd] + ([0.0] if full else []) for lp in loops])
    N = K[:, 0]  # the joint is type 1: N = K₁ gives no step error
    known = None
    if knows_load(exp):
        robot = exp.robot
        r = np.array([a.r for a in robot.actuators])
        # the load the loop fights: none when a gravity feedforward already cancels it
        known = (lambda y: np.zeros_like(y)) if exp.gravity_ff else (lambda y: robot.gravity(r * np.asarray(y)))
    return ObserverBasedFeedback(exp.period, K, N, observers, known_input=known)


def rest_estimate(exp: JointStep, q: np.ndarray, i: np.ndarray) -> np.ndarray:
    """The estimate of an observer that knows the load, at rest at (q, i): the true state
    (θ, 0[, i]), a fixed point of its update since its model then holds at rest."""
    theta = q / np.array([a.r for a in exp.robot.actuators])
    cols = [theta, np.zeros_like(theta)] + ([i] if exp.observer_model == "full+gravity" else [])
    return np.stack(cols, axis=-1)
