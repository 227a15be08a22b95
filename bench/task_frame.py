"""What the velocity ellipsoid and the singularity banner add to a replay frame of the
task-track page, in µs of the server's time per frame.

    python bench/task_frame.py [--lesson task-elementary] [--repeat 3]

One viser server in this process (no browser: the cost measured is computing the changes and
the property assignments that queue the messages, which is what the replay thread pays). The
lesson's run is replayed row by row at 40 frames a second of run time, as timeline.Replay does:
- arm pose: ArmScene.changes + apply (the baseline, measured in the same run);
- ellipsoid + banner, first pass: each row's J, svd and quaternion computed (the lazy cache
  filled) and the changed properties assigned;
- ellipsoid + banner, cached: the next loops over the same run.
Prints the mean µs per frame of each, and the extra cost as a ratio of the arm's own.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def main() -> None:
    import viser

    from app.headless.browser import free_port

    from app.experiments.registry import get
    from app.lessons import load_lessons
    from app.ui import scene
    from app.ui.banner import Banner
    from app.ui.ellipsoid import Ellipsoid
    from app.ui.views.task import warning_spans

    ap = argparse.ArgumentParser()
    ap.add_argument("--lesson", default="task-elementary")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    le = load_lessons()[args.lesson]
    etype = get(le.scenario.experiment)
    a = etype.analyse(etype.from_lesson(le, le.initial_values()))
    s = etype.simulation(a)
    spans = warning_spans(a, s)
    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        arm = scene.ArmScene(server.scene, a.exp.robot, None)
        e = Ellipsoid(server.scene, a.exp.robot)
        banner = Banner(server.gui)
        rows = np.unique(np.searchsorted(s.t, np.arange(0.0, s.t[-1], 1 / 40.0)))

        def timed(fn) -> float:
            t0 = time.perf_counter()
            for i in rows:
                fn(i)
            return 1e6 * (time.perf_counter() - t0) / len(rows)

        extra = lambda i: scene.apply(e.changes(s.q, i) + banner.changes(spans, float(s.t[i])))  # noqa: E731
        first = timed(extra)
        arm_us = min(timed(lambda i: scene.apply(arm.changes(s.q[i]))) for _ in range(args.repeat))
        cached = min(timed(extra) for _ in range(args.repeat))
        print(f"{args.lesson}: {len(rows)} frames, {len(spans)} warning span(s)")
        print(f"  arm pose                      {arm_us:7.1f} µs/frame (baseline)")
        print(f"  ellipsoid + banner, 1st pass  {first:7.1f} µs/frame ({first / arm_us:.2f} × the arm's)")
        print(f"  ellipsoid + banner, cached    {cached:7.1f} µs/frame ({cached / arm_us:.2f} × the arm's)")
    finally:
        server.stop()


if __name__ == "__main__":
    main()
