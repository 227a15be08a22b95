"""What a law costs per control step: wrap it, run it, read µs per step.

    timed = TimedLaw(ComputedTorque(...))
    sim.run(timed, reference, 2.0)
    timed.us_per_step      # output (or output_sample) + commit, averaged over the run

Wall-clock time of this process: compare laws measured in the same run, not across machines.
"""
from __future__ import annotations

import time

import numpy as np

from app.physics.law import ControlLaw, ControlSample


class TimedLaw:
    """Forwards every call to `law` and adds up the time its output and commit take."""

    def __init__(self, law: ControlLaw) -> None:
        self.law = law
        self.period = law.period
        self.uses_sample = getattr(law, "uses_sample", False)
        self.switches = getattr(law, "switches", False)
        self.steps, self.seconds = 0, 0.0

    @property
    def us_per_step(self) -> float:
        return 1e6 * self.seconds / self.steps if self.steps else float("nan")

    def reset(self, n: int, e0: np.ndarray | None = None) -> None:
        self.steps, self.seconds = 0, 0.0
        self.law.reset(n, e0)

    def output(self, t: float, y_ref: np.ndarray, y_ref_dot: np.ndarray,
               y: np.ndarray, y_dot: np.ndarray) -> np.ndarray:
        t0 = time.perf_counter()
        u = self.law.output(t, y_ref, y_ref_dot, y, y_dot)
        self.seconds += time.perf_counter() - t0
        return u

    def output_sample(self, sample: ControlSample) -> np.ndarray:
        t0 = time.perf_counter()
        u = self.law.output_sample(sample)
        self.seconds += time.perf_counter() - t0
        return u

    def commit(self, u_applied: np.ndarray) -> None:
        t0 = time.perf_counter()
        self.law.commit(u_applied)
        self.seconds += time.perf_counter() - t0
        self.steps += 1
