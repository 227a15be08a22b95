"""Linear analysis of one joint's loop against the course's formulas (I.2.2–I.2.3) and
against independent computations (block algebra with ct.feedback, time responses, Routh by hand)."""
import dataclasses
import math
from dataclasses import replace

import control as ct
import numpy as np
import pytest

from app.analysis.linear import (
    JointLoop,
    axis_crossings,
    bode_data,
    characteristic_polynomial,
    closed_loop_disturbance,
    closed_loop_poles,
    closed_loop_reference,
    critical_gain,
    damping,
    eps_pos,
    eps_vel,
    kd_for_critical_damping,
    kp_for_critical_damping,
    open_loop,
    plant,
    plant_disturbance,
    prediction,
    reduction_check,
    root_locus,
    root_locus_kd,
    root_locus_kp,
    routh,
    routh_array,
    step_metrics,
    zero_of_pd,
    zeta_wn,
)
from app.physics.motor import Actuator

W = np.geomspace(0.1, 1e4, 300)
S = ct.tf("s")

# A geared joint (r = 1/100, K_m ≠ K_b); J_eff = J_m + r² d_kk with d_kk = 5 kg·m².
ACT = Actuator(R=2.0, L=3e-3, Km=0.2, Kb=0.25, Jm=2e-4, Bm=8e-4, r=1 / 100)
J_EFF = ACT.Jm + ACT.r**2 * 5.0
K = ACT.Km / ACT.R  # K_m/R
B = ACT.Bm + ACT.Kb * ACT.Km / ACT.R  # B_eff by hand
CTMS = Actuator(R=4.0, L=2.75e-6, Km=0.0274, Kb=0.0274, Jm=3.2284e-6, Bm=3.5077e-6)


def loop(**kw) -> JointLoop:
    return JointLoop(**{"actuator": ACT, "J_eff": J_EFF, "Kp": 50.0, "Kd": 0.5, **kw})


def fresp(G, w=W) -> np.ndarray:
    return np.array([complex(G(1j * x)) for x in w])


def poly(G) -> tuple[np.ndarray, np.ndarray]:
    return np.trim_zeros(G.num[0][0], "f"), np.trim_zeros(G.den[0][0], "f")


def block_loops(lp: JointLoop) -> tuple[ct.TransferFunction, ct.TransferFunction]:
    """Θ/Θ* and Θ/d built from the Actuator's blocks by ct algebra, independently of linear.py."""
    full = lp.model == "full"
    P = actuator_tf(lp, "v", full)
    Pd = actuator_tf(lp, "load", full)
    integ = integral_term(lp)
    deriv = lp.Kd * S / (lp.tau * S + 1) if lp.tau > 0 else lp.Kd * S   # filtered derivative only
    if lp.structure in ("pd", "pid_error"):
        Cy = Cr = lp.Kp + deriv + integ
    else:
        Cy, Cr = lp.Kp + lp.Kd * S + integ, lp.Kp + integ
    sens = ct.feedback(ct.tf(1, 1), Cy * P)
    return Cr * P * sens, Pd * sens


def actuator_tf(lp: JointLoop, what: str, full: bool) -> ct.TransferFunction:
    a = lp.actuator
    if what == "v":
        return a.tf_theta_v(lp.J_eff) if full else a.tf_theta_v_reduced(lp.J_eff)
    return a.tf_theta_load(lp.J_eff) if full else a.tf_theta_load_reduced(lp.J_eff)


def integral_term(lp: JointLoop):
    return lp.Ki / S if lp.Ki != 0 else 0.0


LOOPS = [
    loop(structure="pd"),
    loop(structure="tacho"),
    loop(structure="pd", tau=2e-3),
    loop(structure="pid", Ki=300.0),
    loop(structure="pid_error", Ki=300.0, tau=1e-3),
    loop(structure="tacho", model="full"),
    loop(structure="pid", Ki=300.0, model="full"),
]
IDS = ["pd", "tacho", "pd-lead", "pid", "pid_error-lead", "tacho-full", "pid-full"]


# --- transfer functions ----------------------------------------------------------------------
def test_plant_is_the_actuator_model_with_j_eff() -> None:
    np.testing.assert_allclose(fresp(plant(loop())), fresp(ACT.tf_theta_v_reduced(J_EFF)), rtol=1e-12)
    np.testing.assert_allclose(fresp(plant(loop(model="full"))), fresp(ACT.tf_theta_v(J_EFF)), rtol=1e-12)
    s = 1j * W
    np.testing.assert_allclose(fresp(plant_disturbance(loop())), -ACT.r / (s * (J_EFF * s + B)), rtol=1e-12)
    np.testing.assert_allclose(fresp(plant_disturbance(loop(model="full"))),
                               fresp(ACT.tf_theta_load(J_EFF)), rtol=1e-12)


@pytest.mark.parametrize("structure", ["pd", "tacho"])
def test_pd_denominator_is_the_notes_one(structure: str) -> None:
    lp = loop(structure=structure, Kp=37.0, Kd=0.31)
    expected = [J_EFF, B + 0.31 * K, 37.0 * K]
    np.testing.assert_allclose(characteristic_polynomial(lp), expected, rtol=1e-12)
    for G in (closed_loop_reference(lp), closed_loop_disturbance(lp)):
        np.testing.assert_allclose(poly(G)[1], expected, rtol=1e-12)
    np.testing.assert_allclose(poly(closed_loop_disturbance(lp))[0], [-ACT.r], rtol=1e-12)
    if structure == "tacho":
        np.testing.assert_allclose(poly(closed_loop_reference(lp))[0], [37.0 * K], rtol=1e-12)
    # 1 + L = 0 is the characteristic equation, and L is the same for PD and tacho
    num, den = poly(open_loop(lp))
    np.testing.assert_allclose(np.polyadd(num, den), expected, rtol=1e-12)
    np.testing.assert_allclose(fresp(open_loop(lp)), fresp(open_loop(replace(lp, structure="tacho"))), rtol=1e-12)


@pytest.mark.parametrize("lp", LOOPS, ids=IDS)
def test_closed_loops_equal_block_algebra(lp: JointLoop) -> None:
    Fr, Fd = block_loops(lp)
    np.testing.assert_allclose(fresp(closed_loop_reference(lp)), fresp(Fr), rtol=1e-9)
    np.testing.assert_allclose(fresp(closed_loop_disturbance(lp)), fresp(Fd), rtol=1e-9)


@pytest.mark.parametrize("model", ["reduced", "full"])
def test_f_pd_is_f_tacho_times_one_plus_td_s(model: str) -> None:
    pd, tacho = loop(structure="pd", model=model), loop(structure="tacho", model=model)
    Td = pd.Kd / pd.Kp
    np.testing.assert_allclose(fresp(closed_loop_reference(pd)),
                               fresp(closed_loop_reference(tacho)) * (1 + Td * 1j * W), rtol=1e-9)
    assert zero_of_pd(pd) == pytest.approx(-1 / Td, rel=1e-15)
    np.testing.assert_allclose(ct.zeros(closed_loop_reference(pd)), [-1 / Td], rtol=1e-12)
    assert ct.zeros(closed_loop_reference(tacho)).size == 0
    assert zero_of_pd(loop(Kd=0.0)) is None
    np.testing.assert_allclose(closed_loop_poles(pd), closed_loop_poles(tacho), rtol=1e-12)


# --- damping and tuning ----------------------------------------------------------------------
def test_zeta_wn_is_undefined_for_a_first_order_dominant_loop() -> None:
    """A PID whose integrator pole sits alone nearest the axis, a complex pair further left:
    no ζ describes the response, and the dominant pole is that real one."""
    from app.analysis.joint_loop import dominant_pole

    lp = loop(structure="pid", Kp=50.0, Kd=0.02, Ki=20.0)
    poles = closed_loop_poles(lp)
    rightmost = max(poles, key=lambda p: p.real)
    assert rightmost.imag == 0 and sum(p.imag != 0 for p in poles) == 2, poles   # the case itself
    assert zeta_wn(lp) is None
    assert dominant_pole(lp) == pytest.approx(complex(rightmost), rel=1e-12)


def test_zeta_wn_of_the_second_order_loop() -> None:
    lp = loop(Kp=37.0, Kd=0.05)
    wn = math.sqrt(37.0 * K / J_EFF)
    zeta, w = zeta_wn(lp)
    assert w == pytest.approx(wn, rel=1e-12)
    assert zeta == pytest.approx((B + 0.05 * K) / J_EFF / (2 * wn), rel=1e-12)
    p = closed_loop_poles(lp)
    assert zeta < 1 and np.all(p.real < 0)
    for pole, z, w_ in damping(lp):
        assert w_ == pytest.approx(wn, rel=1e-9) and z == pytest.approx(zeta, rel=1e-9)
    over = loop(Kp=37.0, Kd=5.0)
    assert zeta_wn(over)[0] == pytest.approx((B + 5.0 * K) / J_EFF / (2 * wn), rel=1e-12) and zeta_wn(over)[0] > 1


def test_critical_damping_tuning() -> None:
    Kp = 80.0
    kd = kd_for_critical_damping(ACT, J_EFF, Kp)
    assert not kd.clamped
    assert kd.value == pytest.approx((2 * math.sqrt(Kp * K * J_EFF) - B) / K, rel=1e-12)
    lp = loop(Kp=Kp, Kd=kd.value, structure="tacho")
    zeta, wn = zeta_wn(lp)
    assert abs(zeta - 1) < 1e-9 and wn == pytest.approx(math.sqrt(Kp * K / J_EFF), rel=1e-12)
    sm = step_metrics(lp)
    assert sm.stable and sm.overshoot_pct < 0.01
    assert sm.final_value == pytest.approx(1.0, rel=1e-12)
    # ζ = 1 double pole: y = 1 − (1 + ωn t) e^{−ωn t}; 2 % settling at ωn t = 5.8335
    assert sm.settling_time == pytest.approx(5.8335 / wn, rel=2e-3)
    np.testing.assert_allclose(sm.y, 1 - (1 + wn * sm.t) * np.exp(-wn * sm.t), atol=1e-9)
    # the inverse pair
    kp = kp_for_critical_damping(ACT, J_EFF, kd.value)
    assert kp.value == pytest.approx(Kp, rel=1e-12) and not kp.clamped
    assert kd_for_critical_damping(ACT, J_EFF, kp_for_critical_damping(ACT, J_EFF, 0.7).value).value == \
        pytest.approx(0.7, rel=1e-12)


def test_critical_damping_clamped_when_b_eff_alone_overdamps() -> None:
    Kp = 0.2 * B**2 / (4 * J_EFF * K)  # B_eff² > 4 J K_p K_m/R
    kd = kd_for_critical_damping(ACT, J_EFF, Kp)
    assert kd.clamped and kd.value == 0.0
    assert zeta_wn(loop(Kp=Kp, Kd=0.0))[0] == pytest.approx(1 / math.sqrt(0.2), rel=1e-12)


def test_full_model_damping_is_close_to_the_reduced_one() -> None:
    lp = JointLoop(CTMS, CTMS.Jm, Kp=1.0, Kd=kd_for_critical_damping(CTMS, CTMS.Jm, 1.0).value)
    zf, wf = zeta_wn(replace(lp, model="full"))
    zr, wr = zeta_wn(lp)
    assert abs(zf - zr) < 1e-4 and wf == pytest.approx(wr, rel=1e-4)


# --- accuracy --------------------------------------------------------------------------------
ACCURACY_LOOPS = [loop(structure="pd"), loop(structure="tacho"), loop(structure="pd", tau=2e-3),
                  loop(structure="tacho", model="full"), loop(structure="pd", model="full"),
                  loop(structure="pid", Ki=0.0), loop(structure="pid_error", Ki=0.0),
                  loop(structure="pid", Ki=300.0), loop(structure="pid_error", Ki=300.0, tau=1e-3)]
ACCURACY_IDS = ["pd", "tacho", "pd-lead", "tacho-full", "pd-full", "pid-Ki0", "pid_error-Ki0",
                "pid", "pid_error-lead"]


@pytest.mark.parametrize("lp", ACCURACY_LOOPS, ids=ACCURACY_IDS)
def test_eps_pos_is_the_final_value_theorem(lp: JointLoop) -> None:
    d0 = 3.0
    _, Fd = block_loops(lp)
    eps0 = 1e-9 * min(abs(closed_loop_poles(lp)))  # lim s→0 of ε = −Θ/d · d0, evaluated at jε
    fvt = float(np.real(-Fd(1j * eps0) * d0))
    expected = 0.0 if lp.Ki else ACT.r * d0 / (lp.Kp * K)
    assert eps_pos(lp, d0) == pytest.approx(expected, rel=1e-12, abs=1e-15)
    assert eps_pos(lp, d0) == pytest.approx(fvt, rel=1e-6, abs=1e-9 * ACT.r * d0 / (lp.Kp * K))
    if not lp.Ki:
        assert float(-ct.dcgain(closed_loop_disturbance(lp)) * d0) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("lp", ACCURACY_LOOPS, ids=ACCURACY_IDS)
def test_eps_vel_is_the_steady_ramp_error(lp: JointLoop) -> None:
    d0, rate = 3.0, 2.0
    Fr, Fd = block_loops(lp)
    sigma = min(-closed_loop_poles(lp).real)
    t = np.linspace(0.0, 40.0 / sigma, 20001)
    theta = ct.forced_response(Fr, t, rate * t).outputs + ct.forced_response(Fd, t, np.full_like(t, d0)).outputs
    error = rate * t[-1] - theta[-1]
    scale = (B * rate + ACT.r * d0) / (lp.Kp * K)
    if lp.Ki:
        expected = 0.0
    elif lp.structure in ("tacho", "pid"):  # the notes' formula: velocity feedback −K_d θ̇
        expected = ((lp.Kd * K + B) * rate + ACT.r * d0) / (lp.Kp * K)
    else:  # derivative of the error: K_d·rate is fed forward, the K_d term drops
        expected = scale
    assert eps_vel(lp, d0, rate) == pytest.approx(expected, rel=1e-12, abs=1e-15)
    assert error == pytest.approx(expected, rel=1e-6, abs=1e-6 * scale)


# --- Routh and the jω crossings --------------------------------------------------------------
def test_routh_second_order_conditions_are_the_coefficients() -> None:
    r = routh(loop())
    assert r.stable and not r.marginal and r.rhp_roots == 0
    assert [c[0] for c in r.conditions] == ["a2 > 0", "a1 > 0", "a0 > 0"]
    np.testing.assert_allclose([c[1] for c in r.conditions], [J_EFF, B + 0.5 * K, 50.0 * K], rtol=1e-12)
    r = routh(loop(Kp=-1.0))
    assert not r.stable and r.rhp_roots == 1 and [c[2] for c in r.conditions] == [True, True, False]
    r = routh(loop(Kp=0.0))  # a pole at the origin
    assert r.marginal and not r.stable and r.axis_omegas == [0.0]


def test_routh_pid_boundary_on_ki() -> None:
    lp = loop(structure="pid", Kp=50.0, Kd=0.5)
    a3, a2, a1 = J_EFF, B + 0.5 * K, 50.0 * K
    ki_c = a2 * a1 / (a3 * K)  # a2·a1 = a3·a0, a0 = K_i K_m/R
    assert critical_gain(lp, "Ki") == pytest.approx(ki_c, rel=1e-9)
    below, above = replace(lp, Ki=ki_c * (1 - 1e-6)), replace(lp, Ki=ki_c * (1 + 1e-6))
    assert routh(below).stable and max(closed_loop_poles(below).real) < 0
    assert not routh(above).stable and routh(above).rhp_roots == 2 and max(closed_loop_poles(above).real) > 0
    cond = routh(below).conditions[-1]
    assert cond[0] == "(a2·a1 − a3·a0)/a2 > 0" and cond[2]
    at = routh(replace(lp, Ki=ki_c))
    assert at.marginal and at.axis_omegas == pytest.approx([math.sqrt(a1 / a3)], rel=1e-9)
    # K_p is bounded below in this PID: a2 (K_p K_m/R) > J K_i K_m/R
    lp = replace(lp, Ki=300.0)
    assert critical_gain(lp, "Kp") == pytest.approx(J_EFF * 300.0 / a2, rel=1e-9)


def test_routh_boundary_of_full_pd_equals_stability_margins() -> None:
    lp = loop(structure="tacho", model="full", Kd=0.5)
    R, L, J = ACT.R, ACT.L, J_EFF
    a3, a2, a1 = L * J / R, (L * ACT.Bm + R * J) / R, B + 0.5 * K  # full model / R, by hand
    kp_c = a2 * a1 / (a3 * K)
    assert critical_gain(lp, "Kp") == pytest.approx(kp_c, rel=1e-9)
    gm, _, _, wpc, _, _ = ct.stability_margins(ct.tf([K], [a3, a2, a1, 0.0]))  # K_p · G(s)
    assert gm == pytest.approx(kp_c, rel=1e-6) and wpc == pytest.approx(math.sqrt(a1 / a3), rel=1e-6)
    assert (kp_c, pytest.approx(math.sqrt(a1 / a3), rel=1e-9)) in [(pytest.approx(k, rel=1e-9), w)
                                                                 for k, w in axis_crossings(lp, "Kp")]
    assert routh(replace(lp, Kp=kp_c * (1 - 1e-6))).stable
    assert routh(replace(lp, Kp=kp_c * (1 + 1e-6))).rhp_roots == 2
    assert routh(replace(lp, Kp=kp_c)).marginal
    assert critical_gain(loop(structure="tacho"), "Kp") is None  # the reduced PD: stable for all K_p > 0


@pytest.mark.parametrize("seed", range(20))
def test_routh_counts_right_half_plane_roots(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 7))
    roots = []
    while len(roots) < n:
        re = rng.uniform(0.2, 3.0) * rng.choice([-1, 1])
        if len(roots) < n - 1 and rng.random() < 0.5:
            im = rng.uniform(0.2, 3.0)
            roots += [complex(re, im), complex(re, -im)]
        else:
            roots.append(complex(re, 0.0))
    c = np.real(np.poly(roots)) * rng.uniform(0.1, 10.0)
    r = routh_array(c)
    assert r.rhp_roots == sum(z.real > 0 for z in roots)
    assert r.stable == all(z.real < 0 for z in roots) and not r.marginal


def test_routh_special_cases() -> None:
    # zero in the first column (epsilon method): s^5 + 2s^4 + 2s^3 + 4s^2 + 11s + 10, two RHP roots
    c = [1, 2, 2, 4, 11, 10]
    r = routh_array(c)
    assert r.rhp_roots == sum(np.roots(c).real > 0) == 2 and not r.stable
    # a zero row: (s² + 4)(s + 1)(s + 2) — marginal, ω = 2
    r = routh_array(np.poly([2j, -2j, -1, -2]).real)
    assert r.marginal and not r.stable and r.rhp_roots == 0 and r.axis_omegas == pytest.approx([2.0])
    # a zero row with symmetric real roots: (s² − 1)(s + 3) — one RHP root
    r = routh_array(np.poly([1, -1, -3]).real)
    assert r.rhp_roots == 1 and not r.stable and not r.marginal


# --- root locus ------------------------------------------------------------------------------
def test_root_locus_kp_with_kd_zero() -> None:
    lp = loop(Kd=0.0, Kp=50.0)
    rl = root_locus_kp(lp)
    sigma = -B / (2 * J_EFF)
    assert len(rl.breakaways) == 1
    k_b, s_b = rl.breakaways[0]
    assert s_b == pytest.approx(sigma, rel=1e-12)
    assert k_b == pytest.approx(B**2 / (4 * J_EFF * K), rel=1e-12)
    assert k_b in rl.gains and lp.Kp in rl.gains and rl.gains[0] == 0.0
    assert rl.centroid == pytest.approx(sigma, rel=1e-12) and rl.angles_deg == [90.0, 270.0]
    beyond = rl.loci[rl.gains > k_b * (1 + 1e-6)]
    np.testing.assert_allclose(beyond.real, sigma, rtol=1e-9)  # the vertical asymptote
    before = rl.loci[rl.gains < k_b * (1 - 1e-6)]
    assert np.all(np.abs(before.imag) == 0) and np.all(before.real <= 0)
    np.testing.assert_allclose(np.sort_complex(rl.loci[0]), np.sort_complex(np.array([0, -B / J_EFF], complex)),
                               atol=1e-9 * B / J_EFF)
    assert rl.crossings == []
    np.testing.assert_allclose(rl.current, closed_loop_poles(lp), rtol=1e-12)


def test_root_locus_kd_with_kp_fixed() -> None:
    lp = loop(Kp=50.0, Kd=0.05)
    rl = root_locus_kd(lp)
    kd_c = kd_for_critical_damping(ACT, J_EFF, 50.0).value
    wn = math.sqrt(50.0 * K / J_EFF)
    assert len(rl.breakaways) == 1
    assert rl.breakaways[0][0] == pytest.approx(kd_c, rel=1e-9)
    assert rl.breakaways[0][1] == pytest.approx(-wn, rel=1e-12)
    assert rl.breakaways[0][0] in rl.gains
    real = rl.loci[rl.gains > kd_c * (1 + 1e-6)]
    assert real.size and np.all(np.abs(real.imag) == 0) and np.all(real.real < 0)
    circle = rl.loci[rl.gains < kd_c * (1 - 1e-6)]
    assert np.all(np.abs(circle.imag) > 0)
    np.testing.assert_allclose(np.abs(circle), wn, rtol=1e-9)  # the circle of radius ω_n
    np.testing.assert_allclose(rl.ends, [0.0], atol=1e-12)  # one branch ends at the zero s = 0
    np.testing.assert_allclose(rl.current, closed_loop_poles(lp), rtol=1e-12)


def test_root_locus_full_model_crossing_and_current() -> None:
    lp = loop(structure="tacho", model="full", Kp=30.0)
    rl = root_locus_kp(lp)
    kp_c = critical_gain(lp, "Kp")
    assert [k for k, _ in rl.crossings] == [kp_c] and kp_c in rl.gains
    at = rl.loci[list(rl.gains).index(kp_c)]
    assert np.min(np.abs(at.real)) < 1e-6 * np.max(np.abs(at))
    np.testing.assert_allclose(rl.current, closed_loop_poles(lp), rtol=1e-12)
    assert rl.loci.shape == (rl.gains.size, 3) and np.all(np.isfinite(rl.loci))
    pid = loop(structure="pid", Ki=300.0)
    for g in ("Kp", "Kd", "Ki"):
        np.testing.assert_allclose(root_locus(pid, g).current, closed_loop_poles(pid), rtol=1e-12)


@pytest.mark.parametrize("lp", [loop(structure="tacho", model="full", Kp=30.0), loop(structure="pid", Ki=300.0),
                                loop(structure="pd", tau=2e-3), loop(structure="pid_error", Ki=200.0, tau=1e-3)],
                         ids=["full", "pid", "pd-lead", "pid-error-lead"])
@pytest.mark.parametrize("gain", ["Kp", "Kd"])
def test_locus_roots_equal_python_control(lp: JointLoop, gain: str) -> None:
    """Our batched locus has, row by row, the roots python-control's root_locus_map finds (an
    independent computation: one np.roots per gain), and branches no less continuous: from one
    gain to the next our matching moves the roots no farther in total than the greedy one."""
    from app.analysis.joint_loop import characteristic_affine
    from app.analysis.response import locus_roots

    a0, a1 = characteristic_affine(lp, gain)
    gains = np.concatenate([[0.0], np.geomspace(1e-3, 1e4, 120) * max(getattr(lp, gain), 1.0)])
    ours = locus_roots(a0, a1, gains)
    jump = lambda L: np.sum(np.abs(np.diff(L, axis=0)), axis=1)  # noqa: E731
    theirs = np.asarray(ct.root_locus_map(ct.tf(a1, a0), gains).loci)
    assert np.any(jump(theirs) > 0) and ours.shape == theirs.shape == (gains.size, a0.size - 1)
    scale = np.max(np.abs(theirs), axis=1, keepdims=True)
    assert np.all(np.abs(np.sort_complex(ours) - np.sort_complex(theirs)) <= 1e-7 * scale)
    assert np.all(jump(ours) <= jump(theirs) * (1 + 1e-9) + 1e-9 * scale[1:, 0])


def test_locus_roots_degree_drop_goes_to_infinity() -> None:
    from app.analysis.response import locus_roots

    # (1 − K) s² + 3 s + 2: at K = 1 one root leaves for infinity
    out = locus_roots(np.array([1.0, 3.0, 2.0]), np.array([-1.0, 0.0, 0.0]), np.array([0.0, 0.5, 1.0]))
    assert np.isinf(out[2]).sum() == 1 and np.isfinite(out[:2]).all()
    assert out[2][np.isfinite(out[2])] == pytest.approx([-2.0 / 3.0])


# --- Bode ------------------------------------------------------------------------------------
@pytest.mark.parametrize("lp", [loop(structure="tacho", model="full"), loop(structure="pid", Ki=300.0),
                                loop(structure="pd", tau=2e-3)], ids=["full", "pid", "pd-lead"])
def test_bode_margins_equal_ct_margin(lp: JointLoop) -> None:
    bd = bode_data(lp)
    gm, pm, wcg, wcp = ct.margin(open_loop(lp))
    clean = [x if math.isfinite(x) else math.inf for x in (gm, pm, wcg, wcp)]
    assert [bd.gm, bd.pm, bd.wcg, bd.wcp] == pytest.approx(clean, rel=1e-12)
    np.testing.assert_allclose(bd.mag, np.abs(fresp(open_loop(lp), bd.omega)), rtol=1e-9)
    np.testing.assert_allclose(bd.mag_db, 20 * np.log10(bd.mag), rtol=1e-12)
    integrators = 2 if lp.Ki else 1
    assert bd.phase_deg[0] == pytest.approx(-90.0 * integrators, abs=5.0)
    assert np.all(np.abs(np.diff(bd.phase_deg)) < 30)


def test_bode_of_the_reduced_pd_has_infinite_gain_margin() -> None:
    bd = bode_data(loop())
    assert bd.gm == math.inf and bd.wcg == math.inf and 0 < bd.pm < 180 and bd.wcp > 0
    assert abs(np.interp(math.log(bd.wcp), np.log(bd.omega), bd.mag_db)) < 0.05


# --- unstable loops: flags, never NaN --------------------------------------------------------
def _walk(x):
    if dataclasses.is_dataclass(x):
        for f in dataclasses.fields(x):
            yield from _walk(getattr(x, f.name))
    elif isinstance(x, dict):
        for v in x.values():
            yield from _walk(v)
    elif isinstance(x, (list, tuple)):
        for v in x:
            yield from _walk(v)
    elif isinstance(x, np.ndarray):
        yield from x.ravel()
    elif isinstance(x, (float, complex, int, np.number)):
        yield x


@pytest.mark.parametrize("lp", [loop(Kp=-5.0), loop(structure="pid", Ki=1e6), loop(Kp=0.0),
                                loop(structure="pid", Ki=1e6, model="full")],
                         ids=["Kp<0", "Ki-huge", "Kp=0", "Ki-huge-full"])
def test_unstable_loops_say_so_without_nan(lp: JointLoop) -> None:
    results = [routh(lp), step_metrics(lp), prediction(lp, d0=2.0), damping(lp), zeta_wn(lp),
               eps_pos(lp, 2.0), eps_vel(lp, 2.0, 1.0), bode_data(lp), root_locus_kp(lp), root_locus_kd(lp),
               critical_gain(lp, "Kp"), closed_loop_poles(lp)]
    assert not any(np.isnan(v) for r in results for v in _walk(r))
    assert not routh(lp).stable and not step_metrics(lp).stable and prediction(lp, 2.0)["stable"] is False
    sm = step_metrics(lp)
    assert sm.overshoot_pct is None and sm.settling_time is None and sm.final_value is None
    assert sm.t.size > 1 and np.all(np.isfinite(sm.y))
    assert eps_pos(lp, 2.0) is None and eps_vel(lp, 2.0, 1.0) is None


def test_prediction_is_plain_python() -> None:
    p = prediction(loop(structure="pid", Ki=300.0), d0=2.0, step=0.5)
    assert p["stable"] is True and p["eps_pos"] == 0.0 and p["final_value"] == pytest.approx(0.5)
    assert all(type(v) in (float, bool, type(None), list) for v in p.values())
    assert all(type(x) is float for pair in p["poles"] for x in pair)
    p = prediction(loop(), d0=2.0)
    assert p["eps_pos"] == pytest.approx(ACT.r * 2.0 / (50.0 * K), rel=1e-12)
    assert (p["zeta"], p["wn"]) == pytest.approx(zeta_wn(loop()), rel=1e-15)


# --- reduced-model validity and input checks -------------------------------------------------
def test_reduction_check() -> None:
    c = reduction_check(CTMS, CTMS.Jm)
    assert c.holds and c.ratio == pytest.approx(CTMS.reduction_ratio(), rel=1e-15)
    assert c.electrical_pole.real == pytest.approx(-CTMS.R / CTMS.L, rel=1e-4)  # ≈ −R/L
    assert c.mechanical_pole.real == pytest.approx(-CTMS.B_eff / CTMS.Jm, rel=1e-4)  # ≈ −B_eff/J
    big_L = replace(CTMS, L=1.0)
    assert not reduction_check(big_L, big_L.Jm).holds
    # small notes' ratio (tiny B_m) but J/B_eff ~ L/R: the poles merge, the reduction fails
    emf = Actuator(R=1.0, L=1e-3, Km=1.0, Kb=1.0, Jm=2e-3, Bm=1e-6)
    c = reduction_check(emf, emf.Jm)
    assert c.ratio < 1e-3 and c.pole_ratio == 1.0 and not c.holds and c.electrical_pole.imag != 0


def test_loop_rejects_inconsistent_settings() -> None:
    for bad in (dict(Ki=1.0), dict(tau=1e-3), dict(structure="p"), dict(model="x"), dict(J_eff=0.0),
                dict(Kp=math.nan), dict(tau=-1.0)):
        with pytest.raises(ValueError):
            loop(structure=bad.pop("structure", "tacho"), **bad)
