"""arm-pose (app/experiments/arm_pose) and the II.1 lesson workspace-planar against the planar 2R's
closed forms: J = [[−l1 s1 − l2 s12, −l2 s12], [l1 c1 + l2 c12, l2 c12]] in the arm's (y, z)
plane, σ1 σ2 = l1 l2 |sin q2|, the tip's reach √(l1² + l2² + 2 l1 l2 cos q2); each exercise passed
by the understanding it asks for and failed just beside it; the CLI's JSON and its refusals."""
from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from app.experiments.arm_pose import analyse, load
from app.experiments.arm_pose.protocol import warning_q2
from app.physics.robot import load_robot
from exercise_probe import passes

L1, L2 = 0.5, 0.4
SHOULDER = np.array([0.0, 0.0, 0.7])
PLANAR = load_robot("planar2r")


def closed_form_J(q1: float, q2: float) -> np.ndarray:
    """The tip's (y, z) velocity against (q̇1, q̇2), angles from the plane's y axis."""
    s1, c1, s12, c12 = math.sin(q1), math.cos(q1), math.sin(q1 + q2), math.cos(q1 + q2)
    return np.array([[-L1 * s1 - L2 * s12, -L2 * s12], [L1 * c1 + L2 * c12, L2 * c12]])


@pytest.mark.parametrize("q", [(0.3, -1.0), (-2.0, 0.4), (1.1, 2.5), (0.0, 1e-3)])
def test_pose_analysis_is_the_closed_form(q):
    a = analyse(load("planar2r", q=q))
    assert np.allclose(a.sigma, np.linalg.svd(closed_form_J(*q), compute_uv=False), atol=1e-12)
    assert a.manipulability == pytest.approx(L1 * L2 * abs(math.sin(q[1])), abs=1e-12)
    assert np.linalg.norm(a.x - SHOULDER) == pytest.approx(math.sqrt(L1**2 + L2**2 + 2 * L1 * L2 * math.cos(q[1])))
    assert (a.singular is not None) == (a.sigma_min < a.exp.threshold)
    assert a.aspect == ("elbow up" if q[1] < 0 else "elbow down") or a.singular is not None


def test_igm_of_b_gives_both_aspects_each_at_b():
    a = analyse(load("planar2r", q=(0.3, -1.0), target=(0.0, 0.45, 1.3)))
    sols = {s.aspect: s.q for s in a.ik.solutions}
    assert set(sols) == {"elbow up", "elbow down"}
    for q in sols.values():
        assert np.allclose(PLANAR.ee_position(q), a.B, atol=1e-9)
    assert sols["elbow up"][1] == pytest.approx(-sols["elbow down"][1])


def test_out_of_reach_reasons_and_limits():
    hole = analyse(load("planar2r", target=(0.0, 0.1, 0.75)))
    assert hole.ik.reason == "inside the hole" and np.linalg.norm(hole.B - SHOULDER) < 0.1847
    far = analyse(load("planar2r", target=(0.0, 0.9, 1.6)))
    assert far.ik.reason == "outside the outer boundary"
    with pytest.raises(Exception, match="beyond joint 2's limits"):
        analyse(load("planar2r", q=(0.0, 3.0)))


def test_warning_q2_against_an_independent_bisection():
    def smin(q2):
        return np.linalg.svd(closed_form_J(0.0, q2), compute_uv=False)[-1]
    lo, hi = 0.0, math.pi / 2
    for _ in range(60):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if smin(mid) < 0.05 else (lo, mid)
    assert warning_q2(PLANAR, 0.05) == pytest.approx(lo, abs=1e-9)
    assert warning_q2(load_robot("puma560"), 0.05) is None


LESSON = "workspace-planar"


def test_ex1_the_hole_passes_inside_the_inner_circle_only():
    assert passes(LESSON, 0, target_y=0.1, target_z=0.75)        # 0.11 m from the shoulder
    assert not passes(LESSON, 0, target_y=0.1, target_z=0.95)    # 0.27 m: in the ring


def test_ex2_the_largest_manipulability_is_at_a_right_angle():
    assert passes(LESSON, 1, q2=math.pi / 2) and passes(LESSON, 1, q2=-1.5)
    assert not passes(LESSON, 1, q2=1.4)                         # w = 0.2 sin 1.4 = 0.197


def test_ex3_the_other_aspect_is_the_other_igm_solution():
    B = np.array([0.0, 0.78, 0.59])
    sols = {s.aspect: s.q for s in analyse(load("planar2r", target=tuple(B))).ik.solutions}
    down = np.round(sols["elbow down"], 3)
    assert passes(LESSON, 2, q1=float(down[0]), q2=float(down[1]))
    up = np.round(sols["elbow up"], 3)
    assert not passes(LESSON, 2, q1=float(up[0]), q2=float(up[1]))   # at B, but elbow up
    assert not passes(LESSON, 2, q1=float(down[0]) + 0.01, q2=float(down[1]))   # elbow down, 5 mm off


def test_ex4_the_warnings_edge_is_typed():
    edge = warning_q2(PLANAR, 0.05)
    assert 0.2 < edge < 0.3
    assert passes(LESSON, 3, answer=edge + 0.005)
    assert not passes(LESSON, 3, answer=edge + 0.02)


def run_cli(*args) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "app.cli", "run", "arm-pose", *args], capture_output=True, text=True,
                          timeout=120)


def test_cli_json_and_refusals():
    p = run_cli("--robot", "planar2r", "--q=0.3,0", "--target", "0,0.05,0.72", "--json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert out["singularity"]["kind"] == "stretched" and out["singularity"]["sigma_min"] < 1e-12
    assert out["target"]["reachable"] is False and out["target"]["reason"] == "inside the hole"
    p = run_cli("--robot", "planar2r", "--q=0,3")
    assert p.returncode == 2 and "beyond joint 2's limits" in p.stderr


def test_sigma_chart_draws_the_closed_form_and_validates():
    import plotly.graph_objects as go

    from app.figures.kinematics import sigma_against_q2_spec
    from app.analysis.kinematics import manipulability, singular_values

    grid = np.linspace(-2.79, 2.79, 101)
    sig = np.array([singular_values(PLANAR, np.array([0.3, v])) for v in grid])
    w = np.array([manipulability(PLANAR, np.array([0.3, v])) for v in grid])
    a = analyse(load("planar2r", q=(0.3, -1.0), threshold=0.05))
    spec = sigma_against_q2_spec(grid, sig, w, -1.0, a.sigma, a.manipulability, 0.05, (-2.79, 2.79))
    go.Figure(spec)                                                      # plotly's own validation
    traces = {t["name"]: t for t in spec["data"]}
    assert np.allclose(traces["w = σ₁σ₂"]["y"], L1 * L2 * np.abs(np.sin(grid)), atol=1e-12)
    assert np.allclose(traces["σ₁"]["y"] * traces["σ₂ = σ_min"]["y"], traces["w = σ₁σ₂"]["y"], atol=1e-12)
    here = traces["this pose"]
    assert here["x"][0] == pytest.approx(math.degrees(-1.0)) and here["y"][2] == pytest.approx(0.2 * math.sin(1.0))


PUMA_LESSON = "workspace-puma"


def test_puma_lesson_singularities_pass_where_the_geometry_says():
    from app.analysis.kinematics import singular_pose

    assert passes(PUMA_LESSON, 0, q5=0.0) and not passes(PUMA_LESSON, 0, q5=0.3)
    q_elbow, _ = singular_pose(load_robot("puma560"), "elbow")          # q3 where |sin(q3 + β)| = 0
    assert passes(PUMA_LESSON, 1, q3=round(float(q_elbow[2]), 3))
    assert not passes(PUMA_LESSON, 1, q3=round(float(q_elbow[2]), 3) + 0.3)
    # the shoulder: the wrist centre's distance from the plane of axes 1 and 2 through zero, by q2
    found = [v for v in np.arange(-1.9, 1.9, 0.005) if passes(PUMA_LESSON, 2, q2=round(float(v), 3))]
    assert found, "no q2 puts the wrist centre in the plane of axes 1 and 2 at q3 = 2.2"
    a = analyse(load("puma560", q=(0, found[len(found) // 2], 2.2, 0.3, 0.8, 0.2), threshold=0.05))
    assert a.singular.kind == "shoulder"


def test_puma_flip_reaches_b_at_the_same_orientation():
    q = np.array([0, 0.875, 2.2, 0.3, 0.8, 0.2])
    assert not passes(PUMA_LESSON, 3)                                    # the start: not flipped
    flip = dict(q4=round(q[3] - math.pi, 3), q5=-q[4], q6=round(q[5] - math.pi, 3))
    assert passes(PUMA_LESSON, 3, **flip)
    assert not passes(PUMA_LESSON, 3, **{**flip, "q6": flip["q6"] + 0.05})   # 0.05 rad off in orientation


def test_pose_banner_names_the_kind_the_direction_and_the_joint_speed():
    from app.figures.kinematics import pose_banner

    a = analyse(load("planar2r", q=(0.3, 0.1), threshold=0.05))
    text = pose_banner(a.singular.kind, a.singular.sigma_min, "m/rad", a.singular.direction)
    along = np.array([0.0, math.cos(0.35), math.sin(0.35)])            # the stretched arm's own direction
    assert abs(abs(a.singular.direction[:3] @ along) - 1) < 0.01
    assert "stretched" in text and f"{0.1 / a.sigma_min:.3g}" in text and "twist" not in text
    w = analyse(load("puma560", q=(0, 0.875, 2.2, 0.3, 0.0, 0.2), threshold=0.05))
    assert "wrist" in pose_banner(w.singular.kind, w.singular.sigma_min, "", w.singular.direction)
    assert "no joint speed gives it" in pose_banner(w.singular.kind, w.singular.sigma_min, "", w.singular.direction)
