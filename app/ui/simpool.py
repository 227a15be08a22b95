"""Simulations in worker processes, shared by every session.

Python runs one thread at a time: in one process, every student's simulation would queue behind
the page work of all the others (and behind its own linear analysis). A small pool of worker
processes runs the simulations on the other cores while the page's process analyses and draws;
a session submits its simulation first, draws the linear views meanwhile, then collects it.

Workers load the lessons themselves (robots hold per-thread scratch space and do not pickle):
a job is (lesson id, slider values), looked up in the worker's own dictionary.
"""
from __future__ import annotations

import logging
import multiprocessing
import os
import threading
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path

from app import LESSONS_DIR

log = logging.getLogger("armlab.ui")

_LESSONS: dict = {}


def _init(lessons_dir: str) -> None:
    from app.lessons import load_lessons

    _LESSONS.update(load_lessons(Path(lessons_dir)))


def _simulate(lesson_id: str, values: dict[str, float]):
    from app.ui import model

    return model.run_simulation(model.experiment(_LESSONS[lesson_id], values))


def default_processes() -> int:
    """One worker per core but one (the page's process keeps a core), at most 4; none on a
    machine of two cores or fewer, where a worker would only compete with the page's process."""
    cores = os.cpu_count() or 1
    return 0 if cores <= 2 else min(4, cores - 1)


class SimPool:
    def __init__(self, processes: int, lessons_dir: Path = LESSONS_DIR):
        self.processes = processes
        self._lessons_dir = str(lessons_dir)
        self._lock = threading.Lock()
        self._pool = self._new_pool()

    def _new_pool(self) -> ProcessPoolExecutor:
        # spawn: the page's process runs threads (viser, sessions); forking it is not safe
        return ProcessPoolExecutor(max_workers=self.processes, mp_context=multiprocessing.get_context("spawn"),
                                   initializer=_init, initargs=(self._lessons_dir,))

    def submit(self, lesson_id: str, values: dict[str, float]) -> Future:
        with self._lock:
            try:
                return self._pool.submit(_simulate, lesson_id, dict(values))
            except (BrokenProcessPool, RuntimeError):      # a worker died: start afresh
                log.warning("simulation pool broken; starting a new one")
                self._pool.shutdown(wait=False, cancel_futures=True)
                self._pool = self._new_pool()
                return self._pool.submit(_simulate, lesson_id, dict(values))

    def warm_up(self, lesson_id: str, values: dict[str, float]) -> None:
        """Start every worker (imports, lessons) and run one simulation on each."""
        for f in [self.submit(lesson_id, values) for _ in range(self.processes)]:
            f.result()

    def close(self) -> None:
        with self._lock:
            self._pool.shutdown(wait=True, cancel_futures=True)
