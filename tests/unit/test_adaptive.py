"""Course I.4.4: the regressor (against rnea and D, C, g computed apart), its base parameters
(against a hand derivation for the planar 2R, and the rank of stacked regressors), and the
adaptive laws on the simulated planar 2R: Slotine–Li and RLS + computed torque, under a
persistently exciting reference and under a poor one, and gain scheduling of the PD in volts.
Tolerances are stated where used, set from measured values with a margin."""
from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from app.control.adaptive import GainScheduledPD, RLSComputedTorque, SlotineLi, excitation
from app.control.regressor import Regressor, base_parameters, parameter_vector
from app.analysis.joint_loop import JointLoop, zeta_wn
from app.physics.law import ControlSample
from app.physics.robot import load_robot
from app.physics.simulator import Simulator
from app.references import Quintic, Sine, Step, SumOfSines

PLANAR = load_robot("planar2r")
PUMA = load_robot("puma560")
T = 1e-3


def random_state(robot, rng):
    lo, hi = robot.q_lower, robot.q_upper
    return lo + (hi - lo) * rng.random(robot.nq), *rng.standard_normal((3, robot.nq))


def rel_err(a, b):
    return np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300)


# --- the regressor ---------------------------------------------------------------------------
@pytest.mark.parametrize("robot", [PLANAR, PUMA], ids=["planar2r", "puma560"])
@pytest.mark.parametrize("friction", [True, False])
def test_regressor_times_parameters_is_the_inverse_dynamics(robot, friction):
    reg = Regressor(robot, friction)
    pi = reg.parameters()
    Ia = np.array([a.armature for a in robot.actuators])
    Fv = np.array([a.link_viscous for a in robot.actuators]) if friction else 0.0
    data = robot.model.createData()
    rng = np.random.default_rng(1)
    for _ in range(20):
        q, qd, qdd, _ = random_state(robot, rng)
        tau = pin.rnea(robot.model, data, q, qd, qdd) + Ia * qdd + Fv * qd
        assert rel_err(reg(q, qd, qdd) @ pi, tau) < 1e-9


@pytest.mark.parametrize("robot", [PLANAR, PUMA], ids=["planar2r", "puma560"])
def test_slotine_li_regressor_is_d_qddr_plus_c_qdr_plus_g(robot):
    reg = Regressor(robot)
    pi = reg.parameters()
    Ia = np.array([a.armature for a in robot.actuators])
    Fv = np.array([a.link_viscous for a in robot.actuators])
    model, data = robot.model, robot.model.createData()
    rng = np.random.default_rng(2)
    for _ in range(20):
        q, qd, qd_r, qdd_r = random_state(robot, rng)
        D = pin.crba(model, data, q)
        D = np.triu(D) + np.triu(D, 1).T
        C = pin.computeCoriolisMatrix(model, data, q, qd).copy()
        g = pin.computeGeneralizedGravity(model, data, q)
        expected = D @ qdd_r + C @ qd_r + g + Ia * qdd_r + Fv * qd_r
        assert rel_err(reg.slotine_li(q, qd, qd_r, qdd_r) @ pi, expected) < 1e-9


def test_parameter_names_and_the_variant_scale_the_links_only():
    reg = Regressor(PLANAR)
    assert reg.names[:4] == ("m1", "m1·cx1", "m1·cy1", "m1·cz1") and reg.names[10] == "m2"
    assert reg.names[20:] == ("Ia1", "Ia2", "Fv1", "Fv2")
    half = parameter_vector(PLANAR.variant(mass_scale=0.5))
    assert np.allclose(half[:20], 0.5 * reg.parameters()[:20], rtol=1e-12)
    assert np.array_equal(half[20:], reg.parameters()[20:])


# --- base parameters -------------------------------------------------------------------------
def test_planar2r_base_parameters_match_the_hand_derivation():
    """Links: l1 = 0.5 m, COM at mid-length, m = (3, 2) kg, I about the COM (x) = (0.06296875,
    0.0268667); joints about x, motion in y–z. Only the y, z first moments and I_xx act; the
    elbow's mass regroups onto link 1 as l1 m2 (first moment) and l1² m2 (inertia), and the
    shoulder's rotor inertia adds to I_xx1."""
    reg = Regressor(PLANAR)
    base = base_parameters(reg)
    assert base.names == ("m1·cy1 + 0.5·m2", "m1·cz1", "Ixx1 + 0.25·m2 + Ia1", "m2·cy2", "m2·cz2",
                          "Ixx2", "Ia2", "Fv1", "Fv2")
    Ia = [a.armature for a in PLANAR.actuators]
    Fv = [a.link_viscous for a in PLANAR.actuators]
    hand = [3 * 0.25 + 0.5 * 2, 0.0, 0.06296875 + 3 * 0.25**2 + 0.5**2 * 2 + Ia[0], 2 * 0.2, 0.0,
            0.026866666666666674 + 2 * 0.2**2, Ia[1], Fv[0], Fv[1]]
    assert np.allclose(base.of(reg.parameters()), hand, rtol=1e-12, atol=1e-15)
    assert base_parameters(Regressor(PLANAR, friction=False)).columns.size == 7


@pytest.mark.parametrize("robot, count", [(PLANAR, 9), (PUMA, 47)], ids=["planar2r", "puma560"])
def test_base_regressor_reproduces_the_torque_and_is_maximal(robot, count):
    """At fresh random states Y_b β = Y π (1e-9 relative), and the kept columns are as many as the
    rank of 300 stacked regressors (an SVD with a clear gap, independent of the Gram–Schmidt)."""
    reg = Regressor(robot)
    base = base_parameters(reg)
    assert base.columns.size == count
    pi, beta = reg.parameters(), base.of(reg.parameters())
    assert np.allclose(base.E @ pi, beta, rtol=1e-12, atol=1e-12)
    rng = np.random.default_rng(7)
    W = []
    for _ in range(300):
        q, qd, qdd, _ = random_state(robot, rng)
        Y = reg(q, qd, qdd)
        assert rel_err(base.select(Y) @ beta, Y @ pi) < 1e-9
        W.append(Y)
    W = np.vstack(W)
    Wn = W / np.maximum(np.linalg.norm(W, axis=0), 1e-300)          # unit columns
    s = np.linalg.svd(Wn, compute_uv=False)
    assert np.sum(s > 1e-8 * s[0]) == count and s[count] < 1e-12 * s[0]
    sb = np.linalg.svd(base.select(Wn), compute_uv=False)
    assert sb[-1] > 1e-3 * sb[0]                                       # the kept columns: well apart


# --- the adaptive laws on the simulated planar 2R ------------------------------------------------
Q0 = PLANAR.q_home()
EXCITING = SumOfSines(Q0, [((0.5, 0.6), (0.3, 0.5)), ((0.3, 0.3), (0.9, 1.3))])
POOR = Sine(Q0, amplitude=(0.0, 0.3), frequency=0.2)      # one slow sine, joint 2 only
ESTIMATE = PLANAR.variant(mass_scale=0.5)                  # the links' masses and inertias halved
KD = np.array([20.0, 5.0])


def run(law, reference, duration):
    q0, qd0, _ = reference.sample(0.0)
    res = Simulator(PLANAR, mode="torque", dt=T, coulomb=0).run(law, reference, duration, q0=q0, qd0=qd0)
    assert res.stable
    e = np.max(np.abs(res.error), axis=1)
    per_second = np.array([e[(res.t >= k) & (res.t < k + 1)].max() for k in range(int(duration))])
    return res, per_second


def estimate_error(law):
    """|â − β| at the end over |â₀ − β| (β: the simulated arm's base parameters)."""
    beta = law.true_parameters(PLANAR)
    _, A = law.history
    return np.linalg.norm(A[-1] - beta) / np.linalg.norm(law.a0 - beta), A[-1] - beta


@pytest.fixture(scope="module")
def gamma():
    """Γ = M⁻¹ of the exciting reference: each direction of ã at about 1/s."""
    return np.linalg.inv(excitation(ESTIMATE, EXCITING, 10.0, KD=KD))


def slotine_li(gamma):
    return SlotineLi(ESTIMATE, T, Lambda=10.0, KD=KD, Gamma=gamma)


def test_slotine_li_under_an_exciting_reference_tracks_and_identifies(gamma):
    """Measured: max |e| 0.020 rad in the first second, 0.0010 in the eighth (×20); |â − β| from
    0.97 to 0.018 (1.9 %), every base parameter within 5 % (or 0.003 absolute). The fixed
    model (Γ = 0) stays at 0.03–0.06 rad per second."""
    law = slotine_li(gamma)
    _, per_s = run(law, EXCITING, 8.0)
    assert per_s[-1] < per_s[0] / 8
    ratio, err = estimate_error(law)
    assert ratio < 0.06
    beta = law.true_parameters(PLANAR)
    assert np.all(np.abs(err) < 0.1 * np.abs(beta) + 0.003)
    t, A = law.history
    assert A.shape == (8001, 9) and t[1] == pytest.approx(T)
    _, fixed = run(slotine_li(0.0), EXCITING, 8.0)
    assert fixed[-1] > 10 * per_s[-1]


def test_slotine_li_under_a_poor_reference_tracks_but_does_not_identify(gamma):
    """Joint 1 held, joint 2 on one slow sine: the error falls (0.028 → 0.0005 rad, measured)
    while â barely moves toward β (|â − β| at 84 % of the start): the estimate makes the torque
    right along this motion only. Joint 1's gravity is seen at one angle, so m1·cy1' and m1·cz1
    stay mixed (m1·cz1 off by 0.3)."""
    law = slotine_li(gamma)
    _, per_s = run(law, POOR, 6.0)
    assert per_s[-1] < per_s[0] / 10
    ratio, err = estimate_error(law)
    assert ratio > 0.5
    assert abs(err[law.names.index("m1·cz1")]) > 0.1


def rls(P0=1.0, forgetting=1.0):
    return RLSComputedTorque(ESTIMATE, T, Kp=100.0, Kd=20.0, P0=P0, forgetting=forgetting)


@pytest.mark.parametrize("forgetting, rel, atol", [(1.0, 0.03, 2e-3), (0.995, 0.08, 0.01)])
def test_rls_identifies_under_an_exciting_reference(forgetting, rel, atol):
    """Measured after 3 s: |â − β| at 0.7 % of the start with λ = 1, every base parameter within
    1.4 % or 1 mN·m·s (Fv2, the smallest, the worst; the residue is the O(T) mismatch of the
    difference quotient against the simulator's time step); with λ = 0.995 (a memory of about
    0.2 s) 1 %, within 5 % (Ia2) or 8 mN·m (m1·cz1). Computed torque with the identified model
    tracks to 1.8 mrad; with the fixed halved model (P0 = 0: no update) 0.13–0.22 rad."""
    law = rls(forgetting=forgetting)
    _, per_s = run(law, EXCITING, 3.0)
    ratio, err = estimate_error(law)
    assert ratio < 0.03
    beta = law.true_parameters(PLANAR)
    assert np.all(np.abs(err) < rel * np.abs(beta) + atol)
    _, fixed = run(rls(P0=0.0), EXCITING, 3.0)
    assert per_s[-1] < fixed[-1] / 20


def test_rls_under_a_poor_reference_leaves_joint_1s_gravity_mixed():
    """Joint 1 at one angle: only one combination of m1·cy1' and m1·cz1 is seen, so both stay
    wrong (measured errors −0.43 and −0.43, of 1.75 and 0; |â − β| at 63 % of the start), the
    others come within 0.013; tracking is good all the same (3e-5 rad after the first second)."""
    law = rls()
    _, per_s = run(law, POOR, 3.0)
    ratio, err = estimate_error(law)
    assert ratio > 0.3
    assert abs(err[law.names.index("m1·cz1")]) > 0.2
    assert per_s[-1] < 1e-3


def test_the_estimate_moves_in_commit_only_and_torque_mode_is_required(gamma):
    law = slotine_li(gamma)
    law.reset(2)
    s = ControlSample("torque", np.array([a.r for a in PLANAR.actuators]))
    s.q, s.qd = Q0.copy(), np.zeros(2)
    s.q_ref, s.qd_ref, s.qdd_ref = Q0 + 0.1, np.ones(2), np.ones(2)
    u1 = law.output_sample(s)
    assert np.array_equal(law.output_sample(s), u1) and np.array_equal(law.estimate, law.a0)
    law.commit(u1)
    assert not np.array_equal(law.estimate, law.a0)
    s.mode = "voltage"
    for bad in (law, rls()):
        with pytest.raises(ValueError, match="torque mode"):
            bad.output_sample(s)


# --- gain scheduling, voltage mode ------------------------------------------------------------
WN, ZETA = 20.0, 0.7


def test_scheduled_gains_hold_wn_and_zeta_along_the_motion():
    """Joint 2 folds from 0 to −2.6 rad (J_eff1 from 7.0e-4 to 4.1e-4 kg m²) while both joints run the
    PD: at every 50th sample, the reduced loop of joint 1 with the gains used there and the arm's
    J_eff(q) has (ζ, ω_n) = (0.7, 20) by app.analysis.joint_loop (1e-9); the worst-case fixed gains
    give ω_n from 20 up to 20·√(J_worst/J_eff) = 26."""
    q0, q1 = np.array([np.pi / 4, 0.0]), np.array([np.pi / 4, -2.6])
    ref = Quintic(q0, q1, 1.5)
    act = PLANAR.actuators[0]
    wn = {}
    for schedule in (True, False):
        law = GainScheduledPD(PLANAR, T, wn=WN, zeta=ZETA, schedule=schedule)
        res = Simulator(PLANAR, mode="voltage", dt=T, coulomb=0).run(law, ref, 1.5, q0=q0)
        rows = []
        for q in res.q[::50]:
            Kp, Kd = law.gains(q)
            rows.append(zeta_wn(JointLoop(act, PLANAR.j_eff(0, q), Kp[0], Kd[0], structure="tacho")))
        wn[schedule] = np.array(rows)
    assert np.allclose(wn[True], [ZETA, WN], rtol=1e-9)
    J = PLANAR.j_eff_range(0)
    assert wn[False][:, 1].min() == pytest.approx(WN, rel=1e-3)          # q2 = 0 is the worst pose
    assert wn[False][:, 1].max() > 1.25 * WN
    assert wn[False][:, 1].max() < WN * math.sqrt(J.worst / J.min) * 1.001


def fitted_wn_zeta(law, q2, A=0.02, duration=0.6):
    """(ω_n, ζ) of joint 1's simulated step response, by least squares on q̈ = −a1 q̇ − a0 (q − q*)
    (gravity held by the simulator's feedforward g(q), joint 2 by its own PD)."""
    q0 = np.array([np.pi / 4, q2])
    q1 = q0 + np.array([A, 0.0])
    res = Simulator(PLANAR, mode="voltage", dt=T, coulomb=0).run(
        law, Step(q0, q1), duration, q0=q0, feedforward=lambda t, q, qd, q_ref: PLANAR.gravity(q))
    qdd = np.diff(res.qd[:, 0]) / T
    X = np.column_stack([res.qd[1:, 0], res.q[1:, 0] - q1[0]])[20:]
    a1, a0 = -np.linalg.lstsq(X, qdd[20:], rcond=None)[0]
    return math.sqrt(a0), a1 / (2 * math.sqrt(a0))


def test_scheduled_pd_responds_alike_at_every_pose_fixed_gains_do_not():
    """Measured ω_n of the simulated arm (design 20 rad/s): scheduled 18.8, 20.4, 20.2 at q2 = 0,
    −1.5, −2.6 (within 10 %: the coupling with joint 2 and L/R are outside the reduced model);
    fixed worst-case gains 18.8, 23.5, 27.9 (predicted 20·√(J_worst/J_eff) = 26.3 at −2.6)."""
    sched = [fitted_wn_zeta(GainScheduledPD(PLANAR, T, wn=WN, zeta=ZETA), q2) for q2 in (0.0, -1.5, -2.6)]
    fixed = fitted_wn_zeta(GainScheduledPD(PLANAR, T, wn=WN, zeta=ZETA, schedule=False), -2.6)
    assert all(abs(w - WN) < 0.1 * WN and abs(z - ZETA) < 0.1 for w, z in sched)
    assert fixed[0] > 1.25 * WN and fixed[1] > ZETA + 0.15


def test_gain_scheduled_pd_is_refused_in_torque_mode():
    law = GainScheduledPD(PLANAR, T, wn=WN, zeta=ZETA)
    s = ControlSample("torque", np.ones(2))
    with pytest.raises(ValueError, match="voltage mode"):
        law.output_sample(s)


def test_the_laws_on_the_puma_with_its_links_halved_in_the_model():
    """The 6-joint arm (47 base parameters) about qn, one sine per joint (0.3 rad, 0.3 … 0.8 Hz), 4 s.
    Measured max |e| in the fourth second: Slotine–Li (Λ = 10, K_D = 20, Γ = 0.5) 0.0098 rad
    against 0.055 with Γ = 0 (×5.6); RLS + computed torque 0.0012 rad, its estimate only part of
    the way (|â − β| at 58 % of the start: six sines do not excite 47 parameters)."""
    puma_est = PUMA.variant(mass_scale=0.5)
    ref = Sine(PUMA.poses["qn"], amplitude=0.3, frequency=np.array([0.3, 0.4, 0.5, 0.6, 0.7, 0.8]))
    q0, qd0, _ = ref.sample(0.0)
    sim = Simulator(PUMA, mode="torque", dt=T, coulomb=0)

    def last_second(law):
        res = sim.run(law, ref, 4.0, q0=q0, qd0=qd0)
        assert res.stable
        return np.abs(res.error[res.t >= 3.0]).max()

    sl = [last_second(SlotineLi(puma_est, T, Lambda=10.0, KD=20.0, Gamma=G)) for G in (0.5, 0.0)]
    assert sl[0] < sl[1] / 3
    law = RLSComputedTorque(puma_est, T, Kp=100.0, Kd=20.0, P0=1.0)
    assert last_second(law) < 3e-3
    beta = law.true_parameters(PUMA)
    assert 0.2 < np.linalg.norm(law.estimate - beta) / np.linalg.norm(law.a0 - beta) < 0.9
