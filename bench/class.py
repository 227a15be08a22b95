"""A class against one server: its memory as students come and go, its latency as they work.

    python bench/class.py soak [--cycles 1000] [--at-once 20] [--lesson geared-joint]
    python bench/class.py students [--n 10,20,40] [--think 2] [--seconds 30] [--lesson geared-joint]

The server is `armlab serve` in a process of its own (its memory and CPU read from /proc, its
simulation workers included); the students are headless websocket clients (app/headless/wsclient.py)
in a pool of processes, as browsers are. These machines have 2 cores: the students' own CPU
competes with the server's, and is reported.

soak: cycles of connect — wait for the page — move K_p — wait for "up to date" — disconnect,
`--at-once` students at a time. Prints the server's resident memory (the process tree's and the
main process's) when idle, after every 100 cycles, and at the end after the last student left.

students: N students each moving K_p to a random value, waiting for "up to date", thinking up to
`--think` s, again, for `--seconds`; slider → page up to date p50 / p95 / max, the server's CPU.
"""
from __future__ import annotations

import argparse
import multiprocessing
import os
import random
import socket
import statistics
import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def rss_mb(pid: int) -> float:
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return 0.0


def tree(pid: int) -> list[int]:
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        out.append(p)
        try:
            with open(f"/proc/{p}/task/{p}/children") as f:
                todo += [int(c) for c in f.read().split()]
        except OSError:
            pass
    return out


def cpu_s(pids: list[int]) -> float:
    total = 0.0
    for p in pids:
        try:
            with open(f"/proc/{p}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
            total += (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
        except OSError:
            pass
    return total


def start_server(lesson: str) -> tuple[subprocess.Popen, str]:
    port = free_port()
    proc = subprocess.Popen([sys.executable, "-m", "app.cli", "serve", "--lesson", lesson, "--port", str(port)],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    deadline = time.monotonic() + 180
    while time.monotonic() < deadline:
        if "serving" in proc.stdout.readline():
            return proc, f"http://127.0.0.1:{port}"
    proc.kill()
    raise RuntimeError("the server did not start")


def kp(rng: random.Random, now: float | None) -> float:
    """A K_p on geared-joint's slider grid (step 0.5), not the one shown: a drag's value."""
    while True:
        v = round(rng.uniform(10, 60) * 2) / 2
        if v != now:
            return v


def visit(url: str, seed: int) -> float:
    """One student: connect, wait for the page, move K_p, wait for it, leave; the move's round trip."""
    from app.headless.wsclient import LabClient

    rng = random.Random(seed)
    with LabClient(url) as c:
        c.wait_status(1, timeout=120)
        run = c.run()
        t0 = time.perf_counter()
        c.set_slider("K_p", kp(rng, 20.0))
        c.wait_status(run + 1, timeout=120)
        return time.perf_counter() - t0


def work(url: str, seed: int, think: float, seconds: float) -> list[float]:
    """One student for `seconds`: move K_p, wait for the page, think up to `think` s, again."""
    from app.headless.wsclient import LabClient

    rng = random.Random(seed)
    out = []
    with LabClient(url) as c:
        c.wait_status(1, timeout=120)
        end, now = time.monotonic() + seconds, 20.0
        while time.monotonic() < end:
            run = c.run()
            t0 = time.perf_counter()
            now = kp(rng, now)
            c.set_slider("K_p", now)
            c.wait_status(run + 1, timeout=120)
            out.append(time.perf_counter() - t0)
            time.sleep(rng.uniform(0, think))
    return out


def soak(args) -> None:
    proc, url = start_server(args.lesson)
    try:
        time.sleep(3.0)
        base_tree, base_main = sum(rss_mb(p) for p in tree(proc.pid)), rss_mb(proc.pid)
        print(f"idle: server tree {base_tree:.0f} MB, main process {base_main:.0f} MB")
        done, seed = 0, 0
        with ProcessPoolExecutor(args.at_once, mp_context=multiprocessing.get_context("spawn")) as pool:
            while done < args.cycles:
                batch = min(args.at_once, args.cycles - done)
                rts = list(pool.map(visit, [url] * batch, range(seed, seed + batch)))
                seed += batch
                done += batch
                if done % 100 == 0 or done == args.cycles:
                    time.sleep(1.0)
                    t, m = sum(rss_mb(p) for p in tree(proc.pid)), rss_mb(proc.pid)
                    print(f"after {done:5d} cycles: tree {t:.0f} MB (+{t - base_tree:.0f}), main {m:.0f} MB "
                          f"(+{m - base_main:.0f}); last batch's move p50 {1000 * statistics.median(rts):.0f} ms",
                          flush=True)
    finally:
        proc.terminate()
        proc.wait(timeout=60)


def students(args) -> None:
    proc, url = start_server(args.lesson)
    try:
        for n in (int(x) for x in args.n.split(",")):
            time.sleep(2.0)
            pids = tree(proc.pid)
            c0, t0 = cpu_s(pids), time.monotonic()
            with ProcessPoolExecutor(n, mp_context=multiprocessing.get_context("spawn")) as pool:
                moves = list(pool.map(work, [url] * n, range(n), [args.think] * n, [args.seconds] * n))
            busy = (cpu_s(tree(proc.pid)) - c0) / (time.monotonic() - t0)
            xs = sorted(1000 * x for m in moves for x in m)
            p95 = xs[int(0.95 * (len(xs) - 1))]
            print(f"{n:3d} students: {len(xs)} moves, p50 {statistics.median(xs):.0f} / p95 {p95:.0f} / "
                  f"max {xs[-1]:.0f} ms; server {100 * busy:.0f} % of one core; memory "
                  f"{sum(rss_mb(p) for p in tree(proc.pid)):.0f} MB", flush=True)
    finally:
        proc.terminate()
        proc.wait(timeout=60)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="what", required=True)
    s = sub.add_parser("soak")
    s.add_argument("--cycles", type=int, default=1000)
    s.add_argument("--at-once", type=int, default=20)
    s.add_argument("--lesson", default="geared-joint")
    w = sub.add_parser("students")
    w.add_argument("--n", default="10,20,40")
    w.add_argument("--think", type=float, default=2.0)
    w.add_argument("--seconds", type=float, default=30.0)
    w.add_argument("--lesson", default="geared-joint")
    args = ap.parse_args()
    soak(args) if args.what == "soak" else students(args)


if __name__ == "__main__":
    main()
