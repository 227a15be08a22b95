"""Kinematics (app.analysis.kinematics) against independent computations: a standard-DH chain
written here from the published PUMA 560 table, the planar 2R closed forms, finite differences
of FK, and the robots' pinocchio frames. Tolerances are stated where they are used."""
from __future__ import annotations

import math

import numpy as np
import pytest

import app.analysis.kinematics as K
from app.analysis.kinematics.reasons import HOLE, LIMIT, OFF_PLANE, OUTSIDE

PI = math.pi
# Corke & Armstrong-Hélouvry, ICRA 1994, standard DH rows (d, a, α) — the numbers of the paper,
# not read from our URDF, so the URDF and the code that reads it are both checked.
PUMA_DH = [(0.67183, 0.0, PI / 2), (0.0, 0.4318, 0.0), (0.15005, 0.0203, -PI / 2),
           (0.4318, 0.0, PI / 2), (0.0, 0.0, -PI / 2), (0.0, 0.0, 0.0)]
D1, A2, D3, A3, D4 = 0.67183, 0.4318, 0.15005, 0.0203, 0.4318
BETA = math.atan2(D4, A3)              # the forearm's angle from x3: elbow stretched at q3 = −β
L1, L2, SHOULDER_Z = 0.5, 0.4, 0.7     # planar2r.urdf (and the notes)
QN = np.array([0, PI / 4, PI, 0, PI / 4, 0])


def dh_frames(q):
    """Frames 0..6 of the published table: A_i = Rz(θ)·Tz(d)·Tx(a)·Rx(α)."""
    T, out = np.eye(4), [np.eye(4)]
    for qi, (d, a, al) in zip(q, PUMA_DH):
        c, s, ca, sa = math.cos(qi), math.sin(qi), math.cos(al), math.sin(al)
        T = T @ np.array([[c, -s * ca, s * sa, a * c], [s, c * ca, -c * sa, a * s],
                          [0, sa, ca, d], [0, 0, 0, 1.0]])
        out.append(T)
    return out


def dh_jacobian(q):
    """The textbook geometric Jacobian: column i = [z_{i−1} × (o_6 − o_{i−1}); z_{i−1}]."""
    F = dh_frames(q)
    o6 = F[6][:3, 3]
    return np.array([np.concatenate([np.cross(F[i][:3, 2], o6 - F[i][:3, 3]), F[i][:3, 2]])
                     for i in range(6)]).T


def planar_tip(q):
    q1, q12 = q[0], q[0] + q[1]
    return np.array([0.0, L1 * math.cos(q1) + L2 * math.cos(q12),
                     SHOULDER_Z + L1 * math.sin(q1) + L2 * math.sin(q12)])


def wrapped(d):
    return np.remainder(np.asarray(d) + PI, 2 * PI) - PI


def random_q(robot, rng, n):
    return robot.q_lower + (robot.q_upper - robot.q_lower) * rng.random((n, robot.nq))


def generic_puma_poses(puma, n, seed=0):
    """Joint values within the limits, each at least ~3° from every singularity (measures
    computed here from the table, not by the code under test)."""
    rng, out = np.random.default_rng(seed), []
    while len(out) < n:
        q = random_q(puma, rng, 1)[0]
        r = A2 * math.cos(q[1]) + A3 * math.cos(q[1] + q[2]) - D4 * math.sin(q[1] + q[2])
        if abs(math.sin(q[4])) > 0.05 and abs(math.sin(q[2] + BETA)) > 0.05 and abs(r) > 0.05:
            out.append(q)
    return out


# --- geometry read from the model -----------------------------------------------------------
def test_geometry_is_read_from_the_joint_placements(planar, puma):
    g = K.geometry_of(planar)
    assert (g.l1, g.l2) == pytest.approx((L1, L2), abs=1e-15)
    np.testing.assert_allclose(g.base, [0, 0, SHOULDER_Z], atol=1e-15)
    np.testing.assert_allclose([g.axis, g.e1, g.e2], [[1, 0, 0], [0, 1, 0], [0, 0, 1]], atol=1e-15)
    p = K.geometry_of(puma)
    assert (p.d1, p.a2, p.d3, p.a3, p.d4) == pytest.approx((D1, A2, D3, A3, D4), abs=1e-15)
    np.testing.assert_allclose(p.tool, np.eye(4), atol=1e-15)   # tool = DH frame 6


def test_a_robot_of_another_structure_is_refused(pendulum):
    with pytest.raises(K.KinematicsError, match="no closed-form kinematics"):
        K.geometry_of(pendulum)


# --- forward kinematics and J -----------------------------------------------------------------
def test_fk_matches_the_published_dh_chain_and_the_planar_formula(planar, puma):
    rng = np.random.default_rng(1)
    for q in random_q(puma, rng, 50):
        x, R = K.ee_pose(puma, q)
        T = dh_frames(q)[6]
        np.testing.assert_allclose(x, T[:3, 3], atol=1e-12)
        np.testing.assert_allclose(R, T[:3, :3], atol=1e-12)
        xg, Rg = K.geometry_of(puma).fk(q)           # the IGM's own FK, used for its checks
        np.testing.assert_allclose(xg, T[:3, 3], atol=1e-12)
        np.testing.assert_allclose(Rg, T[:3, :3], atol=1e-12)
    for q in random_q(planar, rng, 50):
        np.testing.assert_allclose(K.ee_pose(planar, q)[0], planar_tip(q), atol=1e-12)
        np.testing.assert_allclose(K.geometry_of(planar).fk(q), planar_tip(q), atol=1e-12)


@pytest.mark.parametrize("name", ["planar", "puma"])
def test_jacobian_is_the_central_difference_of_fk(name, request):
    """Linear rows: (x(q + h e_i) − x(q − h e_i)) / 2h; angular rows: ω from R₊ R₋ᵀ ≈ exp(2h[ω]×)
    (world axes). h = 1e-5: truncation ~h² ≈ 1e-10, rounding ~1e-16/h ≈ 1e-11; tol 1e-8."""
    robot = request.getfixturevalue(name)
    h = 1e-5
    for q in random_q(robot, np.random.default_rng(2), 20):
        J = K.jacobian(robot, q)
        assert J.shape == (6, robot.nq)
        for i in range(robot.nq):
            e = np.zeros(robot.nq)
            e[i] = h
            (xp, Rp), (xm, Rm) = K.ee_pose(robot, q + e), K.ee_pose(robot, q - e)
            np.testing.assert_allclose(J[:3, i], (xp - xm) / (2 * h), atol=1e-8)
            S = Rp @ Rm.T
            w = np.array([S[2, 1] - S[1, 2], S[0, 2] - S[2, 0], S[1, 0] - S[0, 1]]) / 2
            np.testing.assert_allclose(J[3:, i], w / (2 * h), atol=1e-8)


def test_planar_jacobian_and_manipulability_are_the_closed_forms(planar):
    """In-plane rows (ẏ, ż): J = [[−l1 s1 − l2 s12, −l2 s12], [l1 c1 + l2 c12, l2 c12]],
    det J = l1 l2 sin q2, w = l1 l2 |sin q2| (1e-12)."""
    for q1, q2 in random_q(planar, np.random.default_rng(3), 30):
        s1, c1, s12, c12 = math.sin(q1), math.cos(q1), math.sin(q1 + q2), math.cos(q1 + q2)
        Jt = K.task_jacobian(planar, [q1, q2])
        np.testing.assert_allclose(Jt, [[-L1 * s1 - L2 * s12, -L2 * s12],
                                        [L1 * c1 + L2 * c12, L2 * c12]], atol=1e-12)
        assert np.linalg.det(Jt) == pytest.approx(L1 * L2 * math.sin(q2), abs=1e-12)
        w = L1 * L2 * abs(math.sin(q2))
        assert K.manipulability(planar, [q1, q2]) == pytest.approx(w, abs=1e-12)
        assert K.translational_manipulability(planar, [q1, q2]) == pytest.approx(w, abs=1e-12)
        assert np.prod(K.singular_values(planar, [q1, q2])) == pytest.approx(w, abs=1e-12)


def test_puma_manipulability_at_qn_is_the_published_number(puma):
    """The notes: w = 0.0786 and √det(J_v J_vᵀ) = 0.1112 at qn. The textbook Jacobian of the
    published DH chain gives the same (1e-9), and both round to those 3 significant digits."""
    J = dh_jacobian(QN)
    np.testing.assert_allclose(K.jacobian(puma, QN), J, atol=1e-12)
    w, wv = math.sqrt(np.linalg.det(J @ J.T)), math.sqrt(np.linalg.det(J[:3] @ J[:3].T))
    assert K.manipulability(puma, QN) == pytest.approx(w, abs=1e-9)
    assert K.translational_manipulability(puma, QN) == pytest.approx(wv, abs=1e-9)
    assert round(w, 4) == 0.0786 and round(wv, 4) == 0.1112
    assert np.prod(K.singular_values(puma, QN)) == pytest.approx(w, rel=1e-9)


# --- inverse geometric model --------------------------------------------------------------------
def test_planar_igm_gives_two_solutions_that_reach_the_point(planar):
    g = K.geometry_of(planar)
    for q in random_q(planar, np.random.default_rng(4), 200):
        if abs(math.sin(q[1])) < 1e-3:
            continue
        res = K.inverse_of(planar, q)
        assert res.reachable and len(res.solutions) == 2
        assert sorted(s.aspect for s in res.solutions) == ["elbow down", "elbow up"]
        for s in res.solutions:
            np.testing.assert_allclose(planar_tip(s.q), planar_tip(q), atol=1e-9)
            assert s.miss <= 1e-9 and s.usable
        assert any(np.all(np.abs(wrapped(s.q - q)) < 1e-9) for s in res.solutions)
        assert K.reachable(g, planar_tip(q)) == (True, None)


def test_planar_aspect_is_the_side_of_the_elbow(planar):
    """elbow up ⇔ the elbow on the counter-clockwise side (about +x) of the shoulder→tip line
    ⇔ q2 < 0: the cross product of pinocchio's frame positions, not the code's formula."""
    rng = np.random.default_rng(5)
    for q in random_q(planar, rng, 100):
        for s in K.inverse_of(planar, q).solutions:
            frames = dict(planar.fk(s.q))
            S, E = frames["link1"][:3, 3], frames["link2"][:3, 3]
            tip = planar.ee_position(s.q)
            ccw = np.cross(tip - S, E - S)[0] > 0
            assert (s.aspect == "elbow up") == ccw == (s.q[1] < 0)


def test_puma_igm_gives_eight_solutions_that_reach_the_pose(puma):
    """Every solution's pinocchio FK equals the target within 1e-9 (m, and rad as ‖ΔR‖_F/√2),
    the eight are distinct, each aspect once, q itself among them."""
    for q in generic_puma_poses(puma, 150):
        x, R = puma.ee_pose(q)
        res = K.inverse_of(puma, q)
        assert len(res.solutions) == 8
        assert len({s.aspect for s in res.solutions}) == 8
        for s in res.solutions:
            xs, Rs = puma.ee_pose(s.q)
            assert np.linalg.norm(xs - x) < 1e-9
            assert np.linalg.norm(Rs - R) / math.sqrt(2) < 1e-9
        for a, b in zip(res.solutions, res.solutions[1:]):
            assert np.max(np.abs(wrapped(a.q - b.q))) > 1e-6
        assert any(np.all(np.abs(wrapped(s.q - q)) < 1e-8) for s in res.solutions)


def test_puma_aspects_are_what_the_pose_looks_like(puma):
    """Checked on pinocchio's frames: right ⇔ the wrist centre in front of the plane of axes
    1 and 2; elbow up ⇔ axis 3 above the line from axis 2 to the wrist centre (up = axis 1);
    no flip ⇔ q5 > 0, and a flip is (q4 + π, −q5, q6 + π) of the same arm."""
    for q in generic_puma_poses(puma, 40, seed=1):
        sols = K.inverse_of(puma, q).solutions
        for s in sols:
            F = dict(puma.fk(s.q))
            o1, axis2 = F["link2"][:3, 3], F["link2"][:3, 2]
            elbow, wrist = F["link3"][:3, 3], F["link5"][:3, 3]
            x1, up = np.cross([0, 0, 1.0], axis2), np.array([0, 0, 1.0])
            Xw, Yw = (wrist - o1) @ x1, (wrist - o1) @ up
            Xe, Ye = (elbow - o1) @ x1, (elbow - o1) @ up
            arm, elbow_label, wrist_label = s.aspect.split(", ")
            assert (arm == "right") == (Xw > 0)
            assert (elbow_label == "elbow up") == (Ye > Xe * Yw / Xw)
            assert (wrist_label == "no flip") == (s.q[4] > 0)
        by_aspect = {s.aspect: s.q for s in sols}
        for arm in ("right", "left"):
            for elbow in ("elbow up", "elbow down"):
                a, b = by_aspect[f"{arm}, {elbow}, no flip"], by_aspect[f"{arm}, {elbow}, flip"]
                np.testing.assert_allclose(wrapped(b - a - [0, 0, 0, PI, 0, PI])[[0, 1, 2, 3, 5]],
                                           0, atol=1e-9)
                assert b[4] == pytest.approx(-a[4], abs=1e-12)


def test_puma_solutions_beyond_a_limit_are_kept_and_say_which(puma):
    """qn's own solution has q3 = π, beyond ±135°: it is among the eight, flagged by name."""
    res = K.inverse_of(puma, QN)
    assert len(res.solutions) == 8 and res.reachable
    own = next(s for s in res.solutions if np.all(np.abs(wrapped(s.q - QN)) < 1e-9))
    assert not own.within_limits and own.reason.startswith(LIMIT) and "q3" in own.reason
    for s in res.solutions:
        inside = np.all((s.q >= puma.q_lower - 1e-9) & (s.q <= puma.q_upper + 1e-9))
        assert s.within_limits == inside


def test_unreachable_planar_targets_say_why(planar):
    g = K.geometry_of(planar)
    inner = math.sqrt(L1**2 + L2**2 + 2 * L1 * L2 * math.cos(math.radians(160)))
    assert inner == pytest.approx(0.1847, abs=5e-5)      # the notes' number

    def at(r, angle=0.3, off=0.0):
        return np.array([off, r * math.cos(angle), SHOULDER_Z + r * math.sin(angle)])

    assert K.reachable(g, at(0.95)) == (False, OUTSIDE)
    assert K.reachable(g, at(0.05)) == (False, HOLE)                 # inside |l1 − l2| = 0.1
    res = K.inverse(g, at(0.15))                                     # 0.1 < r < 0.1847
    assert res.reason == HOLE and len(res.solutions) == 2
    assert all(not s.within_limits and "q2" in s.reason for s in res.solutions)
    assert K.reachable(g, at(inner + 1e-6)) == (True, None)
    assert K.reachable(g, at(inner - 1e-6)) == (False, HOLE)
    assert K.reachable(g, at(0.5, off=0.01)) == (False, OFF_PLANE)
    narrow = type(g)(g.l1, g.l2, g.base, g.axis, g.e1, np.array([0.0, g.lower[1]]),
                     np.array([1.2, g.upper[1]]))                   # q1 in [0, 1.2] rad only
    assert K.reachable(narrow, at(0.6, angle=-1.0)) == (False, LIMIT)
    assert K.reachable(narrow, at(0.6, angle=0.3)) == (True, None)


def test_unreachable_puma_targets_say_why(puma):
    g = K.geometry_of(puma)
    assert K.inverse(g, [1.5, 0, D1], np.eye(3)).reason == OUTSIDE   # reach √(0.864² + d3²)
    assert K.inverse(g, [0.05, 0, 0.7], np.eye(3)).reason == HOLE    # within d3 of axis 1
    res = K.inverse(g, [0.3, -0.15, 0.1], np.eye(3))                 # low, tool pointing up
    assert res.reason == LIMIT and len(res.solutions) == 8
    for s in res.solutions:      # each one has a joint beyond its limit, modulo 2π
        ok = [any(lo - 1e-9 <= v + 2 * PI * k <= hi + 1e-9 for k in (-1, 0, 1))
              for v, lo, hi in zip(s.q, puma.q_lower, puma.q_upper)]
        assert not all(ok)
    with pytest.raises(K.KinematicsError, match="rotation"):
        K.inverse(g, [0.5, 0, 0.5])


def test_a_perturbed_link_length_moves_the_model_not_the_robot(planar):
    """The model's l1 + 1 cm: its IGM reaches the target in its own FK, and the true arm at
    those joint values misses by up to that 1 cm (exactly the link's 1 cm along link 1)."""
    g = K.geometry_of(planar)
    wrong = g.perturbed(l1_error=0.01)
    assert (wrong.l1, wrong.l2, g.l1) == pytest.approx((L1 + 0.01, L2, L1), abs=1e-15)
    assert K.annulus(wrong).outer == pytest.approx(0.91, abs=1e-12)
    target = planar_tip([0.4, -1.2])
    for s in K.inverse(wrong, target).solutions:
        np.testing.assert_allclose(wrong.fk(s.q), target, atol=1e-9)
        assert np.linalg.norm(planar_tip(s.q) - target) == pytest.approx(0.01, abs=1e-12)


# --- workspace -------------------------------------------------------------------------------------
def test_planar_annulus_comes_from_the_limits(planar):
    g = K.geometry_of(planar)
    a = K.annulus(g)
    assert a.outer == pytest.approx(L1 + L2, abs=1e-12)
    assert a.inner_free == pytest.approx(abs(L1 - L2), abs=1e-12)
    assert a.inner == pytest.approx(math.sqrt(L1**2 + L2**2 + 2 * L1 * L2 * math.cos(g.upper[1])),
                                    abs=1e-12)
    free = type(g)(g.l1, g.l2, g.base, g.axis, g.e1, np.array([-PI, -PI]), np.array([PI, PI]))
    assert K.annulus(free).inner == pytest.approx(abs(L1 - L2), abs=1e-12)
    bent = type(g)(g.l1, g.l2, g.base, g.axis, g.e1, np.array([-PI, 0.5]), np.array([PI, 2.0]))
    assert K.annulus(bent).outer == pytest.approx(
        math.sqrt(L1**2 + L2**2 + 2 * L1 * L2 * math.cos(0.5)), abs=1e-12)


def test_puma_sampled_workspace_lies_within_its_bounds(puma):
    """The wrist centre is never nearer the shoulder than d3 (the offset) nor farther than
    √((a2 + L3)² + d3²); 4000 samples come within 2 % of the far bound."""
    w = K.sample_workspace(puma, n=4000)
    far = math.hypot(A2 + math.hypot(A3, D4), D3)
    assert w.points.shape == (4000, 3)
    assert D3 - 1e-12 <= w.r_min and w.r_max <= far + 1e-12 and w.r_max > 0.98 * far


# --- singularities ---------------------------------------------------------------------------------
def test_planar_singularities_by_kind(planar):
    for q1 in (-2.0, 0.3, 1.7):
        s = K.singularity(planar, [q1, 0.0])
        assert s.kind == "stretched" and s.sigma_min < 1e-12
        radial = np.array([0, math.cos(q1), math.sin(q1)])       # along the stretched arm
        assert abs(s.direction[:3] @ radial) == pytest.approx(1, abs=1e-12)
        assert np.allclose(s.direction[3:], 0)
        f = K.singularity(planar, [q1, PI])                      # beyond the limit, as a value
        assert f.kind == "folded" and f.sigma_min < 1e-12
        assert abs(f.direction[:3] @ radial) == pytest.approx(1, abs=1e-12)
    assert K.singularity(planar, planar.q_home()) is None        # σ_min = 0.286 there
    q, note = K.singular_pose(planar, "folded")                  # ±160° keeps it from folding
    assert q[1] == pytest.approx(planar.q_upper[1]) and "beyond the limits" in note
    assert K.singularity(planar, q) is None                      # σ_min = 0.168 at 160°


def _left_null(J, u, sigma):
    assert np.linalg.norm(J.T @ u) == pytest.approx(sigma, abs=1e-12)
    assert np.linalg.norm(u) == pytest.approx(1, abs=1e-12)


def test_puma_elbow_singularity(puma):
    """Arm stretched (q3 = −β): joints 2 and 3 move the wrist centre only across the line ℓ
    from axis 2 to it; joint 1 adds d3 x1 − r z1 (the shoulder offset), so the lost direction
    lies in the plane of ℓ and axis 2, mostly along ℓ, a pure translation."""
    q = np.array([0.3, 0.5, -BETA, 0.2, 0.7, 0.1])
    s = K.singularity(puma, q)
    assert s.kind == "elbow" and s.sigma_min < 1e-12
    F = dict(puma.fk(q))
    axis2, line = F["link2"][:3, 2], F["link5"][:3, 3] - F["link2"][:3, 3]
    line -= (line @ axis2) * axis2
    line /= np.linalg.norm(line)
    assert abs(s.direction[:3] @ np.cross(axis2, line)) < 1e-9
    assert abs(s.direction[:3] @ line) > 0.9
    assert np.linalg.norm(s.direction[3:]) < 1e-9
    _left_null(K.jacobian(puma, q), s.direction, s.sigma_min)


def test_puma_shoulder_singularity(puma):
    """Wrist centre in the plane of axes 1 and 2 (r = 0): it cannot move along axis 2."""
    q3 = 0.4
    A = A2 + A3 * math.cos(q3) - D4 * math.sin(q3)
    B = A3 * math.sin(q3) + D4 * math.cos(q3)
    q = np.array([-0.6, math.atan2(A, B), q3, 0.3, 0.9, 0.2])
    s = K.singularity(puma, q)
    assert s.kind == "shoulder" and s.sigma_min < 1e-12
    axis2 = dict(puma.fk(q))["link2"][:3, 2]
    assert abs(s.direction[:3] @ axis2) == pytest.approx(1, abs=1e-9)
    _left_null(K.jacobian(puma, q), s.direction, s.sigma_min)


def test_puma_wrist_singularity(puma):
    """q5 = 0: axes 4 and 6 aligned, the tool cannot turn about axis4 × axis5."""
    q = np.array([0.2, 0.4, 0.3, 0.5, 0.0, -0.7])
    s = K.singularity(puma, q)
    assert s.kind == "wrist" and s.sigma_min < 1e-12
    F = dict(puma.fk(q))
    lost = np.cross(F["link4"][:3, 2], F["link5"][:3, 2])
    w = s.direction[3:] / np.linalg.norm(s.direction[3:])
    assert abs(w @ lost) == pytest.approx(1, abs=1e-9)
    _left_null(K.jacobian(puma, q), s.direction, s.sigma_min)
    near = K.singularity(puma, q + [0, 0, 0, 0, 0.004, 0])       # |sin q5| = 0.004
    assert near.kind == "wrist" and 0 < near.sigma_min < K.THRESHOLD


def test_puma_named_poses(puma):
    """qn is not singular (σ_min = 0.231); qz, qr, qs have q5 = 0 (wrist), qr and qs also near
    the elbow (and qr the shoulder) singularity, which their measures show."""
    assert K.singularity(puma, QN) is None
    assert K.singular_values(puma, QN)[-1] == pytest.approx(0.231, abs=5e-4)
    for name in ("qz", "qr", "qs"):
        s = K.singularity(puma, puma.poses[name])
        assert s.kind == "wrist" and s.sigma_min < 1e-12
    m = K.singularity(puma, puma.poses["qr"]).measures
    assert m["elbow"] == pytest.approx(abs(math.cos(BETA)), abs=1e-12)   # q3 = −π/2, not −β
    assert m["shoulder"] == pytest.approx(A3 / (A2 + math.hypot(A3, D4)), abs=1e-12)


def test_on_two_singularities_at_once_the_arm_kind_is_named(puma):
    s = K.singularity(puma, [0.3, 0.5, -BETA, 0.2, 0.0, 0.1])    # stretched and q5 = 0
    assert s.kind == "elbow" and s.measures["wrist"] == 0.0


def test_puma_igm_with_a_tool_offset(puma):
    """A tool 0.1 m out along z6 and turned 0.3 rad about x6 (the PUMA file has none): FK is
    the published chain times the tool, and the IGM, which goes back to the wrist centre
    through the tool, still returns q among eight solutions."""
    from dataclasses import replace

    c, s = math.cos(0.3), math.sin(0.3)
    tool = np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0.1], [0, 0, 0, 1.0]])
    g = replace(K.geometry_of(puma), tool=tool)
    for q in generic_puma_poses(puma, 30, seed=2):
        T = dh_frames(q)[6] @ tool
        x, R = g.fk(q)
        np.testing.assert_allclose(x, T[:3, 3], atol=1e-12)
        res = K.inverse(g, T[:3, 3], T[:3, :3])
        assert len(res.solutions) == 8 and all(s.miss < 1e-9 for s in res.solutions)
        assert any(np.all(np.abs(wrapped(s.q - q)) < 1e-8) for s in res.solutions)
