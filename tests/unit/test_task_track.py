"""task-track: the end effector along a line or a half circle under the elementary controller
(IGM on one aspect + joint loops), and the course's three Cartesian problems (II.1)."""
import json
import math
from types import SimpleNamespace

import control as ct
import numpy as np
import pinocchio as pin
import pytest

from app import cli
from app.analysis.kinematics import geometry_of
from app.experiments.registry import get
from app.experiments.task_track import (ASPECT, TYPE, WORKSPACE, CartesianPath, PlanError, analyse, load, resolve,
                                        run_job, simulation)
from app.experiments.task_track import watch
from app.experiments.task_track.model import controller_robot, speed_limits
from app.physics.robot import load_robot

PLANAR, PUMA = load_robot("planar2r"), load_robot("puma560")
L1, L2, SHOULDER_Z = 0.5, 0.4, 0.7                 # planar2r.urdf


def planar_fk(q):
    """planar2r's tip from its link lengths, by hand (y, z world)."""
    return np.array([0.0, L1 * math.cos(q[0]) + L2 * math.cos(q[0] + q[1]),
                     SHOULDER_Z + L1 * math.sin(q[0]) + L2 * math.sin(q[0] + q[1])])


def test_registered():
    assert get("task-track") is TYPE
    assert TYPE.controllers == ("igm", "inverse-jacobian", "transpose-jacobian", "cartesian-fl", "impedance")
    assert set(TYPE.references) == {"line", "circle"}


# --- the path -----------------------------------------------------------------------------------
def test_line_is_straight_exact_at_its_ends_and_quintic_in_time():
    A, B, T = np.array([0.0, 0.6, 0.8]), np.array([0.0, 0.2, 1.1]), 0.8
    path = CartesianPath.line(A, B, T)
    t = np.linspace(0.0, 1.2, 2401)
    X, Xd, Xdd = path.sample(t)
    D = B - A
    assert np.max(np.linalg.norm(np.cross(X - A, D), axis=1)) < 1e-15       # every point on the line AB
    assert np.array_equal(X[0], A) and np.array_equal(path.sample([T])[0][0], B)
    assert np.array_equal(X[-1], B)                                          # held after T_move
    for k in (0, t.searchsorted(T), -1):                                     # at rest at both ends
        assert np.all(Xd[k] == 0) and np.all(Xdd[k] == 0)
    speed = np.linalg.norm(Xd, axis=1)
    assert speed.max() == pytest.approx(15 / 8 * np.linalg.norm(D) / T, rel=1e-12)
    assert t[speed.argmax()] == pytest.approx(T / 2)
    fd = np.gradient(X, t, axis=0)                                           # velocity by differences
    assert np.max(np.abs(fd - Xd)[1:-1]) < 1e-4 * speed.max()


def test_half_circle_has_diameter_ab_and_passes_above():
    A, B, T = np.array([0.0, -0.15, 1.3]), np.array([0.0, 0.15, 1.3]), 1.0
    path = CartesianPath.circle(A, B, T, normal=np.array([1.0, 0, 0]), side=np.array([0, 1.0, 0]))
    t = np.linspace(0.0, T, 1001)
    X, Xd, _ = path.sample(t)
    c, rho = (A + B) / 2, 0.15
    assert np.max(np.abs(np.linalg.norm(X - c, axis=1) - rho)) < 1e-15
    assert np.max(np.abs(X[:, 0])) == 0.0                                    # in the arm's plane x = 0
    assert np.allclose(X[0], A, atol=1e-15) and np.allclose(X[-1], B, atol=1e-15)
    assert X[500] == pytest.approx(c + [0, 0, rho])                          # the middle: on top
    assert path.length == pytest.approx(math.pi * rho)
    assert np.linalg.norm(Xd, axis=1).max() == pytest.approx(15 / 8 * math.pi * rho / T, rel=1e-6)
    # off_path: 0 on the arc, δ straight out of it, the distance to A below the chord
    assert np.max(path.off_path(X)) < 1e-15
    assert path.off_path([c + [0, 0, rho + 0.01]])[0] == pytest.approx(0.01)
    assert path.off_path([c + [0.02, 0, rho]])[0] == pytest.approx(0.02)
    assert path.off_path([A + [0, 0, -0.03]])[0] == pytest.approx(0.03)


def test_puma_circle_lies_in_the_vertical_plane_of_ab():
    exp, design = resolve(load("puma560", x_from=(0.40, -0.15, 0.90), x_to=(0.30, 0.20, 0.90), path="circle",
                               orientation=(0.0, 0.8, 0.0)))
    X = design.plan.x
    n = np.cross(np.subtract(exp.x_to, exp.x_from), [0, 0, 1])
    assert np.max(np.abs((X - exp.x_from) @ n)) < 1e-12
    assert X[len(X) // 2][2] == pytest.approx(0.9 + np.linalg.norm(np.subtract(exp.x_to, exp.x_from)) / 2)


# --- q*(t): the IGM on one aspect -------------------------------------------------------------
def test_planar_reference_goes_through_fk_to_the_path():
    a = analyse(load("planar2r", x_from="home", x_to=(0.0, 0.3, 1.2)))
    ref = a.design.plan
    X = np.array([planar_fk(q) for q in ref.q])                             # the hand-written FK
    assert np.max(np.abs(X - ref.x)) < 1e-9
    assert np.all(ref.q[:, 1] < 0)                                           # elbow up, home's aspect
    assert np.allclose(ref.q[0], PLANAR.poses["home"], atol=1e-12)
    h = np.diff(ref.t)[0]
    fd = (ref.q[2:] - ref.q[:-2]) / (2 * h)                                  # q̇* against differences
    assert np.max(np.abs(fd - ref.qd[1:-1])) < 1e-4
    fdd = (ref.qd[2:] - ref.qd[:-2]) / (2 * h)
    assert np.max(np.abs(fdd - ref.qdd[1:-1])) < 1e-3 * np.max(np.abs(ref.qdd))


def test_puma_reference_holds_the_orientation():
    R = pin.rpy.rpyToMatrix(0.0, 0.8, 0.0)
    a = analyse(load("puma560", x_from=(0.40, -0.15, 0.90), x_to=(0.30, 0.20, 0.90), orientation=(0.0, 0.8, 0.0)))
    ref = a.design.plan
    poses = [PUMA.ee_pose(q) for q in ref.q]                                 # pinocchio's FK, not the closed form
    assert max(np.linalg.norm(p - x) for (p, _), x in zip(poses, ref.x)) < 1e-9
    assert max(np.linalg.norm(Rq - R) for _, Rq in poses) < 1e-9
    h = np.diff(ref.t)[0]
    fd = (ref.q[2:] - ref.q[:-2]) / (2 * h)
    assert np.max(np.abs(fd - ref.qd[1:-1])) < 1e-4


def test_speed_limit_is_the_no_load_speed():
    """r × the motor's steady speed per volt (python-control's DC gain of s·Θ_m/V) × v_max."""
    for robot in (PLANAR, PUMA):
        s = ct.tf("s")
        expect = [a.r * a.v_max * ct.dcgain(ct.minreal(s * a.tf_theta_v(), verbose=False)) for a in robot.actuators]
        assert speed_limits(robot) == pytest.approx(expect, rel=1e-9)
    assert speed_limits(PLANAR) == pytest.approx([3.4227, 18.1258], rel=1e-4)


# --- the exact model: the tip follows ----------------------------------------------------------
def test_tip_follows_the_line_within_what_the_joint_errors_allow():
    """Rotating joint 2 by e2 moves the tip by at most l2|e2|, joint 1 by e1 at most (l1 + l2)|e1|:
    |x* − x| ≤ 0.9|e1| + 0.4|e2| at every step once FK(q*) = x*. Computed torque keeps |e| near
    1e-4 rad on this 0.55 m, 1 s line (peak 1.0 m/s), so the tip stays within a millimetre."""
    res, m, _ = run_job(load("planar2r", x_from="home", x_to=(0.0, 0.3, 1.2), joint_law="computed-torque"))
    a = analyse(load("planar2r", x_from="home", x_to=(0.0, 0.3, 1.2)))
    err = np.linalg.norm(a.design.path.sample(res.t)[0] - np.array([planar_fk(q) for q in res.q]), axis=1)
    bound = (L1 + L2) * np.abs(res.error[:, 0]) + L2 * np.abs(res.error[:, 1])
    assert np.all(err <= bound + 1e-12)
    assert m["max_path_error"] == pytest.approx(err.max(), rel=1e-9)
    assert 1e-6 < m["max_path_error"] < 1e-3 and m["stable"] and not m["saturated"]
    assert m["peak_joint_speed"]["simulated"] == pytest.approx(m["peak_joint_speed"]["reference"], rel=0.01)


def test_controller_geometry_has_the_longer_link():
    geom = geometry_of(controller_robot(PLANAR, 0.01))
    assert geom.l1 == pytest.approx(geometry_of(PLANAR).perturbed(l1_error=0.01).l1, abs=1e-15) == 0.51
    assert geometry_of(controller_robot(PUMA, 0.01)).d1 == pytest.approx(geometry_of(PUMA).d1 + 0.01, abs=1e-15)
    assert controller_robot(PLANAR, 0.0) is PLANAR


@pytest.mark.parametrize("law", ["computed-torque", "pd"])
def test_l1_error_moves_the_tip_along_link_1_while_the_joints_see_nothing(law):
    """The controller's IGM solves FK'(q*) = x* with l1 + δ; the arm at q* has its tip δ short along
    link 1: x* − FK(q*) = δ u1(q*). So x* − x = δ u1(q*) + (FK(q*) − FK(q)), the last term within
    the joint-error bound of the test above."""
    d = 0.01
    kw = dict(x_from="home", x_to=(0.0, 0.3, 1.2), joint_law=law)
    res0, m0, _ = run_job(load("planar2r", **kw))
    res, m, _ = run_job(load("planar2r", l1_error=d, **kw))
    a = analyse(load("planar2r", l1_error=d, **kw))
    x_star = a.design.path.sample(res.t)[0]
    x = np.array([planar_fk(q) for q in res.q])
    u1 = np.column_stack([0 * res.t, np.cos(res.q_ref[:, 0]), np.sin(res.q_ref[:, 0])])   # link 1 at q1*
    bound = (L1 + L2) * np.abs(res.error[:, 0]) + L2 * np.abs(res.error[:, 1])
    assert np.all(np.linalg.norm(x_star - x - d * u1, axis=1) <= bound + 1e-9)
    # the joint loops see the same errors (q* moves by up to 0.025 rad, the errors by under 5 %),
    # and what they change moves the tip by far less than δ
    change = np.max(np.abs(res.error - res0.error), axis=0)
    assert np.all(change <= 0.05 * np.array(m0["max_joint_error"]))
    assert (L1 + L2) * change[0] + L2 * change[1] < d / 5
    if law == "computed-torque":            # tight joints: the tip's error is the geometry's δ
        assert m0["final_error"] < 1e-5 and m["final_error"] == pytest.approx(d, rel=1e-3)
        assert m["max_path_error"] == pytest.approx(d, rel=0.05) and m0["max_path_error"] < d / 10


def test_l1_error_on_the_puma_lowers_the_tip_by_it():
    """Link 1 of the PUMA is the column from joint 1 to joint 2 (d1, vertical): the controller
    believes the shoulder δ higher, and the tip ends δ below x*."""
    d = 0.01
    res, m, _ = run_job(load("puma560", x_from=(0.40, -0.15, 0.90), x_to=(0.30, 0.20, 0.90),
                             orientation=(0.0, 0.8, 0.0), joint_law="computed-torque", coulomb=0.0, l1_error=d))
    x_end = PUMA.ee_position(res.q[-1])
    assert np.allclose(np.array([0.30, 0.20, 0.90]) - x_end, [0, 0, d], atol=1e-6)
    assert m["max_orientation_error"] < 1e-3


# --- problem 1: the path leaves the workspace ---------------------------------------------------
def test_line_through_the_planar_hole_is_refused_where_it_enters():
    r_in = math.sqrt(L1**2 + L2**2 + 2 * L1 * L2 * math.cos(math.radians(160)))   # joint 2's ±160° limit
    with pytest.raises(PlanError) as e:
        resolve(load("planar2r", x_from=(0, 0.4, 0.7), x_to=(0, -0.4, 0.7), T_move=1.0))
    err = e.value
    assert err.problem == WORKSPACE and "inside the hole" in str(err)
    assert err.s == pytest.approx((0.4 - r_in) / 0.8, abs=1e-6)
    assert np.allclose(err.point, [0, r_in, 0.7], atol=1e-6)
    assert CartesianPath.line([0, 0.4, 0.7], [0, -0.4, 0.7], 1.0).s_of(err.t) == pytest.approx(err.s, abs=1e-9)
    assert f"s = {err.s:.4f}" in str(err)


def test_half_circle_beyond_the_outer_boundary_is_refused():
    with pytest.raises(PlanError) as e:
        resolve(load("planar2r", x_from=(0, 0.3, 1.3), x_to=(0, 0.7, 1.1), path="circle"))
    assert e.value.problem == WORKSPACE and "outside the outer boundary" in str(e.value)
    assert np.linalg.norm(e.value.point - [0, 0, 0.7]) == pytest.approx(L1 + L2, abs=1e-6)


# --- problem 2: near a singularity --------------------------------------------------------------
def _top_circle(eps, T=0.75, rho=0.15):
    """A half circle of radius rho whose top passes eps under the outer boundary (above the shoulder)."""
    z = SHOULDER_Z + L1 + L2 - rho - eps
    return dict(x_from=(0, -rho, z), x_to=(0, rho, z), path="circle", T_move=T, duration=1.5,
                aspect="elbow up", joint_law="computed-torque")


def test_near_the_stretched_singularity_the_joints_are_asked_too_much():
    """The same half circle 0.1 mm under the stretched arm and 0.3 m lower, in 0.75 s: near the
    boundary the IGM asks joint 1 for more than its motor gives (and q2 reverses at the top), the
    drive saturates and the tip leaves the arc; away from it nothing of the kind."""
    near, far = (analyse(load("planar2r", **_top_circle(eps))) for eps in (1e-4, 0.3))
    limit = speed_limits(PLANAR)
    assert near.peak_speed[0] > limit[0] and near.speed_ratio > 1
    assert np.all(far.peak_speed < limit) and far.speed_ratio < 0.7
    # σ_min along q*: the stretched arm at the top, r = L − ε ⇒ cos q2 from the law of cosines
    q2 = -math.acos(((L1 + L2 - 1e-4) ** 2 - L1**2 - L2**2) / (2 * L1 * L2))
    J = np.array([[-L1 * math.sin(math.pi / 2) - L2 * math.sin(math.pi / 2 + q2), -L2 * math.sin(math.pi / 2 + q2)],
                  [L1 * math.cos(math.pi / 2) + L2 * math.cos(math.pi / 2 + q2), L2 * math.cos(math.pi / 2 + q2)]])
    s_top = np.linalg.svd(J, compute_uv=False)[-1]
    assert s_top < 0.01 and s_top <= near.sigma.least[0] < 1.5 * s_top
    assert [w["kind"] for w in near.warnings] == ["stretched"] and far.warnings == []
    s_near, s_far = (simulation(a) for a in (near, far))
    mn, mf = s_near.metrics, s_far.metrics
    assert mn["saturated"] and mn["saturated_fraction"] > 0.01 and 1 in mn["saturated_joints"]
    assert not mf["saturated"]
    assert mn["peak_joint_speed"]["simulated"][0] <= 1.01 * limit[0]        # the motor's limit holds
    assert [w["kind"] for w in mn["warnings"]] == ["stretched"] and mf["warnings"] == []
    assert mn["min_sigma"] < 0.01 < mf["min_sigma"]
    assert mn["max_off_path"] > 10 * mf["max_off_path"] and mn["max_off_path"] > 1e-3


def test_torque_mode_has_no_speed_limit_of_its_own():
    """The ideal torque drive has no back-emf: on the same near circle joint 1 reaches the 3.82
    rad/s asked (the voltage drive stops at its no-load 3.42), only the torque saturates."""
    a = analyse(load("planar2r", mode="torque", **_top_circle(1e-4)))
    m = simulation(a).metrics
    assert m["peak_joint_speed"]["simulated"][0] > 1.05 * a.limit[0]
    assert m["peak_joint_speed"]["simulated"][0] == pytest.approx(a.peak_speed[0], rel=0.02)
    assert m["saturated"] and "peak_voltage" not in m


def _wrist_crossing(**kw):
    """Tool frame held upright (R = I) while the wrist centre goes from leaning back to leaning
    forward: the forearm passes parallel to the tool axis (q5 = 0) near the middle."""
    A = PUMA.ee_position(np.array([0, 0, 0.5, 0, 0, 0])) + [0, 0.05, 0]
    B = PUMA.ee_position(np.array([0, 0, -0.5, 0, 0, 0])) + [0, 0.05, 0]
    return load("puma560", x_from=tuple(A), x_to=tuple(B), orientation=(0, 0, 0), duration=2.0, **kw)


def test_puma_wrist_flip_on_one_aspect_jumps_and_saturates():
    """On 'no flip' (q5 ≥ 0) the IGM reflects q5 where the natural path would pass through 0, and
    q4, q6 jump by π in one step: a speed of about π/dt that no motor gives. The drive saturates,
    the wrist takes its time, the orientation is lost meanwhile; the tool frame is the wrist centre,
    so its position does not depend on the wrist."""
    a = analyse(_wrist_crossing(joint_law="computed-torque"))
    ref = a.design.plan
    assert np.all(ref.q[:, 4] >= 0)
    steps = np.abs(np.diff(ref.q[:, 3]))
    assert steps.max() == pytest.approx(math.pi, abs=0.05)
    assert a.peak_speed[3] == pytest.approx(steps.max() / a.exp.dt, rel=1e-9) and a.speed_ratio > 100
    m = simulation(a).metrics
    assert m["saturated"] and {4, 6} <= set(m["saturated_joints"])
    assert m["peak_joint_speed"]["simulated"][3] <= 1.01 * a.limit[3]
    assert "wrist" in [w["kind"] for w in m["warnings"]] and m["min_sigma"] < 0.01
    assert m["max_orientation_error"] > 1.0 and m["max_path_error"] < 0.01


def test_puma_approaching_the_stretched_elbow_warns_elbow():
    qA = np.array([0, 0.3, -0.9, 0, 0.8, 0])
    x, R = PUMA.ee_pose(qA)
    B = PUMA.ee_position(PUMA.poses["qs"]) - [1e-4, 0, 0]                    # 0.1 mm short of the stretched arm
    a = analyse(load("puma560", x_from=tuple(x), x_to=tuple(B), orientation=tuple(pin.rpy.matrixToRpy(R)),
                     T_move=0.5, duration=1.5, joint_law="computed-torque"))
    assert a.speed_ratio > 1 and a.warnings[-1]["kind"] == "elbow"
    m = simulation(a).metrics
    assert m["saturated"] and m["warnings"] and m["warnings"][-1]["kind"] == "elbow"


# --- problem 3: BEGIN and END in different aspects ------------------------------------------------
def test_begin_in_another_aspect_than_the_chosen_one_is_refused():
    with pytest.raises(PlanError) as e:
        resolve(load("planar2r", x_from="home", x_to=(0, 0.3, 1.2), aspect="elbow down"))
    assert e.value.problem == ASPECT and e.value.s == 0
    assert "different aspects" in str(e.value) and "'elbow up'" in str(e.value)
    with pytest.raises(PlanError) as e:
        resolve(load("planar2r", x_from=(0, 0.3, 1.2), x_to="home", aspect="elbow down"))
    assert e.value.problem == ASPECT and e.value.s == 1
    assert "END (pose 'home')" in str(e.value) and "different aspects" in str(e.value)


def test_puma_branch_that_ends_on_the_way_is_refused():
    """From a 'right, elbow down, flip' pose the line needs q1 past −160° on that aspect, while the
    left arm reaches the point: no branch of the IGM joins A to B."""
    qa = np.array([-2.407, -1.575, 1.574, 0.165, -1.296, 0.232])
    x, R = PUMA.ee_pose(qa)
    with pytest.raises(PlanError) as e:
        resolve(load("puma560", x_from=tuple(x), x_to=(-0.298, 0.322, 0.933),
                     orientation=tuple(pin.rpy.matrixToRpy(R)), aspect="right, elbow down, flip"))
    err = e.value
    assert err.problem == ASPECT and 0.05 < err.s < 0.1
    assert "q1" in str(err) and "'left, elbow down, flip'" in str(err) and "no branch of the IGM" in str(err)


# --- the warnings' hysteresis ------------------------------------------------------------------------
def test_warnings_enter_below_the_threshold_and_leave_above_1_2_times_it():
    sigma = [0.02, 0.009, 0.011, 0.0095, 0.0125, 0.02, 0.008, 0.009]
    tr = watch.SigmaTrace(np.arange(8) * 0.01, np.array(sigma), tuple("abcdefgh"))
    w = watch.warnings(tr, 0.01)
    assert w == [{"t": 0.01, "t_end": 0.04, "kind": "b", "sigma_min": 0.009},
                 {"t": 0.06, "t_end": None, "kind": "g", "sigma_min": 0.008}]


# --- the protocol ----------------------------------------------------------------------------------
def test_protocol_members_and_quantities():
    a = analyse(load("planar2r", x_from="home", x_to=(0, 0.3, 1.2), duration=1.2))
    s = simulation(a, run_job(a.exp, a.design))
    assert s.t.shape[0] == s.q.shape[0] == s.x.shape[0]
    q = TYPE.quantities
    assert q["max_path_error"].get(a, s) == s.metrics["max_path_error"]
    assert q["peak_joint_speed_j2"].get(a, s) == s.metrics["peak_joint_speed"]["simulated"][1]
    assert q["joint_speed_limit_j1"].get(a, None) == pytest.approx(3.4227, rel=1e-4)
    assert q["peak_joint_speed_j3"].get(a, s) is None and q["max_orientation_error"].get(a, s) is None
    assert q["saturated"].get(a, s) == 0.0 and q["speed_ratio"].get(a, None) == pytest.approx(a.speed_ratio)
    v = TYPE.values_of(a)
    assert v["Kp"] == pytest.approx(a.design.loops[0].Kp) and v["aspect"] == "elbow up" and v["path"] == "line"
    lesson = SimpleNamespace(robot="planar2r", scenario=SimpleNamespace(
        controller="igm", reference="circle", start_pose="home", target_pose=(0.0, 0.3, 1.2), duration=1.5,
        fixed=(("joint_law", "computed-torque"),)))
    exp = TYPE.from_lesson(lesson, {"T_move": 0.8, "l1_error": 0.005})
    assert (exp.path, exp.joint_law, exp.T_move, exp.l1_error, exp.x_to, exp.duration) == \
        ("circle", "computed-torque", 0.8, 0.005, (0.0, 0.3, 1.2), 1.5)


# --- the command line ---------------------------------------------------------------------------
def _run(capsys, *argv):
    try:
        code = cli.main(["run", "task-track", *argv])
    except SystemExit as e:                  # argparse's own refusal of a choice
        code = e.code
    out = capsys.readouterr()
    return code, out.out, out.err


def test_cli_json(capsys):
    code, out, _ = _run(capsys, "--robot", "planar2r", "--from", "home", "--to", "0,0.3,1.2", "--duration", "1.5",
                        "--set", "Kp=5,6", "--set", "l1_error=0.01", "--json")
    assert code == 0
    d = json.loads(out)
    assert {"params", "analysis", "metrics", "cost", "units"} <= set(d)
    p, an, m = d["params"], d["analysis"], d["metrics"]
    assert p["Kp"] == [5.0, 6.0] and p["l1_error"] == 0.01 and p["aspect"] == "elbow up"
    assert p["A"] == pytest.approx(planar_fk(PLANAR.poses["home"]).tolist()) and p["B"] == [0.0, 0.3, 1.2]
    assert an["peak_path_speed"] == pytest.approx(15 / 8 * an["path_length"] / p["T_move"])
    assert len(an["peak_reference_speed"]) == 2 and an["joint_speed_limit"] == pytest.approx([3.4227, 18.1258], rel=1e-4)
    for key in ("max_path_error", "final_error", "max_off_path", "min_sigma", "saturated_fraction"):
        assert isinstance(m[key], float)
    assert isinstance(m["stable"], bool) and isinstance(m["saturated"], bool) and isinstance(m["warnings"], list)
    assert set(m["peak_joint_speed"]) == {"reference", "simulated", "limit"}
    assert d["cost"]["us_per_step"] > 0


def test_cli_summary_lists_the_warnings(capsys):
    code, out, _ = _run(capsys, "--robot", "planar2r", "--path", "circle", "--from", "0,-0.15,1.4499",
                        "--to", "0,0.15,1.4499", "--joint-law", "computed-torque", "--set", "T_move=0.75",
                        "--duration", "1.5")
    assert code == 0 and "warning: stretched singularity from" in out and "saturated=True" in out


@pytest.mark.parametrize("argv, words", [
    (["--from", "0,0.4,0.7", "--to", "0,-0.4,0.7"], ["leaves the workspace", "inside the hole", "s = 0.2691"]),
    (["--from", "home", "--to", "0,0.3,1.2", "--aspect", "elbow down"], ["different aspects", "'elbow up'"]),
    (["--from", "home", "--to", "0,0.3,1.2", "--aspect", "left"], ["elbow up", "elbow down"]),
    (["--from", "home", "--to", "0,0.3,1.2", "--orientation", "0,0,0"], ["planar arm", "orientation"]),
    (["--from", "home", "--to", "0,2,0.7"], ["B = (0.0000, 2.0000, 0.7000) m", "outside the outer boundary"]),
    (["--from", "home", "--to", "qz"], ["unknown pose 'qz'", "stretched"]),
    (["--from", "home", "--to", "1,2,3,4"], ["3 finite coordinates"]),
    (["--from", "home", "--to", "home"], ["same point"]),
    (["--from", "home", "--to", "0,0.3,1.2", "--set", "T_move=3"], ["longer than the run"]),
    (["--from", "home", "--to", "0,0.3,1.2", "--set", "l1_error=1"], ["-0.2", "0.2"]),
    (["--from", "home", "--to", "0,0.3,1.2", "--set", "bogus=1"], ["l1_error", "T_move"]),
    (["--from", "home", "--to", "0,0.3,1.2", "--path", "spline"], ["line", "circle"]),
])
def test_cli_refusals_exit_2(capsys, argv, words):
    code, out, err = _run(capsys, "--robot", "planar2r", *argv)
    assert code == 2 and out == ""
    for w in words:
        assert w in err
