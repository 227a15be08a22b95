"""`armlab kinematics`: the JSON fields against the robot's pinocchio model and the published
numbers, the IGM round trip, and the refusals (exit status 2, the field named, no traceback)."""
import json
import math

import numpy as np
import pinocchio as pin
import pytest

from app.cli import main


def run_json(capsys, *args):
    assert main(["kinematics", *args, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def refused(capsys, *args):
    assert main(["kinematics", *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("armlab: error: ") and "Traceback" not in err
    return err


def test_at_q_gives_fk_jacobian_and_manipulability(capsys, puma):
    out = run_json(capsys, "--robot", "puma560", "--q", "0,pi/4,pi,0,pi/4,0")
    q = np.array([0, math.pi / 4, math.pi, 0, math.pi / 4, 0])
    x, R = puma.ee_pose(q)
    np.testing.assert_allclose(out["x"], x, atol=1e-15)
    np.testing.assert_allclose(out["R"], R, atol=1e-15)
    np.testing.assert_allclose(pin.rpy.rpyToMatrix(*out["rpy"]), R, atol=1e-12)
    np.testing.assert_allclose(out["J"], puma.jacobian(q), atol=1e-15)
    J = np.array(out["J"])
    assert np.array(out["J"]).shape == (6, 6)
    np.testing.assert_allclose(out["sigma"], np.linalg.svd(J, compute_uv=False), atol=1e-12)
    assert round(out["manipulability"], 4) == 0.0786                # the notes' numbers at qn
    assert round(out["manipulability_translational"], 4) == 0.1112
    assert out["singularity"] is None


def test_a_pose_name_and_a_singular_pose(capsys, planar):
    out = run_json(capsys, "--robot", "planar2r", "--q", "stretched")
    assert out["q"] == [0.0, 0.0]
    np.testing.assert_allclose(out["x"], [0, 0.9, 0.7], atol=1e-15)    # l1 + l2 along +y
    s = out["singularity"]
    assert s["kind"] == "stretched" and s["sigma_min"] < 1e-12
    np.testing.assert_allclose(s["direction"], [0, 1, 0, 0, 0, 0], atol=1e-12)  # along the arm
    home = run_json(capsys, "--robot", "planar2r", "--q", "home")
    assert home["manipulability"] == pytest.approx(0.5 * 0.4 * 1.0, abs=1e-12)  # |sin q2| = 1
    assert len(home["sigma"]) == 2 and "in-plane" in home["task_rows"]
    wrist = run_json(capsys, "--robot", "puma560", "--q", "qz")
    assert wrist["singularity"]["kind"] == "wrist"


def test_ik_of_returns_every_solution_with_q_among_them(capsys, puma):
    out = run_json(capsys, "--robot", "planar2r", "--ik-of", "pi/4,-pi/2")
    assert [s["aspect"] for s in out["solutions"]] == ["elbow up", "elbow down"]
    np.testing.assert_allclose(out["solutions"][0]["q"], [math.pi / 4, -math.pi / 2], atol=1e-12)
    q = [0.3, -0.8, 0.5, 0.4, 0.6, -0.2]
    out = run_json(capsys, "--robot", "puma560", "--ik-of", ",".join(map(str, q)))
    assert len(out["solutions"]) == 8
    assert any(np.allclose(s["q"], q, atol=1e-9) for s in out["solutions"])
    x, R = puma.ee_pose(q)
    for s in out["solutions"]:
        xs, Rs = puma.ee_pose(s["q"])
        assert np.linalg.norm(xs - x) < 1e-9 and np.linalg.norm(Rs - R) < 1e-9
        assert s["usable"] == (s["reason"] is None) and s["miss"] < 1e-9


def test_x_takes_a_typed_pose(capsys, puma):
    """x, y, z, roll, pitch, yaw (R = Rz(yaw) Ry(pitch) Rx(roll)) of a known q give back q."""
    q = np.array([-0.4, 0.2, 0.3, 1.0, -0.5, 0.7])
    x, R = puma.ee_pose(q)
    rpy = pin.rpy.matrixToRpy(R)
    out = run_json(capsys, "--robot", "puma560", "--x", ",".join(repr(float(v)) for v in (*x, *rpy)))
    assert any(np.allclose(s["q"], q, atol=1e-9) for s in out["solutions"])
    plane = run_json(capsys, "--robot", "planar2r", "--x", "0.6,0.9")   # world y, z
    np.testing.assert_allclose(plane["target"]["x"], [0, 0.6, 0.9])
    assert len(plane["solutions"]) == 2


def test_readable_summary(capsys):
    assert main(["kinematics", "--robot", "planar2r", "--ik-of", "home"]) == 0
    text = capsys.readouterr().out
    assert "2 solutions" in text and "elbow up" in text and "elbow down" in text


@pytest.mark.parametrize("args, words", [
    (["--robot", "nope", "--q", "0"], ["--robot", "unknown robot", "puma560"]),
    (["--robot", "puma560", "--q", "1,2"], ["--q", "6 joints", "got 2"]),
    (["--robot", "planar2r", "--q", "pi/x,0"], ["--q[0]", "multiple of pi"]),
    (["--robot", "planar2r", "--q", "nan,0"], ["--q[0]"]),
    (["--robot", "pendulum", "--q", "0"], ["pendulum", "no closed-form"]),
    (["--robot", "planar2r", "--q", "home", "--threshold", "nan"], ["--threshold"]),
    (["--robot", "planar2r", "--x", "0,1.7"], ["--x", "outside the outer boundary"]),
    (["--robot", "planar2r", "--x", "0.05,0.75"], ["--x", "inside the hole", "0.1847"]),
    (["--robot", "planar2r", "--x", "1,2,3,4"], ["--x", "2 values"]),
    (["--robot", "puma560", "--x", "0.5,0,0.5"], ["--x", "6 values"]),
    (["--robot", "puma560", "--x", "0.3,-0.15,0.1,0,0,0"], ["--x", "beyond a joint limit"]),
])
def test_bad_input_is_refused_naming_the_field(capsys, args, words):
    err = refused(capsys, *args)
    for w in words:
        assert w in err, (w, err)
