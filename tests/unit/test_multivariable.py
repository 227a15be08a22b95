"""The multivariable laws of course I.4.2–I.4.3 (app.control.multivariable) against their theory:
feedback linearization with the exact model gives each joint ë + 2ζω_n ė + ω_n² e = 0; with a
payload the model ignores it rests where D̂(q) K_p e = g(q) − ĝ(q); sliding mode stays within its
boundary layer's bound φ/Λ once in the layer, chatters with sign(s), and tracks better than
feedback linearization under the payload; joint-track's chattering metrics against direct counts."""
from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from app.control.multivariable import FeedbackLinearization, RigidModel, SlidingMode
from app.experiments.joint_track import load, motion, resolve, run_job
from app.experiments.joint_track.chattering import control_metrics, reach_index, surface
from app.physics.robot import load_robot
from app.physics.simulator import Simulator
from app.references import Quintic

PLANAR = load_robot("planar2r")
HOME = PLANAR.poses["home"]


def _hold(law, e0, T=1.0, robot=PLANAR, payload=0.0):
    """Run `law` holding HOME from HOME − e0 (no Coulomb friction)."""
    sim = Simulator(robot.variant(payload), mode="torque", dt=1e-3, coulomb=0)
    return sim.run(law, Quintic(HOME, HOME, T=0.1), T, q0=HOME - e0)


def test_reference_torque_is_the_matrix_form():
    """D̂ q̈_r + Ĉ(q, q̇) q̇_r + ĝ + B̂ q̇_r by three rnea calls = crba, computeCoriolisMatrix, gravity."""
    arm = RigidModel(load_robot("puma560"))
    rng = np.random.default_rng(3)
    for _ in range(5):
        q, qd, qd_r, qdd_r = (rng.normal(size=6) for _ in range(4))
        M = pin.crba(arm.model, arm.data, q)
        M = np.triu(M) + np.triu(M, 1).T
        C = pin.computeCoriolisMatrix(arm.model, arm.data, q, qd)
        g = pin.computeGeneralizedGravity(arm.model, arm.data, q)
        expected = M @ qdd_r + C @ qd_r + g + arm.b * qd_r
        assert np.allclose(arm.reference_torque(q, qd, qd_r, qdd_r), expected, rtol=1e-10, atol=1e-10)
        # the armature (J_m/r²) is on D̂'s diagonal
        assert np.allclose(np.diag(M) - np.diag(load_robot("puma560").mass_matrix(q)),
                           [a.armature for a in load_robot("puma560").actuators])


@pytest.mark.parametrize("zeta", [1.0, 0.5])
def test_feedback_linearization_exact_model_is_the_second_order_prediction(zeta):
    """e(t) of each joint from e(0) = e0, ė(0) = 0: e0 (1 + ωt) e^{−ωt} for ζ = 1, the damped
    cosine for ζ < 1 — within 2 % of e0 (the 1 ms sampling costs 0.6–0.8 %), joints uncoupled."""
    wn, e0 = 20.0, np.array([0.05, -0.03])
    res = _hold(FeedbackLinearization(1e-3, PLANAR.variant(), wn, zeta), e0)
    t = res.t
    if zeta == 1.0:
        shape = (1 + wn * t) * np.exp(-wn * t)
    else:
        wd = wn * np.sqrt(1 - zeta**2)
        shape = np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta * wn / wd * np.sin(wd * t))
    assert np.all(np.abs(res.error - np.outer(shape, e0)) <= 0.02 * np.abs(e0))


def test_feedback_linearization_with_a_payload_rests_at_the_fixed_point():
    """The arm heavier than the model: at rest D̂(q) ω_n² e = g(q) − ĝ(q), at the q it rests at."""
    wn = 20.0
    res = _hold(FeedbackLinearization(1e-3, PLANAR.variant(), wn, 1.0), np.zeros(2), T=2.0, payload=1.0)
    q = res.q[-1]
    arm, own = PLANAR.variant(1.0), PLANAR.variant()
    D_hat = own.mass_matrix(q) + np.diag([a.armature for a in own.actuators])
    predicted = np.linalg.solve(D_hat * wn**2, arm.gravity(q) - own.gravity(q))
    assert np.allclose(res.error[-1], predicted, rtol=0.01)
    assert abs(predicted[1]) > 0.03          # a real error: 1 kg at the tip, joint 2


def test_sliding_mode_stays_within_the_layer_bound():
    """Once |s| ≤ φ for good, |e(t)| ≤ φ/Λ + |e(t₀)| e^{−Λ(t − t₀)} (ė + Λe = s): 5 % slack for the
    sampling. The arm starts well outside the layer, with a payload the model ignores."""
    lam, phi = 20.0, 0.1
    law = SlidingMode(1e-3, PLANAR.variant(), lam, (60.0, 10.0), phi)
    res = _hold(law, np.array([0.1, -0.08]), T=1.5, payload=0.5)
    ref = Quintic(HOME, HOME, T=0.1)
    s = surface(res, ref, np.full(2, lam))
    reach = reach_index(s, np.full(2, phi))
    assert np.abs(s[0]).min() > phi                      # it starts outside the layer
    for k, i in enumerate(reach):
        assert i is not None and res.t[i] < 0.5          # reached, and kept
        dt = res.t[i:] - res.t[i]
        bound = phi / lam + abs(res.error[i, k]) * np.exp(-lam * dt)
        assert np.all(np.abs(res.error[i:, k]) <= 1.05 * bound)
    assert np.max(np.abs(res.error[-1])) > 0.1 * phi / lam   # the payload does use the layer


def test_sign_chatters_and_the_layer_does_not():
    """sign(s) turns the command back at most samples; sat(s/φ) a few times per second; both are
    reported stable (chattering is no instability)."""
    def run(phi):
        exp, loops = resolve(load("planar2r", controller="sliding-mode", mode="torque", phi=phi, payload=1.0,
                                  coulomb=0))
        return run_job(exp, loops)[1]
    sign, layer = run(0.0), run(0.1)
    assert sign["stable"] and layer["stable"]
    assert min(sign["sign_changes"]) > 200 and max(layer["sign_changes"]) < 20
    assert min(np.array(sign["control_tv"]) / np.array(layer["control_tv"])) > 100


def test_sliding_mode_tracks_better_than_feedback_linearization_under_a_payload():
    """The payload that spoils feedback linearization (1 kg the model ignores): sliding mode with
    its default parameters (K from the reaching condition) errs several times less, per joint."""
    def worst(controller):
        exp, loops = resolve(load("planar2r", controller=controller, mode="torque", payload=1.0))
        return np.array(run_job(exp, loops)[1]["max_error"])
    fl, sm = worst("feedback-linearization"), worst("sliding-mode")
    assert np.all(sm * 4 < fl)
    assert fl[1] > 0.05                       # the payload does spoil feedback linearization


def test_switching_gain_default_meets_the_reaching_condition_without_a_payload():
    exp, loops = resolve(load("planar2r", controller="sliding-mode", mode="torque"))
    m = run_job(exp, loops)[1]
    assert np.all(np.array(exp.K) >= np.array(m["K_needed"]))
    assert np.max(m["model_error"]) < 1e-6 + max(exp.coulomb * max(abs(c) for c in a.link_coulomb)
                                                  for a in PLANAR.actuators)


def test_a_switching_gain_below_what_is_needed_loses_the_surface_without_crashing():
    exp, loops = resolve(load("planar2r", controller="sliding-mode", mode="torque", payload=2.0, K=(40.0, 2.0)))
    res, m, _ = run_job(exp, loops)
    assert np.all(np.isfinite(res.q)) and m["max_error"][1] > 10 * m["max_error"][0]


def test_control_metrics_count_turns_and_variation():
    """A synthetic command: joint 1 a triangle wave turning 4 times in 2 s, joint 2 constant."""
    class Exp:
        period, dt = 1e-3, 1e-3

    class Res:
        t = np.arange(2001) * 1e-3
        tri = np.abs(((t * 2.5) % 2) - 1)            # period 0.8 s: turns at 0.4, 0.8, 1.2, 1.6 s
        u = np.column_stack([tri, np.full_like(t, 3.0)])
    m = control_metrics(Res, Exp)
    assert m["sign_changes"] == [pytest.approx(2.0), 0.0]      # 4 turns in 2 s
    assert m["control_tv"][0] == pytest.approx(np.sum(np.abs(np.diff(Res.tri))) / 2.0)
    assert m["control_tv"][1] == 0.0


def test_error_envelope_is_the_largest_error_of_each_second():
    exp, loops = resolve(load("planar2r", controller="feedback-linearization", mode="torque", payload=1.0,
                              duration=1.5))
    res, m, _ = run_job(exp, loops)
    env = np.array(m["error_envelope"])
    assert env.shape == (3, 2)                 # 2.5 s: seconds 0–1, 1–2, 2–2.5
    e = np.abs(res.error)
    assert np.allclose(env[0], e[res.t < 1 - 1e-9].max(axis=0))
    assert np.allclose(env[2], e[res.t >= 2 - 1e-9].max(axis=0))
    assert np.allclose(env.max(axis=0), m["max_error"])


def test_the_run_starts_at_the_laws_own_rest():
    """With a payload, feedback linearization and sliding mode rest off q*: the run starts there, so
    an arm told to stay (a quintic to where it is) does not move."""
    for controller in ("feedback-linearization", "sliding-mode"):
        exp, loops = resolve(load("planar2r", controller=controller, mode="torque", payload=1.0, coulomb=0,
                                  q_to="home"))
        res = run_job(exp, loops)[0]
        assert np.max(np.abs(res.qd)) < 1e-9
        assert np.max(np.abs(res.q[0] - motion(exp)[0].sample(0.0)[0])) > 1e-4
