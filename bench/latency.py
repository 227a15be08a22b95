"""How long a student waits after moving a slider.

    python bench/latency.py [--n 50] [--lesson ID] [--slider K_p] [--students 10] [--no-browser]

Server side (in this process, a LabServer on a free port; the student is a headless websocket
client that speaks viser's protocol, app/ui/wsclient.py, in a process of its own as a browser is):
- round trip: slider value sent → "Status: up to date · run N" received, i.e. every figure of
  that computation sent (linear views, simulation, step response, readout, exercises);
- inside the session: slider → linear figures sent (root loci, Bode, prediction, readout), the
  simulation, the drawing of its results;
- baseline, measured in the same run: the page's computation called directly in one thread,
  without a server or a pool (the experiment's analysis, the page's simulation and every variant its views
  draw, the step / locus / Bode figures), so the ratio says what the server and the pool change;
- a class: --students students (processes) dragging their slider at once (each one's round
  trips), with the simulation pool and without.
Both with the simulations in a worker process and in the session's own thread.

In Chromium (bench/browser.py, when present): key press on the slider → last chart redrawn,
and `armlab serve` started → page ready.

Targets: p95 < 50 ms server side, < 150 ms end to end. Machines here are noisy: compare ratios
and runs made back to back, not absolute times from different days.
"""
from __future__ import annotations

import argparse
import importlib.util
import multiprocessing
import os
import socket
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from app.experiments.joint_step import plots  # noqa: E402
from app.experiments.registry import get  # noqa: E402
from app import figures  # noqa: E402
from app.ui.server import LabServer  # noqa: E402
from app.headless.wsclient import LabClient  # noqa: E402


def percentile(xs: list[float], p: float) -> float:
    xs = sorted(xs)
    k = (len(xs) - 1) * p / 100
    f = int(k)
    return xs[f] if f + 1 >= len(xs) else xs[f] + (xs[f + 1] - xs[f]) * (k - f)


def show(name: str, seconds: list[float]) -> str:
    ms = [1000 * s for s in seconds]
    return (f"{name:<46} n={len(ms):<3} p50 {percentile(ms, 50):6.1f} ms   p95 {percentile(ms, 95):6.1f} ms"
            f"   max {max(ms):6.1f} ms")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def values_for(spec, n: int) -> list[float]:
    """n slider values walking back and forth over the middle of the range, one step apart
    (what a student dragging the slider sends), on the slider's grid min + k·step: the session
    takes a value off it as typed, after a pause (app/ui/entry.py)."""
    lo, hi, grid = spec.min / spec.scale, spec.max / spec.scale, spec.step / spec.scale
    start = lo + grid * round(0.2 * (hi - lo) / grid)
    step = grid * max(1, round(0.01 * (hi - lo) / grid))
    out, v, d = [], start, step
    for _ in range(n):
        v += d
        if v > lo + 0.8 * (hi - lo) or v < start:
            d = -d
            v += 2 * d
        out.append(round(v, 10))
    return out


BASELINE = "baseline: analysis, every simulation, main figures, one thread"


def baseline_figures(experiment: str, a, s, lesson) -> None:
    """The main figures of a page, drawn directly: joint-step's step response, root loci, Bode
    and readout; joint-track's tracking error, parts of ξ₂ and table (their computations cold);
    nothing more for the other experiments (their simulations, variants included, are the work)."""
    if experiment == "joint-step":
        for fig in (figures.step_response_spec(plots.step_plot(a, s)),
                    figures.root_locus_spec(plots.locus_plot(a, "Kp")),
                    figures.root_locus_spec(plots.locus_plot(a, "Kd")), figures.bode_spec(a.bode, a.stable)):
            figures.to_json(fig)
        figures.readout(plots.readout(a, s))
        return
    if experiment != "joint-track":     # e.g. task-track: its views' variants are run above, no cold parts
        return
    from app.experiments.joint_track import parts
    from app.figures import tracking as ft

    parts._CACHE.clear()
    cols = [k - 1 for k in lesson.scenario.shown_joints]
    run = ft.Run("this page", s.t, s.result.error[:, cols])
    p = parts.xi2_parts(a.exp)
    te = parts.table_errors(a.exp)
    for fig in (ft.tracking_error_spec([run], lesson.scenario.shown_joints, float(s.t[-1])),
                ft.xi2_parts_spec(p.t, {k: v[:, cols] for k, v in p.parts.items()}, lesson.scenario.shown_joints, 1.0),
                ft.table_error_spec(te.sizes, te.worst, None, None)):
        figures.to_json(fig)


def cold() -> None:
    """Forget every cached result (loci, loop algebra, simulations): each configuration, and
    the baseline, starts cold."""
    from app.analysis.joint_loop import clear_caches
    from app.experiments.joint_step import analysis as js_analysis
    from app.page import variants

    from app.experiments.joint_track import parts

    js_analysis._locus.cache_clear()
    clear_caches()
    parts._CACHE.clear()
    variants.RESULTS.clear()


def student(url: str, label: str, values: list[float]) -> list[float]:
    """A headless student: connect, wait for the page, move the slider through `values`, one
    change after the page showed the previous one; each round trip in seconds."""
    from app.headless.wsclient import LabClient

    out = []
    with LabClient(url) as client:
        client.wait_status(1, timeout=60)
        for v in values:
            run = client.run()
            t0 = time.perf_counter()
            client.set_slider(label, v)
            client.wait_status(run + 1, timeout=30)
            out.append(time.perf_counter() - t0)
    return out


def server_side(lesson_id: str | None, slider: str, n: int, sim_processes: int | None = None,
                baseline: bool = True) -> dict[str, list[float]]:
    cold()
    lab = LabServer(sim_processes=sim_processes).start(lesson_id, port=free_port())
    lesson = lab.lessons[lab.default_lesson]
    spec = next((s for s in lesson.sliders if s.label.startswith(slider or "")), None)
    if spec is None:  # this lesson has no such slider: move its first one
        spec = lesson.sliders[0]
    try:
        # the student is another process, as a browser is: its websocket work does not share
        # the server's interpreter
        with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as other:
            moves = other.submit(student, lab.url, spec.label, values_for(spec, n))
            deadline = time.monotonic() + 120
            while not lab.sessions and time.monotonic() < deadline and not moves.done():
                time.sleep(0.01)
            (session,) = lab.sessions.values()
            views = []
            while not moves.done():
                views = session.views or views       # the page's views (gone once it closes)
                time.sleep(0.05)
            round_trip = moves.result()
            values = dict(session.values)
        stats = list(session.stats)[-n:]
    finally:
        lab.stop()
    out = {"round trip (slider sent → all figures received)": round_trip,
           "  in the session: all figures sent": [s["total"] for s in stats],
           "  in the session: linear figures sent": [s["linear"] for s in stats],
           "  in the session: then waiting for the simulations": [s["simulate"] for s in stats],
           "  in the session: then drawing them": [s["draw"] for s in stats]}
    if baseline:
        from app.page import variants

        times = []
        cold()
        for v in values_for(spec, n):      # the same values again: the same cache hits and misses
            values[spec.name] = v * spec.scale
            variants.RESULTS.clear()
            t0 = time.perf_counter()
            etype = get(lesson.scenario.experiment)
            exp = etype.from_lesson(lesson, values)
            a = etype.analyse(exp)
            s = etype.simulation(a, *variants.run(exp))
            for job in {variants.key(*j): j for view in views for j in view.variants(a)}.values():
                variants.run(*job)
            baseline_figures(etype.name, a, s, lesson)
            times.append(time.perf_counter() - t0)
        out[BASELINE] = times
    return out


def class_of(lesson_id: str | None, slider: str, students: int, rounds: int,
             sim_processes: int | None = None) -> list[float]:
    """`students` headless students, each its own process, drag the same slider through
    `rounds` values at once (each change sent as soon as that student's page showed the
    previous one); every round trip (slider sent → that student's figures received)."""
    cold()
    lab = LabServer(sim_processes=sim_processes).start(lesson_id, port=free_port())
    try:
        lesson = lab.lessons[lab.default_lesson]
        spec = next((s for s in lesson.sliders if s.label.startswith(slider)), lesson.sliders[0])
        with ProcessPoolExecutor(students, mp_context=multiprocessing.get_context("spawn")) as others:
            moves = [others.submit(student, lab.url, spec.label, values_for(spec, rounds)) for _ in range(students)]
            return [x for m in moves for x in m.result()]
    finally:
        lab.stop()


def load_browser_bench():
    path = ROOT / "bench" / "browser.py"
    if not path.is_file():
        return None
    spec = importlib.util.spec_from_file_location("armlab_bench_browser", path)
    mod = importlib.util.module_from_spec(spec)
    try:
        spec.loader.exec_module(mod)
    except Exception as exc:  # playwright missing, …
        print(f"browser part unavailable: {exc}")
        return None
    return mod if hasattr(mod, "e2e_latency") and hasattr(mod, "time_to_ready") else None


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=50, help="slider changes timed")
    ap.add_argument("--lesson", help="lesson id (default: the first lesson)")
    ap.add_argument("--slider", default="K_p", help="label (prefix) of the slider moved (the lesson's first "
                                                     "slider when it has none such)")
    ap.add_argument("--all", action="store_true", help="every lesson in turn, server side only, one student")
    ap.add_argument("--students", type=int, default=10, help="sessions moving a slider at once (1: skip)")
    ap.add_argument("--no-browser", action="store_true", help="skip the Chromium measurements")
    args = ap.parse_args(argv)

    from app.page.pool import default_processes

    if args.all:
        from app.lessons import load_lessons

        print(f"server side, every lesson, slider {args.slider!r} (else the first), n={args.n}, {os.cpu_count()} cores:")
        for lesson_id in load_lessons():
            res = server_side(lesson_id, args.slider, args.n, sim_processes=default_processes(), baseline=True)
            for name in ("round trip (slider sent → all figures received)", "  in the session: all figures sent",
                         "  in the session: linear figures sent"):
                print(f"  {lesson_id:<18} " + show(name.strip(), res[name]))
            rt = statistics.median(res["round trip (slider sent → all figures received)"])
            base = statistics.median(res[BASELINE])
            print(f"  {lesson_id:<18} ratio round trip / baseline (medians): {rt / base:.2f}")
        return 0

    print(f"server side, lesson {args.lesson or '(default)'}, slider {args.slider!r}, "
          f"{os.cpu_count()} cores:")
    for procs in (default_processes() or 1, 0):
        res = server_side(args.lesson, args.slider, args.n, sim_processes=procs, baseline=procs == 0)
        print(f" simulations in {procs} worker process{'es' * (procs != 1)}"
              f"{' (the default)' if procs == default_processes() else ''}" if procs else
              f" simulations in the session's thread{' (the default)' if default_processes() == 0 else ''}")
        for name, xs in res.items():
            print("  " + show(name, xs))
        rt = statistics.median(res["round trip (slider sent → all figures received)"])
        if procs == 0:
            base = statistics.median(res[BASELINE])
            print(f"  ratio round trip / baseline (medians): {rt / base:.2f}")

    if args.students > 1:
        for procs in (default_processes(), 0):
            xs = class_of(args.lesson, args.slider, args.students, rounds=max(3, args.n // args.students),
                          sim_processes=procs)
            print("  " + show(f"{args.students} students dragging a slider at once, {procs} workers", xs))

    if args.no_browser:
        return 0
    browser = load_browser_bench()
    if browser is None:
        print("browser part unavailable (bench/browser.py with e2e_latency and time_to_ready not found)")
        return 0
    from app.headless import browser as B

    extra = ["--lesson", args.lesson] if args.lesson else []
    argv_serve = [sys.executable, "-m", "app.cli", "serve", "--host", "127.0.0.1", "--port", str(B.free_port()), *extra]
    ready = browser.time_to_ready(argv_serve)
    print(f"time from `armlab serve` to a page ready in Chromium: {ready:.2f} s")
    with B.ServeProcess([sys.executable, "-m", "app.cli", "serve", "--host", "127.0.0.1", "--port",
                         str(B.free_port()), *extra], cwd=str(ROOT)) as srv:
        lat = browser.e2e_latency(srv.url, n=args.n, slider=None)
    print("  " + show("end to end (key press → last chart redrawn)", lat))
    return 0


if __name__ == "__main__":
    sys.exit(main())
