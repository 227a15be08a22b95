"""joint-track: the whole arm follows a motion under pd, pid, feedforward, computed torque."""
import json

import numpy as np
import pytest
from scipy.optimize import brentq

from app import cli
from app.experiments.joint_track import TYPE, analyse, load, run_job, simulation
from app.experiments.registry import get


def worst(**kw):
    return run_job(load(kw.pop("robot", "puma560"), **kw))[1]["worst_max_error"]


def test_registered():
    assert get("joint-track") is TYPE
    assert set(TYPE.controllers) == {"pd", "pid", "feedforward", "computed-torque", "pd-gravity",
                                     "feedback-linearization", "sliding-mode", "adaptive-slotine-li", "adaptive-rls",
                                     "gain-scheduled"}


def test_puma_computed_torque_beats_pd_and_feedforward_between():
    pd, ff, ct = (worst(controller=c, duration=0.3) for c in ("pd", "feedforward", "computed-torque"))
    assert ct * 3 <= pd                      # several-fold (≥ 3×)
    assert ct < ff < pd


def test_unknown_payload_computed_torque_still_beats_pd():
    pd, ct = (worst(controller=c, payload=5.0, duration=0.3) for c in ("pd", "computed-torque"))
    nominal = worst(controller="computed-torque", duration=0.3)
    assert ct < pd / 3
    assert ct > 1.5 * nominal                # the payload is really unmodelled: it costs something


def test_lookup_table_approaches_online():
    online = worst(controller="computed-torque", duration=0.3)
    gaps = [abs(worst(controller="computed-torque", lut=N, duration=0.3) - online) for N in (5, 20, 80)]
    assert gaps[0] > gaps[1] > gaps[2]
    assert gaps[2] < 0.01 * online


def test_sine_is_tracked():
    amp = (0.2, 0.3, 0.3, 0.2, 0.2, 0.2)
    res, m, _ = run_job(load("puma560", controller="computed-torque", motion="sine", amplitude=amp,
                             frequency=0.5, duration=2.0))
    assert m["stable"]
    late = res.t >= 1.0                      # after the start-up catch-up (the arm starts at rest)
    e_late = np.max(np.abs(res.error[late]), axis=0)
    assert np.all(e_late < 0.05 * np.array(amp))  # Coulomb friction, unmodelled, at each reversal
    pd, m_pd, _ = run_job(load("puma560", controller="pd", motion="sine", amplitude=amp, frequency=0.5, duration=2.0))
    assert np.max(e_late) < np.max(np.abs(pd.error[late])) / 3
    # the reference really swings: q* spans ± amplitude about qz
    assert np.allclose(np.max(res.q_ref, axis=0), amp, rtol=0.02)


def test_torque_mode_pd_pendulum_gravity_error():
    Kp = 20.0
    res, m, _ = run_job(load("pendulum", controller="pd", mode="torque", q_from="down", q_to="horizontal",
                             Kp=Kp, Kd=10.0, coulomb=0.0, duration=8.0))  # no friction: the fixed point has none
    robot = load("pendulum").robot
    q_star = robot.poses["horizontal"][0]
    # K_p ε = g(q* − ε), solved by bracketing (independent of the simulator's rest computation)
    eps = brentq(lambda e: Kp * e - robot.gravity(np.array([q_star - e]))[0], 0.0, 1.0)
    assert eps > 0.05                        # a visible error, not a trivially small one
    assert m["final_error"][0] == pytest.approx(eps, rel=0.01)


def test_protocol_members():
    a = analyse(load("planar2r", controller="pid", duration=0.2))
    assert len(a.loops) == 2 and all(lp.Ki > 0 for lp in a.loops)
    s = simulation(a, run_job(a.exp, a.loops))
    assert s.t.shape[0] == s.q.shape[0]
    assert TYPE.quantities["max_error"].get(a, s) == pytest.approx(max(s.metrics["max_error"]))
    assert TYPE.values_of(a)["Kp"] == pytest.approx(a.loops[0].Kp)


def _run(capsys, *argv):
    try:
        code = cli.main(["run", "joint-track", *argv])
    except SystemExit as e:                  # argparse's own refusal of a choice
        code = e.code
    out = capsys.readouterr()
    return code, out.out, out.err


def test_json_has_every_key(capsys):
    code, out, _ = _run(capsys, "--robot", "planar2r", "--controller", "computed-torque", "--duration", "0.2",
                        "--set", "Kp=5,6", "--json")
    assert code == 0
    d = json.loads(out)
    assert {"params", "metrics", "cost", "units"} <= set(d)
    for key in ("max_error", "rms_error", "final_error", "peak_torque", "peak_voltage"):
        assert len(d["metrics"][key]) == 2
    assert isinstance(d["metrics"]["stable"], bool) and isinstance(d["metrics"]["saturated"], bool)
    assert d["params"]["Kp"] == [5.0, 6.0] and len(d["params"]["Kd"]) == 2
    assert d["cost"]["us_per_step"] > 0


def test_torque_mode_computed_torque_runs(capsys):
    code, out, _ = _run(capsys, "--robot", "planar2r", "--controller", "computed-torque", "--mode", "torque",
                        "--duration", "0.2", "--json")
    d = json.loads(out)
    assert code == 0 and d["metrics"]["stable"] and "peak_voltage" not in d["metrics"]


@pytest.mark.parametrize("argv, words", [
    (["--controller", "lqr"], ["pd", "computed-torque"]),
    (["--mode", "current"], ["voltage", "torque"]),
    (["--motion", "ramp"], ["quintic", "sine"]),
    (["--robot", "scara"], ["puma560", "pendulum"]),
    (["--set", "bogus=1"], ["Kp", "payload"]),
    (["--set", "payload=-1"], ["0", "50"]),
    (["--set", "Kp=1,2,3"], ["1 value or 6"]),
    (["--to", "qx"], ["qz", "qs"]),
    (["--to", "0,0,0"], ["needs 6"]),
    (["--to", "0,0,9,0,0,0"], ["-2.35619", "2.35619"]),
    (["--controller", "computed-torque", "--set", "lut=1"], ["0", "2"]),
    (["--set", "lut=10"], ["computed-torque"]),
    (["--set", "wn=10"], ["feedback-linearization", "not pd"]),
    (["--controller", "sliding-mode", "--set", "wn=10"], ["feedback-linearization"]),
    (["--controller", "sliding-mode", "--mode", "torque", "--set", "lambda=0"], ["0.1", "500"]),
    (["--controller", "sliding-mode", "--mode", "torque", "--set", "phi=-1"], ["0", "100"]),
    (["--controller", "sliding-mode", "--mode", "torque", "--set", "K=1,2"], ["1 value or 6"]),
    (["--controller", "feedback-linearization"], ["torque"]),
    (["--controller", "feedback-linearization", "--mode", "torque", "--set", "Kp=100"], ["wn", "zeta"]),
])
def test_refusals_exit_2(capsys, argv, words):
    code, out, err = _run(capsys, "--robot", "puma560", *argv)
    assert code == 2 and out == ""
    for w in words:
        assert w in err


def test_cli_default_puma_computed_torque_completes(capsys):
    code, out, _ = _run(capsys, "--robot", "puma560", "--controller", "computed-torque", "--json")
    assert code == 0 and json.loads(out)["metrics"]["stable"]
