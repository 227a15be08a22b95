"""joint-track's adaptive controllers (course I.4.4) end to end: `armlab run joint-track` with
adaptive-slotine-li, adaptive-rls and gain-scheduled, the top-level `estimates`, persistency of
excitation (a second sine), and the refusals."""
from __future__ import annotations

import json

import numpy as np
import pytest

from app.cli import main
from app.experiments.joint_track import load, motion, resolve, run_job
from app.references import SumOfSines

SINES = dict(motion="sine", amplitude=(0.4, 0.3), frequency=(0.3, 0.5), frequency2=(0.9, 1.3), payload=1.0,
             mode="torque", duration=10.0)


def _estimate_error(m) -> float:
    e = m["estimates"]
    t, i, f = (np.array(e[k]) for k in ("true", "initial", "final"))
    return float(np.linalg.norm(f - t) / np.linalg.norm(i - t))


def _run(controller, **kw):
    exp, loops = resolve(load("planar2r", controller=controller, **{**SINES, **kw}))
    return exp, run_job(exp, loops)


def test_second_sine_is_added_to_the_motion():
    exp, _ = resolve(load("planar2r", **{**SINES, "amplitude2": 0.2}))
    ref = motion(exp)[0]
    assert isinstance(ref, SumOfSines)
    t = np.array([0.37, 1.9])
    q = ref.sample_many(t)[0]
    expected = (np.array(exp.q_from) + 0.4 * np.outer(np.sin(2 * np.pi * 0.3 * t), [1, 0])
                + 0.3 * np.outer(np.sin(2 * np.pi * 0.5 * t), [0, 1]) + 0.2 * np.sin(2 * np.pi * np.outer(t, [0.9, 1.3])))
    assert np.allclose(q, expected, atol=1e-12)


def test_slotine_li_learns_on_an_exciting_motion_and_not_on_a_poor_one():
    """Two sines per joint: the estimate's error falls below 10 % of its start (measured 4 %);
    one sine per joint: it stays > 25 % off (measured 41 %). On both the tracking error's last
    second is several times below the first full second's (measured 33× and 3.4×) and below that
    of the same law without adaptation, Γ = 0 (measured 36× and 6.6×)."""
    for amplitude2, estimate_ok in ((0.2, lambda x: x < 0.10), (0.0, lambda x: x > 0.25)):
        _, (_, m, _) = _run("adaptive-slotine-li", amplitude2=amplitude2)
        _, (_, fixed, _) = _run("adaptive-slotine-li", amplitude2=amplitude2, gamma=0.0)
        assert estimate_ok(_estimate_error(m))
        env, env0 = (np.max(x["error_envelope"], axis=1) for x in (m, fixed))
        assert env[-1] * 2.5 < env[1] and env[-1] * 4 < env0[-1]
        assert m["estimates"]["names"][0].startswith("m1·cy1")


def test_slotine_li_without_adaptation_keeps_its_estimate():
    _, (_, m, _) = _run("adaptive-slotine-li", amplitude2=0.2, gamma=0.0, duration=2.0)
    assert m["estimates"]["final"] == m["estimates"]["initial"]


def test_rls_identifies_the_payload():
    """RLS on the measured torque: within 2 % (measured 0.7 %), tracking near 1 mrad after the first second."""
    _, (_, m, _) = _run("adaptive-rls", amplitude2=0.2)
    assert _estimate_error(m) < 0.02
    assert max(np.max(m["error_envelope"][2:], axis=0)) < 3e-3


def test_cli_prints_estimates_at_the_top(capsys):
    code = main(["run", "joint-track", "--robot", "planar2r", "--controller", "adaptive-rls", "--mode", "torque",
                 "--motion", "sine", "--set", "amplitude=0.3", "--set", "payload=1", "--duration", "1", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0
    est = out["estimates"]
    assert set(est) == {"names", "true", "initial", "final"} and len(est["names"]) == len(est["true"]) == 9
    assert "estimates" not in out["metrics"] and out["params"]["forgetting"] == 1.0


def test_gain_scheduled_gains_follow_j_eff():
    """Scheduled: K_p = ω_n² J_eff(q) R/K_m at the start pose; fixed: at the worst-case J_eff."""
    for schedule in (1.0, 0.0):
        exp, loops = resolve(load("puma560", controller="gain-scheduled", wn=20.0, schedule=schedule))
        rob, q0 = exp.robot, np.array(exp.q_from)
        for k, (lp, a) in enumerate(zip(loops, rob.actuators)):
            J = rob.j_eff(k, q0) if schedule else rob.j_eff_range(k).worst
            assert lp.Kp == pytest.approx(400.0 * J * a.R / a.Km, rel=1e-9)


@pytest.mark.parametrize("argv, words", [
    (["--controller", "adaptive-slotine-li"], ["torque"]),
    (["--controller", "gain-scheduled", "--mode", "torque"], ["voltage"]),
    (["--controller", "adaptive-rls", "--mode", "torque", "--set", "forgetting=0.5"], ["0.9", "1"]),
    (["--controller", "gain-scheduled", "--set", "schedule=0.5"], ["0", "1"]),
    (["--controller", "pd", "--set", "gamma=1"], ["adaptive-slotine-li"]),
    (["--controller", "adaptive-slotine-li", "--mode", "torque", "--set", "Kp=1"], ["lambda", "gamma"]),
])
def test_refusals(capsys, argv, words):
    code = main(["run", "joint-track", "--robot", "planar2r", *argv])
    err = capsys.readouterr().err
    assert code == 2
    for w in words:
        assert w in err
