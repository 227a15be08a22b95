"""Simulations in worker processes, shared by every session.

Python runs one thread at a time: in one process, every student's simulation would queue behind
the page work of all the others (and behind its own linear analysis). A small pool of worker
processes runs the simulations on the other cores while the page's process analyses and draws;
a session submits its simulations first (app.page.variants.Batch), draws the linear views
meanwhile, runs itself those no worker has started, then collects the rest.

A job is (experiment, loops), pickled: a robot travels as its file and motors, and each worker
loads the file once (app.physics.robot.Robot.__reduce__).
"""
from __future__ import annotations

import logging
import multiprocessing
import os
import threading
import time
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool

log = logging.getLogger("armlab.ui")


def _init(parent: int) -> None:
    import app.page.variants  # noqa: F401  (the imports, before the first job)
    from app.memory import limit_arenas

    limit_arenas()                             # as the server: app/memory.py

    threading.Thread(target=_watch_parent, args=(parent,), name="armlab-watch-parent", daemon=True).start()


def _watch_parent(parent: int, every_s: float = 0.5) -> None:
    """A worker whose server died (killed, so it could not shut its pool down) exits too, instead
    of lingering with its robots in memory: its parent is then no longer `parent`."""
    while True:
        time.sleep(every_s)
        if os.getppid() != parent:
            os._exit(0)


def _run(exp, loops):
    from app.page import variants

    return variants.run(exp, loops)


def _warm(jobs) -> None:
    for exp, loops in jobs:
        _run(exp, loops)


def default_processes() -> int:
    """One worker per core but one (the page's process keeps a core), at least one on a machine
    of two cores (the page draws while the worker simulates), at most 4; none on one core."""
    cores = os.cpu_count() or 1
    return 0 if cores < 2 else max(1, min(4, cores - 1))


class SimPool:
    def __init__(self, processes: int):
        self.processes = processes
        self._lock = threading.Lock()
        self._pool = self._new_pool()

    def _new_pool(self) -> ProcessPoolExecutor:
        # spawn: the page's process runs threads (viser, sessions); forking it is not safe
        return ProcessPoolExecutor(max_workers=self.processes, mp_context=multiprocessing.get_context("spawn"),
                                   initializer=_init, initargs=(os.getpid(),))

    def submit(self, exp, loops=None) -> Future:
        """Simulate the job (app.page.variants.run) in a worker."""
        with self._lock:
            try:
                return self._pool.submit(_run, exp, loops)
            except (BrokenProcessPool, RuntimeError):      # a worker died: start afresh
                log.warning("simulation pool broken; starting a new one")
                self._pool.shutdown(wait=False, cancel_futures=True)
                self._pool = self._new_pool()
                return self._pool.submit(_run, exp, loops)

    def warm_up(self, jobs) -> None:
        """Start every worker (imports, robot files) and run the jobs (say, every lesson's first
        experiment) in each, so that no student pays for a first use."""
        jobs = list(jobs)
        with self._lock:
            fs = [self._pool.submit(_warm, jobs) for _ in range(self.processes)]
        for f in fs:
            f.result()

    def close(self) -> None:
        with self._lock:
            self._pool.shutdown(wait=True, cancel_futures=True)
