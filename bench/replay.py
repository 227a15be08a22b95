"""What the looping replay of the 3D arm costs the server, per student.

    python bench/replay.py [--lesson geared-joint] [--students 4] [--seconds 15]

A LabServer in this process and N headless students (app/headless/wsclient.py, each in a
process of its own, as a browser is). Once every student's first run is on screen, the server
process's CPU time is measured over --seconds in three phases, back to back:
- looping: the replay as it runs (app/ui/timeline.py: link frames nested, one local
  orientation per turning joint a frame, a frame's changes in one atomic block);
- looping, flat: the same replay sending every moved link's world position and orientation
  (two messages a link, each frame in an atomic block: the posing before the frames nested);
- paused: the students still connected, every replay paused (the baseline: an idle tab).
It prints each phase's CPU in % of one core, per student, and the ratio flat / nested. The
scene messages (poses) a student receives per second while looping are counted too. Machines here are noisy: compare the
phases of one run, not runs from different days.
"""
from __future__ import annotations

import argparse
import multiprocessing
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from app.headless.browser import free_port  # noqa: E402
from app.headless.wsclient import LabClient  # noqa: E402
from app.ui import scene  # noqa: E402
from app.ui.server import LabServer  # noqa: E402


def student(url: str, ready, stop, counts) -> None:
    with LabClient(url) as c:
        c.wait_status(1, timeout=120)
        ready.put(1)
        while not stop.is_set():
            time.sleep(0.2)
        counts.put([t for t, _ in c.state.poses])       # arrival times (monotonic: one clock for all)


def flat_changes(self, q):
    """The posing before the link frames nested: each moved link's world pose, two messages."""
    out = []
    for link, T in self.robot.fk(q):
        p, R = self._sent[link]
        if np.max(np.abs(T[:3, 3] - p)) > scene._MOVED or np.max(np.abs(T[:3, :3] - R)) > scene._MOVED:
            frame = self._frames[link]
            out += [(frame, "position", T[:3, 3].copy()), (frame, "wxyz", scene._wxyz(T[:3, :3]))]
            self._sent[link] = (T[:3, 3].copy(), T[:3, :3].copy())
        self._last[link] = T
    return out


def cpu_over(seconds: float) -> float:
    c0, w0 = time.process_time(), time.monotonic()
    time.sleep(seconds)
    return 100.0 * (time.process_time() - c0) / (time.monotonic() - w0)


def replays(lab):
    return [v.replay for s in list(lab.sessions.values()) for v in s.views if hasattr(v, "replay")]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lesson", default="geared-joint")
    ap.add_argument("--students", type=int, default=4)
    ap.add_argument("--seconds", type=float, default=15.0)
    args = ap.parse_args()
    lab = LabServer().start(args.lesson, port=free_port())
    ctx = multiprocessing.get_context("spawn")
    ready, counts, stop = ctx.Queue(), ctx.Queue(), ctx.Event()
    procs = [ctx.Process(target=student, args=(lab.url, ready, stop, counts)) for _ in range(args.students)]
    try:
        for p in procs:
            p.start()
        for _ in procs:
            ready.get(timeout=180)
        time.sleep(2.0)
        t0 = time.monotonic()
        nested = cpu_over(args.seconds)
        t1 = time.monotonic()
        original = scene.ArmScene.changes
        scene.ArmScene.changes = flat_changes
        try:
            flat = cpu_over(args.seconds)
        finally:
            scene.ArmScene.changes = original
        for r in replays(lab):
            r.pause()
        time.sleep(1.0)
        paused = cpu_over(args.seconds)
        stop.set()
        received = [sum(1 for t in counts.get(timeout=30) if t0 <= t < t1) / (t1 - t0) for _ in procs]
    finally:
        stop.set()
        for p in procs:
            p.join(timeout=30)
        lab.stop()
    n = args.students
    print(f"\n{args.lesson}, {n} students, {args.seconds:g} s a phase (server process CPU, % of one core)")
    for name, cpu in (("looping (nested frames)", nested), ("looping, flat (as before)", flat), ("paused", paused)):
        print(f"  {name:<28} {cpu:6.1f} %   {cpu / n:5.2f} % a student")
    print(f"  flat / nested: {flat / nested:.2f}×;  looping − paused: {(nested - paused) / n:.2f} % of a core a student")
    print(f"  scene messages a student receives while looping (nested): median {np.median(received):.0f} a second")


if __name__ == "__main__":
    main()
