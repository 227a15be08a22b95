"""The simulations of one page computation: the page's own experiment and the variants its
views draw beside it (the other PD structure, the run without the derivative filter, the ramp,
the other anti-windup schemes, the other state-space designs).

A view names its variants in `View.variants(a)` as soon as the linear analysis is ready; the
session hands all of them, with its own experiment, to one `Batch`, which runs them in the
simulation pool while the page draws its linear views (taking back, to run in the page's own
thread, those no worker has started yet). In `simulated()` a view finds its runs through
`simulation_of(a, exp, loops)`: from the batch's results, or simulated there and then when the
view was not asked beforehand (tests, a first draw).

A job is (experiment, loops): loops None means "resolve the experiment first" (the page's own
run); given loops (an already resolved design, e.g. the observer on the placement's gains) are
used as they are. Experiments pickle (robots travel as their file and motors), so a job can run
in another process.
"""
from __future__ import annotations

import contextlib
import dataclasses
import threading
from collections import OrderedDict
from concurrent import futures
from concurrent.futures.process import BrokenProcessPool
from typing import Callable, Sequence

from app.experiments.registry import type_of

Request = object          # an experiment's request (e.g. app.experiments.joint_step.JointStep)
Loops = tuple | None
Job = tuple[Request, Loops]
Result = tuple            # what the experiment type's run_job returns (joint-step: result, q before the step, metrics)


def run(exp: Request, loops: Loops = None) -> Result:
    """Simulate one job here, through its experiment type's run_job. A plain function of
    picklable arguments (app.page.pool runs it in worker processes)."""
    return type_of(exp).run_job(exp, loops)


def key(exp: Request, loops: Loops = None) -> tuple:
    """A hashable identity of a job: the robot's file, motors and variant (payload, mass scale),
    every other field, the loops."""
    robot = exp.robot
    fields = tuple((f.name, getattr(exp, f.name)) for f in dataclasses.fields(exp) if f.name != "robot")
    return str(robot.source), robot.actuators, (robot.payload, robot.mass_scale), fields, loops


class _Results:
    """The latest results by job key, shared by the sessions (a job's result depends on the job
    only). Small: a page needs its few variants of the current slider values."""

    def __init__(self, size: int = 64):
        self._lock = threading.Lock()
        self._d: OrderedDict = OrderedDict()
        self._size = size

    def get(self, k: tuple) -> Result | None:
        with self._lock:
            r = self._d.get(k)
            if r is not None:
                self._d.move_to_end(k)
            return r

    def put(self, k: tuple, r: Result) -> None:
        with self._lock:
            self._d[k] = r
            self._d.move_to_end(k)
            while len(self._d) > self._size:
                self._d.popitem(last=False)

    def clear(self) -> None:
        with self._lock:
            self._d.clear()


RESULTS = _Results()


_current = threading.local()          # the batch whose results this thread's views are drawing


def result_of(exp: Request, loops: Loops = None) -> Result:
    """The job's result: from the batch being drawn, a recent one, else simulated here (kept)."""
    k = key(exp, loops)
    batch = getattr(_current, "batch", None)
    r = batch.results.get(k) if batch is not None else None
    if r is None:
        r = RESULTS.get(k)
    if r is None:
        r = run(exp, loops)
        RESULTS.put(k, r)
    return r


def simulation_of(a, exp: Request, loops: Loops = None):
    """The job's run drawn like the page's own (its type's simulation, over the analysis a)."""
    return type_of(exp).simulation(a, *result_of(exp, loops))


def variant(a, **changes) -> Job:
    """The analysed experiment with some fields changed (controller, tau, reference, …), to be
    resolved again."""
    return dataclasses.replace(a.exp, **changes), None


class Batch:
    """Jobs of one computation. With a pool, `submit` hands each job to it at once; `collect`
    first runs here every job no worker has started (a cancelled future is one nobody will
    run), then waits for the others. Without a pool, every job runs here, in order, at
    `collect`. `stale()` true (newer slider values came) abandons the batch: collect → False."""

    def __init__(self, pool=None, stale: Callable[[], bool] = lambda: False):
        self.pool, self.stale = pool, stale
        self.jobs: list[Job] = []
        self._keys: list[tuple] = []
        self._futures: list[futures.Future | None] = []
        self.results: dict[tuple, Result] = {}           # by job key, once collected

    def submit(self, jobs: Sequence[Job]) -> None:
        for exp, loops in jobs:
            k = key(exp, loops)
            if k in self._keys or k in self.results:
                continue
            known = RESULTS.get(k)
            if known is not None:                         # e.g. a slider moved back
                self.results[k] = known
                continue
            self.jobs.append((exp, loops))
            self._keys.append(k)
            self._futures.append(self.pool.submit(exp, loops) if self.pool is not None else None)

    def cancel(self) -> None:
        for f in self._futures:
            if f is not None:
                f.cancel()

    def result(self, exp: Request, loops: Loops = None) -> Result:
        """A collected job's result."""
        return self.results[key(exp, loops)]

    @contextlib.contextmanager
    def drawing(self):
        """While the views draw the batch: result_of() in this thread looks here first."""
        _current.batch = self
        try:
            yield self
        finally:
            _current.batch = None

    def collect(self) -> bool:
        """Run or wait for every job (results in .results and for result_of); False if stale.
        A job's exception is raised here."""
        out: list[Result | None] = [None] * len(self.jobs)
        for i in reversed(range(len(self.jobs))):        # the last submitted are the least started
            f = self._futures[i]
            if f is None or f.cancel():
                if self.stale():
                    return False
                out[i] = run(*self.jobs[i])
        for i, f in enumerate(self._futures):
            if out[i] is not None:
                continue
            while True:
                done, _ = futures.wait([f], timeout=0.01)
                if done:
                    break
                if self.stale():
                    return False
            try:
                out[i] = f.result()
            except BrokenProcessPool:                     # a worker died: do it here
                out[i] = run(*self.jobs[i])
        for k, r in zip(self._keys, out):
            self.results[k] = r
            RESULTS.put(k, r)
        return True
