"""The simulations of one page computation (app/ui/variants.py): jobs pickle for the worker
processes, a Batch gives each job the result a direct simulation gives, drops stale work, and
lets views find their runs."""
from __future__ import annotations

import dataclasses
import pickle

import numpy as np
import pytest

from app.experiments import joint_step
from app.lessons import load_lessons
from app.physics.robot import load_robot
from app.page import variants
from app.experiments import joint_step


@pytest.fixture(scope="module")
def lessons():
    return load_lessons()


def same_result(r1, r2) -> None:
    (a, qa, ma), (b, qb, mb) = r1, r2
    for f in ("t", "q", "qd", "i", "v", "u", "saturated"):
        np.testing.assert_array_equal(getattr(a, f), getattr(b, f), err_msg=f)
    assert qa == qb and ma == mb


def test_a_robot_pickles_as_its_file_and_motors():
    base = load_robot("puma560")
    geared = joint_step.with_gear(base, 1, 0.02)
    back = pickle.loads(pickle.dumps(geared))
    assert back.actuators == geared.actuators and back.actuators[1].r == 0.02
    assert back.source == base.source and back.model.nq == 6
    assert pickle.loads(pickle.dumps(base)) is base          # the file's own motors: the cached robot
    assert len(pickle.dumps(geared)) < 5000                   # no pinocchio model inside


def test_a_pickled_job_simulates_the_same(lessons):
    le = lessons["geared-joint"]
    exp = joint_step.from_lesson(le, {**le.initial_values(), "r": 0.02, "Kp": 30.0})
    job = pickle.loads(pickle.dumps((exp, None)))
    same_result(variants.run(*job), joint_step.run_job(exp))


def test_batch_without_pool_runs_every_job_once(lessons, monkeypatch):
    le = lessons["pid"]
    exp = joint_step.from_lesson(le, {**le.initial_values(), "Kp": 25.0})
    a = joint_step.analyse(exp)
    calls = []
    real = variants.run
    monkeypatch.setattr(variants, "run", lambda e, lp=None: calls.append(e) or real(e, lp))
    variants.RESULTS.clear()
    b = variants.Batch()
    jobs = [(exp, None), (dataclasses.replace(a.exp, antiwindup="clamp"), a.loops)]
    b.submit(jobs)
    b.submit(jobs[1:])                                         # a job named twice runs once
    assert calls == [] and b.collect() and len(calls) == 2
    same_result(b.result(exp), real(exp))
    with b.drawing():                                          # what a view asks for, from the batch
        s = variants.simulation_of(a, *jobs[1])
    assert len(calls) == 2 and s.result is b.result(*jobs[1])[0]
    b2 = variants.Batch()
    b2.submit(jobs)                                            # the same values again: known results
    assert b2.jobs == [] and b2.collect() and len(calls) == 2


def test_a_stale_batch_stops(lessons):
    le = lessons["pid"]
    exp = joint_step.from_lesson(le, {**le.initial_values(), "Kp": 26.0})
    variants.RESULTS.clear()
    b = variants.Batch(stale=lambda: True)
    b.submit([(exp, None)])
    assert b.collect() is False and b.results == {}
