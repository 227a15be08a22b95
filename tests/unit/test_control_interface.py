"""The richer controller entry point: what a law sees, checked against the reference and the log."""
from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest

from app import ROOT
from app.control import PDTacho
from app.control.base import SampleController
from app.physics.law import ControlSample
from app.physics.simulator import Simulator
from app.references import Quintic, Sine


class Recorder(SampleController):
    """A tacho PD that keeps a copy of every sample it is given."""

    def __init__(self, period: float, Kp: float, Kd: float) -> None:
        super().__init__(period)
        self.inner = PDTacho(period, Kp, Kd)
        self.rows: list[dict[str, np.ndarray]] = []

    def reset(self, n: int, e0: np.ndarray | None = None) -> None:
        self.inner.reset(n, e0)
        self.rows = []

    def output_sample(self, s: ControlSample) -> np.ndarray:
        self.rows.append({name: np.array(getattr(s, name)) for name in ControlSample.__slots__[2:]})
        return self.inner.output(s.t, s.y_ref, s.y_ref_dot, s.y, s.y_dot)


def recorded(law: Recorder, name: str) -> np.ndarray:
    return np.array([row[name] for row in law.rows])


@pytest.mark.parametrize("mode", ["voltage", "torque"])
def test_a_sample_law_sees_the_reference_with_its_acceleration(planar, mode):
    q0 = planar.q_home()
    ref = Sine(q0, [0.3, -0.2], [0.7, 1.3])
    period, m = 2e-3, 2
    sim = Simulator(planar, mode=mode, dt=period / m)
    gains = (5.0, 0.05) if mode == "voltage" else (400.0, 40.0)
    law = Recorder(period, *gains)
    res = sim.run(law, ref, 0.5, q0=q0)
    n_ctrl = len(law.rows)
    assert n_ctrl == 251
    t = np.arange(n_ctrl) * period
    q, qd, qdd = ref.sample_many(t)
    scale = 1 / sim.r if mode == "voltage" else np.ones(2)
    np.testing.assert_array_equal(recorded(law, "t"), t)
    np.testing.assert_array_equal(recorded(law, "k"), np.arange(n_ctrl))
    for name, want in (("q_ref", q), ("qd_ref", qd), ("qdd_ref", qdd)):
        np.testing.assert_allclose(recorded(law, name), want, rtol=1e-15, atol=0)
    for name, want in (("y_ref", q), ("y_ref_dot", qd), ("y_ref_ddot", qdd)):
        np.testing.assert_allclose(recorded(law, name), want * scale, rtol=1e-15, atol=0)
    assert np.abs(qdd).max() > 1.0           # the sine does accelerate: the check is not vacuous
    # the measured state is the simulated one at the control instants (no noise here)
    rows = np.arange(n_ctrl) * m
    np.testing.assert_allclose(recorded(law, "q"), res.q[rows], rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(recorded(law, "qd"), res.qd[rows], rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(recorded(law, "y"), res.q[rows] * scale, rtol=1e-14)
    np.testing.assert_allclose(recorded(law, "y_dot"), res.qd[rows] * scale, rtol=1e-14, atol=1e-14)
    # the current: the state in voltage mode; r τ/K_m of the command held until now in torque mode
    np.testing.assert_allclose(recorded(law, "i")[1:], res.i[rows[1:] - 1 if mode == "torque" else rows[1:]],
                               rtol=1e-12, atol=1e-15)


def test_the_sample_path_gives_the_same_run_as_the_plain_path(planar):
    q0 = planar.q_home()
    ref = Quintic(q0, q0 + 0.3, T=0.4)
    sim = Simulator(planar, mode="voltage", dt=1e-3)
    plain = sim.run(PDTacho(1e-3, 5.0, 0.05), ref, 0.6, q0=q0, noise_std=1e-3, seed=7)
    rich = sim.run(Recorder(1e-3, 5.0, 0.05), ref, 0.6, q0=q0, noise_std=1e-3, seed=7)
    np.testing.assert_array_equal(plain.q, rich.q)
    np.testing.assert_array_equal(plain.u, rich.u)


def test_plain_call_of_a_sample_law_is_refused():
    with pytest.raises(TypeError, match="output_sample"):
        Recorder(1e-3, 1.0, 0.0).output(0.0, np.zeros(1), np.zeros(1), np.zeros(1), np.zeros(1))


def test_physics_imports_nothing_from_control():
    for path in sorted((ROOT / "app" / "physics").glob("*.py")):
        tree = ast.parse(Path(path).read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import) else
                     [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            assert not any(n == "app.control" or n.startswith("app.control.") for n in names), path
