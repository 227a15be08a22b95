"""What placing the chart notes off the data (app/figures/notes.py) adds to building a chart,
as a ratio of the chart's own build time, measured in the same run.

    python bench/notes.py [--lesson geared-joint] [--repeat 200]

For the lesson's step response, voltage and root locus (analysis and simulation at its initial
values, and with every slider at its maximum, where the notes pile up): the mean time of
building each spec with its notes placed, against the same build with notes.place skipped, and
the time of to_json (what is sent) beside them.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def mean_us(f, repeat: int) -> float:
    f()
    t0 = time.perf_counter()
    for _ in range(repeat):
        f()
    return (time.perf_counter() - t0) / repeat * 1e6


def main() -> None:
    from app import figures
    from app.experiments.joint_step import analyse, from_lesson, plots, run_job, simulation
    from app.figures import notes
    from app.lessons import load_lessons

    ap = argparse.ArgumentParser()
    ap.add_argument("--lesson", default="geared-joint")
    ap.add_argument("--repeat", type=int, default=200)
    args = ap.parse_args()
    le = load_lessons()[args.lesson]
    place = notes.place
    for where, changes in (("initial values", {}), ("sliders at max", {s.name: s.max for s in le.sliders
                                                                           if s.name != "step"})):
        a = analyse(from_lesson(le, {**le.initial_values(), **changes}))
        s = simulation(a, *run_job(a.exp))
        charts = {"step response": lambda: figures.step_response_spec(plots.step_plot(a, s)),
                  "voltage": lambda: figures.voltage_spec(plots.frame(a), 0.0, plots.run(a, s)),
                  "root locus": lambda: figures.root_locus_spec(plots.locus_plot(a, "Kp"))}
        print(f"{args.lesson}, {where}:")
        for name, build in charts.items():
            n = len(build()["layout"].get("annotations") or [])
            with_notes = mean_us(build, args.repeat)
            notes.place = lambda spec, *a, **k: spec
            try:
                without = mean_us(build, args.repeat)
            finally:
                notes.place = place
            send = mean_us(lambda: figures.to_json(build()), args.repeat // 4 or 1)
            print(f"  {name:14s} {n} notes: {without:7.0f} µs built, {with_notes:7.0f} µs with the notes placed "
                  f"({with_notes / without:4.2f}×); built and encoded {send:7.0f} µs")


if __name__ == "__main__":
    main()
