"""The feedback schemes of task-track (II.2.2–II.2.3 and impedance; app.control.cartesian,
app.physics.contact) against their theory: Cartesian feedback linearization with the exact model
gives every task axis ë + 2ζω_n ė + ω_n² e = 0, and its tracking error grows with the model's
period; the transpose-Jacobian law rests where Jᵀ K_px e = g (no ĝ); the impedance's spring and
the wall are springs in series; an l1_error misleads the loop closed on x as it misleads the IGM;
the damped inverse softens the tip along the singular direction; J̇q̇, J⁺_λ and the orientation
error against independent computations; the command line's refusals."""
from __future__ import annotations

import math
import numpy as np
import pinocchio as pin
import pytest

from test_task_track import _run   # the command line run as a test calls it
from app.control.cartesian import CartesianFL, InverseJacobian, TaskFrame, TaskReference, damped_inverse
from app.experiments.task_track import load, resolve, run_job
from app.params import ParamError
from app.physics.contact import Wall
from app.physics.robot import load_robot
from app.physics.simulator import Simulator
from app.references import Quintic

PLANAR, PUMA = load_robot("planar2r"), load_robot("puma560")
L1, L2, SHOULDER_Z = 0.5, 0.4, 0.7                 # planar2r.urdf
E = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])   # planar2r's plane axes: world y, z


def planar_fk(q):
    """planar2r's tip from its link lengths, by hand (world x, y, z)."""
    return np.array([0.0, L1 * math.cos(q[0]) + L2 * math.cos(q[0] + q[1]),
                     SHOULDER_Z + L1 * math.sin(q[0]) + L2 * math.sin(q[0] + q[1])])


def planar_igm(y, z):
    """The elbow-up (q2 < 0) joint values that put planar2r's tip at (y, z), by the law of cosines."""
    dz = z - SHOULDER_Z
    q2 = -math.acos((y * y + dz * dz - L1**2 - L2**2) / (2 * L1 * L2))
    q1 = math.atan2(dz, y) - math.atan2(L2 * math.sin(q2), L1 + L2 * math.cos(q2))
    return np.array([q1, q2])


def _hold(frame, x_star):
    """A TaskReference holding the world point x_star (at rest)."""
    zero = np.zeros((1, 3))
    return TaskReference(frame, np.asarray(x_star, float)[None], zero, zero)


# --- 1. Cartesian feedback linearization, exact model: the designed error dynamics -------------
@pytest.mark.parametrize("zeta", [1.0, 0.5])
def test_cartesian_fl_exact_model_gives_the_second_order_error(zeta):
    """The tip starts at rest 3 cm, −2 cm from a held x* (along y, z); each task axis' error is
    e0 (1 + ωt) e^{−ωt} (ζ = 1) or the damped cosine (ζ = 0.5), ω_n = 20 rad/s, and the axes do not
    couple: within 2 % of |e0| (measured 0.60 % for ζ = 1, 0.78 % for ζ = 0.5: the 1 ms hold)."""
    wn, e0 = 20.0, np.array([0.03, -0.02])
    x_star = np.array([0.0, 0.45, 1.0])
    q0 = planar_igm(*(x_star[1:] - e0))                       # e = x* − x: x(0) = x* − e0
    assert np.allclose(PLANAR.ee_position(q0), x_star - [0.0, *e0], atol=1e-12)
    frame = TaskFrame(PLANAR, E)
    law = CartesianFL(1e-3, frame, _hold(frame, x_star), PLANAR.variant(), wn, zeta, damping=0.0, model_every=1)
    res = Simulator(PLANAR.variant(), mode="torque", dt=1e-3, coulomb=0).run(law, Quintic(q0, q0, T=1.0), 1.0, q0=q0)
    assert res.stable and not res.saturated.any()
    t = res.t
    if zeta == 1.0:
        shape = (1 + wn * t) * np.exp(-wn * t)
    else:
        wd = wn * math.sqrt(1 - zeta**2)
        shape = np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta * wn / wd * np.sin(wd * t))
    e = x_star[1:] - np.array([planar_fk(q)[1:] for q in res.q])
    assert np.all(np.abs(e - np.outer(shape, e0)) <= 0.02 * np.abs(e0))


# --- 2. the transpose-Jacobian law at rest --------------------------------------------------------
def _transpose_run(gravity_comp):
    exp, design = resolve(load("planar2r", x_from="home", x_to=(0, 0.2, 1.2), scheme="transpose-jacobian",
                               mode="torque", duration=4.0, gravity_comp=gravity_comp))
    res, m, _ = run_job(exp, design)
    return exp, res, m


def test_transpose_jacobian_with_gravity_compensation_rests_on_the_target():
    """With ĝ exact, Jᵀ K_px e = 0 at rest: e = 0 (measured 7e-15 m after 4 s)."""
    exp, res, m = _transpose_run(1.0)
    assert m["stable"] and not m["saturated"]
    assert m["final_error"] < 1e-6
    assert np.linalg.norm(np.asarray(exp.x_to) - PLANAR.ee_position(res.q[-1])) < 1e-6


def test_transpose_jacobian_without_gravity_compensation_sags_by_kp_inverse_j_transpose_inverse_g():
    """No ĝ: at rest Jᵀ K_px e = g(q), so e = K_px⁻¹ J_t(q)⁻ᵀ g(q) at the q the arm rests at (J_t = E J_v,
    g from pinocchio): within 1e-6 relative (measured 4e-13), a sag of 12.8 mm here."""
    exp, res, m = _transpose_run(0.0)
    assert m["stable"] and not m["saturated"]
    q = res.q[-1]
    e = E @ (np.asarray(exp.x_to) - PLANAR.ee_position(q))
    J = E @ PLANAR.jacobian(q)[:3]
    predicted = np.linalg.solve(J.T, PLANAR.gravity(q)) / np.asarray(exp.Kp_x)
    assert np.linalg.norm(e - predicted) <= 1e-6 * np.linalg.norm(predicted)
    assert np.linalg.norm(predicted) > 5e-3 and e[1] > 0          # millimetres, and the tip below x*
    assert m["final_error"] == pytest.approx(np.linalg.norm(predicted), rel=1e-6)


# --- 3. Cartesian FL: the model's period -----------------------------------------------------------
def test_cartesian_fl_error_grows_with_the_model_period():
    """M̂, V̂, Ĝ held over 1, 5, 10, 20 ms on a half circle: the tracking error grows with the hold,
    about in proportion (measured 0.25, 0.50, 1.07, 2.30 mm: ×2.15 for each doubling)."""
    errors = []
    for period in (0.001, 0.005, 0.01, 0.02):
        _, m, _ = run_job(load("planar2r", x_from="home", x_to=(0, 0.2, 1.2), path="circle", scheme="cartesian-fl",
                               mode="torque", duration=1.5, model_period=period))
        assert m["stable"] and not m["saturated"]
        errors.append(m["max_path_error"])
    assert all(a < b for a, b in zip(errors, errors[1:]))
    assert 1.5 < errors[2] / errors[1] < 2.7 and 1.5 < errors[3] / errors[2] < 2.7


# --- 4. impedance against a wall: springs in series ---------------------------------------------
A_IMP, B_IMP, DEPTH, K_TIP = PLANAR.ee_position(PLANAR.poses["home"]), np.array([0.0, 0.2, 1.2]), 0.03, 400.0


def _impedance_run(stiffness):
    """planar2r's tip from home to B under an isotropic 400 N/m, 40 N·s/m spring and damper, a wall
    across the line 3 cm short of B (T_move 1.5 s: the impact stays within the drives' limits)."""
    length = float(np.linalg.norm(B_IMP - A_IMP))
    exp, design = resolve(load("planar2r", x_from="home", x_to=tuple(B_IMP), scheme="impedance", mode="torque",
                               T_move=1.5, duration=3.0, wall=length - DEPTH, stiffness=stiffness,
                               Kp_x=K_TIP, Kd_x=40.0))
    assert exp.Kp_x == (K_TIP, K_TIP) and exp.Kd_x == (40.0, 40.0)
    res, m, _ = run_job(exp, design)
    return exp, design, res, m


def _series(K, Ke, depth):
    return K * Ke / (K + Ke) * depth


def test_impedance_rests_against_the_wall_with_springs_in_series():
    """At rest the tip's spring K and the wall K_e are in series along the path's direction:
    F = K K_e/(K + K_e) δ* = 11.54 N for 400 N/m, 10⁴ N/m, δ* = 3 cm (measured 1e-6 relative off);
    the metric's prediction is the same number. The wall pushes, never pulls, and only where the
    tip is inside it."""
    exp, design, res, m = _impedance_run(1e4)
    assert m["stable"] and not m["saturated"] and m["contacts"] >= 1
    expected = _series(K_TIP, 1e4, DEPTH)
    assert m["contact_force"]["final"] == pytest.approx(expected, rel=0.01)
    assert m["contact_force"]["predicted"] == pytest.approx(expected, rel=1e-9)
    # the wall of the run, from A, B and `wall` by hand: its face 3 cm short of B, its normal to A
    d = (B_IMP - A_IMP) / np.linalg.norm(B_IMP - A_IMP)
    assert np.allclose(design.wall.point, B_IMP - DEPTH * d, atol=1e-12)
    assert np.allclose(design.wall.normal, -d, atol=1e-12)
    # the force along the run: Wall.forces of the tip's positions and velocities, computed here
    X = np.array([PLANAR.ee_position(q) for q in res.q])
    Xd = np.array([PLANAR.jacobian(q)[:3] @ qd for q, qd in zip(res.q, res.qd)])
    depth = (B_IMP - DEPTH * d - X) @ (-d)
    f = design.wall.forces(X, Xd)
    assert np.all(f >= 0.0) and np.all(f[depth <= 0] == 0.0) and (depth <= 0).sum() > 100
    inside = depth > 0
    push = 1e4 * depth[inside] - design.wall.damping * (Xd[inside] @ -d)
    assert np.allclose(f[inside], np.maximum(push, 0.0), rtol=1e-12, atol=1e-12)
    assert f[-1] == pytest.approx(m["contact_force"]["final"], rel=1e-9)
    assert m["contact_force"]["peak"] == pytest.approx(f.max(), rel=1e-9)


def test_wall_never_pulls():
    """Wall.force and Wall.forces: zero outside, K_e δ − B_e n·ẋ inside, and zero (not negative)
    for a tip leaving the wall fast enough that the damper would pull."""
    wall = Wall(np.array([0.0, 0.5, 1.0]), np.array([0.0, -1.0, 0.0]), 1e4, 20.0)
    X = np.array([[0, 0.49, 1.0], [0, 0.51, 1.0], [0, 0.51, 1.0], [0, 0.51, 1.0]])
    Xd = np.array([[0, 5.0, 0], [0, 0, 0], [0, 0.2, 0], [0, -10.0, 0]])   # the last leaves at 10 m/s
    f = wall.forces(X, Xd)
    assert f == pytest.approx([0.0, 100.0, 100.0 + 20.0 * 0.2, 0.0], abs=1e-12)
    assert np.all(wall.force(X[0], Xd[0]) == 0) and np.all(wall.force(X[3], Xd[3]) == 0)
    assert wall.force(X[1], Xd[1]) == pytest.approx([0.0, -100.0, 0.0], abs=1e-12)


def test_stiffer_wall_pushes_harder_towards_k_delta():
    """The same target behind a wall ten times stiffer: F = K K_e/(K + K_e) δ* rises from 11.54 to
    11.95 N, towards K δ* = 12 N (measured within 1e-5 of the formula, no drive saturated)."""
    forces = {}
    for Ke in (1e4, 1e5):
        _, _, _, m = _impedance_run(Ke)
        assert m["stable"] and not m["saturated"]
        forces[Ke] = m["contact_force"]["final"]
        assert forces[Ke] == pytest.approx(_series(K_TIP, Ke, DEPTH), rel=0.01)
    limit = K_TIP * DEPTH
    assert forces[1e4] < forces[1e5] < limit
    assert limit - forces[1e5] < 0.2 * (limit - forces[1e4])


@pytest.mark.parametrize("gains", [(400.0, 40.0), ((400.0, 400.0), (40.0, 40.0))])
def test_impedance_accepts_its_own_tip_gains(gains):
    """Kp_x, Kd_x given to the request (one value or one per task axis) are the law's; three values
    for the planar arm's two task axes are refused."""
    exp, _ = resolve(load("planar2r", x_from="home", x_to=(0, 0.2, 1.2), scheme="impedance", mode="torque",
                          Kp_x=gains[0], Kd_x=gains[1]))
    assert exp.Kp_x == (400.0, 400.0) and exp.Kd_x == (40.0, 40.0)
    with pytest.raises(ParamError, match="task axis"):
        resolve(load("planar2r", x_from="home", x_to=(0, 0.2, 1.2), scheme="impedance", mode="torque",
                     Kp_x=(400.0, 400.0, 400.0)))


# --- 5. a wrong geometric model misleads the loop closed on x ---------------------------------
def test_inverse_jacobian_with_a_wrong_link_1_misses_like_the_igm():
    """The loop drives the tip the controller measures, FK'(q) = FK(q) + δ u1(q1), to x*: the real
    tip rests δ = 1 cm short along link 1, x* − x = δ u1(q1) — the open-loop IGM scheme's miss."""
    d = 0.01
    kw = dict(x_from="home", x_to=(0, 0.3, 1.2), duration=2.0)
    res, m, _ = run_job(load("planar2r", scheme="inverse-jacobian", mode="torque", l1_error=d, **kw))
    _, m0, _ = run_job(load("planar2r", scheme="inverse-jacobian", mode="torque", **kw))
    _, m_igm, _ = run_job(load("planar2r", scheme="igm", joint_law="computed-torque", l1_error=d, **kw))
    assert m["stable"] and not m["saturated"]
    assert m["final_error"] == pytest.approx(d, abs=1e-3) and m0["final_error"] < 1e-6
    q1 = res.q[-1][0]
    miss = np.array([0.0, 0.3, 1.2]) - planar_fk(res.q[-1])
    assert np.allclose(miss, d * np.array([0.0, math.cos(q1), math.sin(q1)]), atol=1e-6)
    assert m["final_error"] == pytest.approx(m_igm["final_error"], abs=1e-4)


# --- 6. damped least squares near the stretched arm ----------------------------------------------
def test_damping_near_the_outer_boundary_costs_accuracy_and_buys_no_speed():
    """A half circle (radius 0.15 m, 0.75 s) whose top passes 1 cm inside the outer reach
    (σ_min ≈ 0.06 m, of the order of λ). The joint loops act through J⁺_λ on x* − x at the
    torque level, so the joints move as fast as the tip actually moves: with λ = 0 the peak joint
    speeds stay within 5 % of the path's q̇* (measured 1.6 %, 3.6 %), nothing like a J⁻¹ blow-up.
    Damping softens the tip along the weak (radial) direction (K_p/(σ² + λ²) instead of K_p/σ²):
    the path error grows with λ (measured 10.40, 10.50, 10.90 mm for λ = 0, 0.05, 0.1) and the
    peak joint speed does not drop (4.55, 4.59, 5.58 rad/s on joint 2). The elbow stays up."""
    rho, eps = 0.15, 0.01
    z = SHOULDER_Z + L1 + L2 - rho - eps
    kw = dict(x_from=(0, -rho, z), x_to=(0, rho, z), path="circle", T_move=0.75, duration=1.5, aspect="elbow up",
              scheme="inverse-jacobian", mode="torque")
    runs = {lam: run_job(load("planar2r", damping=lam, **kw)) for lam in (0.0, 0.05, 0.1)}
    for res, m, _ in runs.values():
        assert m["stable"] and not m["saturated"] and np.all(res.q[:, 1] < 0)
    m0 = runs[0.0][1]
    speed = {lam: np.array(m["peak_joint_speed"]["simulated"]) for lam, (_, m, _) in runs.items()}
    assert np.all(speed[0.0] <= 1.05 * np.array(m0["peak_joint_speed"]["reference"]))
    assert np.all(speed[0.05] >= 0.99 * speed[0.0]) and np.all(speed[0.1] >= 0.99 * speed[0.0])
    err = [runs[lam][1]["max_path_error"] for lam in (0.0, 0.05, 0.1)]
    assert err[0] < err[1] < err[2] and err[2] > 1.03 * err[0]


@pytest.mark.parametrize("lam", [0.0, 0.05])
def test_inverse_jacobian_static_deflection_under_a_tip_load(lam):
    """A constant 15 N push on the tip towards the shoulder, x* held 1 cm inside the outer reach:
    at rest K_p J⁺_λ e + Jᵀ F = 0 (ĝ exact), so e = −(J Jᵀ + λ² I) J⁻ᵀ K_p⁻¹ Jᵀ F at the q the arm
    rests at, within 1e-6 relative (measured 5e-12); λ adds −λ² J⁻ᵀ K_p⁻¹ Jᵀ F, a softer tip."""
    u = np.array([0.0, math.cos(1.0), math.sin(1.0)])
    x_star = np.array([0.0, 0.0, SHOULDER_Z]) + (L1 + L2 - 0.01) * u
    q0 = planar_igm(*x_star[1:])
    F = -15.0 * u
    Kp, Kd = np.array([2000.0, 500.0]), np.array([100.0, 30.0])
    frame = TaskFrame(PLANAR, E)
    law = InverseJacobian(1e-3, frame, _hold(frame, x_star), PLANAR.variant(), Kp, Kd, lam, True)
    res = Simulator(PLANAR.variant(), mode="torque", dt=1e-3, coulomb=0).run(
        law, Quintic(q0, q0, T=1.0), 2.0, q0=q0, disturbance=lambda t, q, qd, qr: -(PLANAR.jacobian(q)[:3].T @ F))
    assert res.stable and not res.saturated.any()
    q = res.q[-1]
    e = E @ (x_star - PLANAR.ee_position(q))
    J, Ft = E @ PLANAR.jacobian(q)[:3], E @ F
    predicted = -(J @ J.T + lam**2 * np.eye(2)) @ np.linalg.solve(J.T, (J.T @ Ft) / Kp)
    assert np.linalg.norm(e - predicted) <= 1e-6 * np.linalg.norm(predicted)
    stiff = -J @ ((J.T @ Ft) / Kp)                                   # the undamped deflection at this q
    assert (e @ (E @ u)) > (1.3 if lam > 0 else 0.99) * (stiff @ (E @ u))


# --- 7. the pieces: J̇q̇, J⁺_λ, the orientation error --------------------------------------------
@pytest.mark.parametrize("robot, plane", [(PUMA, None), (PLANAR, E)])
def test_drift_is_the_derivative_of_j_along_qdot(robot, plane):
    """TaskFrame.drift = J̇_t q̇ = d/dh J_t(q + h q̇) q̇ at h = 0, by a central difference (h = 1e-6)."""
    frame = TaskFrame(robot, plane)
    rng = np.random.default_rng(7)
    for _ in range(5):
        q, qd = rng.uniform(-2, 2, robot.nq), rng.normal(size=robot.nq)
        h = 1e-6

        def Jt(x):
            J = robot.jacobian(x)
            return E @ J[:3] if plane is not None else J

        fd = (Jt(q + h * qd) - Jt(q - h * qd)) @ qd / (2 * h)
        assert np.allclose(frame.drift(q, qd), fd, rtol=1e-6, atol=1e-6 * (1 + np.linalg.norm(fd)))
        assert np.allclose(frame.jacobian(q)[0], Jt(q), atol=1e-14)


def test_damped_inverse_against_the_svd():
    """λ = 0: J⁻¹; λ > 0: Jᵀ(JJᵀ + λ²I)⁻¹ = V diag(σ/(σ² + λ²)) Uᵀ, of norm at most 1/(2λ);
    a singular J at λ = 0: the pseudo-inverse."""
    rng = np.random.default_rng(11)
    for n in (2, 6):
        J = rng.normal(size=(n, n))
        assert np.allclose(damped_inverse(J, 0.0), np.linalg.solve(J, np.eye(n)), rtol=1e-10, atol=1e-12)
        U, s, Vt = np.linalg.svd(J)
        for lam in (0.01, 0.3):
            expected = Vt.T @ np.diag(s / (s**2 + lam**2)) @ U.T
            got = damped_inverse(J, lam)
            assert np.allclose(got, expected, rtol=1e-9, atol=1e-12)
            assert np.linalg.norm(got, 2) <= 1 / (2 * lam) * (1 + 1e-12)
    singular = np.array([[1.0, 2.0], [2.0, 4.0]])
    assert np.allclose(damped_inverse(singular, 0.0), np.linalg.pinv(singular), atol=1e-12)


def test_puma_orientation_error_is_the_rotation_vector_from_r_to_r_star():
    """e's last three rows w: exp3(w) R = R* (the rotation vector that takes R to R*, world axes),
    |w| ≤ π; its first three rows p* − p."""
    rng = np.random.default_rng(5)
    for _ in range(5):
        R_star = pin.exp3(rng.normal(size=3))
        frame = TaskFrame(PUMA, rotation=R_star)
        q = rng.uniform(-2, 2, 6)
        p, R = PUMA.ee_pose(q)
        J, p2, R2 = frame.jacobian(q)
        assert np.allclose(p2, p, atol=1e-14) and np.allclose(R2, R, atol=1e-14)
        x_ref = np.concatenate([rng.normal(size=3), np.zeros(3)])
        e = frame.error(p, R, x_ref)
        assert np.allclose(e[:3], x_ref[:3] - p, atol=1e-15)
        assert np.allclose(pin.exp3(e[3:]) @ R, R_star, atol=1e-10)
        assert np.linalg.norm(e[3:]) <= math.pi + 1e-12


# --- 8. the command line refuses what a scheme does not take ------------------------------------
@pytest.mark.parametrize("argv, words", [
    (["--scheme", "transpose-jacobian", "--set", "damping=0.1"],
     ["damping belongs to", "inverse-jacobian", "cartesian-fl", "not transpose-jacobian"]),
    (["--scheme", "impedance", "--mode", "voltage"], ["impedance", "joint torques", "--mode torque"]),
    (["--scheme", "transpose-jacobian", "--joint-law", "pid"], ["--joint-law belongs to the scheme igm",
                                                                "transpose-jacobian"]),
])
def test_cli_refuses_what_the_scheme_does_not_take(capsys, argv, words):
    code, out, err = _run(capsys, "--robot", "planar2r", "--from", "home", "--to", "0,0.2,1.2", *argv)
    assert code == 2 and out == ""
    for w in words:
        assert w in err


def test_puma_schemes_hold_the_orientation_and_track_a_short_line():
    """The PUMA 560 (6-D task: position and the held orientation) from qn's tip 6.7 cm along a line:
    Cartesian feedback linearization tracks to 0.1 mm and 1 mrad; the transpose scheme ends at B
    with the orientation held (ĝ exact; its Coulomb friction off, so that the rest is exact)."""
    from app.experiments.task_track import load, resolve, run_job

    A = "0.59630315,-0.15005,0.65747573"
    for scheme, tol_path in (("cartesian-fl", 1e-4), ("transpose-jacobian", None)):
        exp = load("puma560", x_from=tuple(float(v) for v in A.split(",")), x_to=(0.55, -0.12, 0.62),
                   orientation="qn", scheme=scheme, mode="torque", duration=3.0, T_move=1.0, coulomb=0.0)
        exp, d = resolve(exp)
        _, m, _ = run_job(exp, d)
        assert m["stable"]
        if tol_path is not None:
            assert m["max_path_error"] < tol_path and m["max_orientation_error"] < 1e-3
        assert m["final_error"] < 1e-4


def test_step_costs_measures_every_scheme_it_is_given():
    """cost.step_costs: one finite, positive µs figure per scheme, the laws built as the page's
    runs build them (no assertion on speed: that is bench/cartesian.py's)."""
    from app.experiments.task_track import load, resolve
    from app.experiments.task_track.cost import step_costs

    exp, _ = resolve(load("planar2r", x_from="home", x_to=(0.0, 0.2, 1.2), scheme="transpose-jacobian",
                          mode="torque", duration=2.0))
    costs = step_costs(exp, ["inverse-jacobian", "transpose-jacobian", "cartesian-fl", "impedance"], calls=5, rounds=1)
    assert set(costs) == {"inverse-jacobian", "transpose-jacobian", "cartesian-fl", "impedance"}
    assert all(0 < v < 1e5 for v in costs.values())


def test_a_wall_too_stiff_for_the_step_is_refused_with_the_reason():
    """h √(K_e/m) ≥ 0.5 against the tip's lightest inertia at A: refused, naming the period."""
    from app.experiments.task_track import load, resolve
    from app.params import ParamError

    kw = dict(x_from="home", x_to=(0.0, 0.2, 1.2), scheme="impedance", mode="torque", stiffness=1e5)
    resolve(load("planar2r", **kw))                                   # 1 ms resolves it
    with pytest.raises(ParamError, match=r"too stiff for dt = 0.004 s.*period of"):
        resolve(load("planar2r", dt=0.004, period=0.004, **kw))
