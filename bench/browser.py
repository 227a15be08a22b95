"""What a student waits for, measured in headless Chromium.

    python bench/browser.py [--n 50] [--lesson ID | --all] [--slider LABEL]

- `time_to_ready(argv)`: seconds from starting `armlab serve` (a subprocess) until its page is
  ready in the browser (connected, status "up to date", charts drawn, scene mounted).
- `e2e_latency(url, n)`: per slider key press, seconds from the keydown in the page until the
  last chart of the resulting computation has been redrawn (the end of `Plotly.react`, timed by
  the page's own clock, so Playwright's round trips do not count).

Prints p50/p95. Absolute times: these machines are noisy, compare runs made back to back.
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time

from playwright.sync_api import sync_playwright

from app.headless import browser as B

_ARM_KEY_JS = r"""
() => { window.__armlabKeyAt = null;
  document.addEventListener("keydown", () => { window.__armlabKeyAt = performance.now(); }, {capture: true, once: true}); }
"""


def e2e_latency(url: str, n: int = 50, slider: str | None = None, timeout: float = 30.0) -> list[float]:
    """n slider steps (ArrowRight, turning at the ends of the range), each timed from keydown to
    the last chart redrawn for the computation it triggered; seconds."""
    out: list[float] = []
    with sync_playwright() as pw:
        browser = B.launch(pw)
        try:
            page = B.new_page(browser)
            page.goto(url)
            run = B.wait_ready(page)
            thumb = B.slider(page, slider) if slider else page.locator("[role=slider]").first
            key = "ArrowRight"
            for _ in range(n):
                now, hi, lo = (float(thumb.get_attribute(a)) for a in ("aria-valuenow", "aria-valuemax", "aria-valuemin"))
                if key == "ArrowRight" and now >= hi:
                    key = "ArrowLeft"
                elif key == "ArrowLeft" and now <= lo:
                    key = "ArrowRight"
                page.evaluate(_ARM_KEY_JS)
                thumb.press(key)
                run = B.wait_ready(page, run=run + 1, timeout=timeout)
                t_key, t_plot = page.evaluate("() => [window.__armlabKeyAt, window.__armlab.lastDone]")
                if t_key is None or t_plot is None or t_plot < t_key:
                    raise RuntimeError("no chart redrawn after the key press")
                out.append((t_plot - t_key) / 1000.0)
            errors = page.armlab_errors.errors
            if errors:
                raise RuntimeError("errors in the page: " + "; ".join(errors))
        finally:
            browser.close()
    return out


def time_to_ready(argv: list[str] | None = None, path: str = "/", timeout: float = 120.0,
                  parts: dict | None = None) -> float:
    """Seconds from starting the server command `argv` (default: `python -m app.cli serve` on a
    free port) until its page at `path` is ready in Chromium (launched beforehand, not counted).
    `parts`, if given, receives {"url": seconds until the server printed its URL}."""
    with sync_playwright() as pw:
        browser = B.launch(pw)
        try:
            page = B.new_page(browser)
            t0 = time.perf_counter()
            with B.ServeProcess(argv or B.serve_argv(), timeout=timeout) as srv:
                if parts is not None:
                    parts["url"] = time.perf_counter() - t0
                page.goto(srv.url + path)
                B.wait_ready(page, timeout=timeout)
                return time.perf_counter() - t0
        finally:
            browser.close()


def percentile(xs: list[float], p: float) -> float:
    xs = sorted(xs)
    k = (len(xs) - 1) * p / 100
    f = int(k)
    return xs[f] if f + 1 >= len(xs) else xs[f] + (xs[f + 1] - xs[f]) * (k - f)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=50, help="slider steps timed")
    ap.add_argument("--ready-repeat", type=int, default=3, help="server starts timed")
    ap.add_argument("--lesson", help="lesson id (default: the server's default lesson)")
    ap.add_argument("--all", action="store_true", help="the e2e latency of every lesson in turn (no server starts)")
    ap.add_argument("--slider", help="slider label (default: the first slider)")
    args = ap.parse_args(argv)
    if args.all:
        from app.lessons import load_lessons

        for lesson_id in load_lessons():
            with B.ServeProcess([*B.serve_argv(), "--lesson", lesson_id]) as srv:
                ms = [x * 1000 for x in e2e_latency(srv.url, n=args.n, slider=args.slider)]
            print(f"{lesson_id:<18} e2e latency, n={len(ms)}: p50 {percentile(ms, 50):4.0f} ms, "
                  f"p95 {percentile(ms, 95):4.0f} ms, max {max(ms):4.0f} ms", flush=True)
        return 0
    extra = ["--lesson", args.lesson] if args.lesson else []

    ready, url = [], []
    for _ in range(args.ready_repeat):
        parts: dict = {}
        ready.append(time_to_ready([*B.serve_argv(), *extra], parts=parts))
        url.append(parts["url"])
    print(f"time to ready (armlab serve → page ready), {len(ready)} starts: "
          f"min {min(ready):.2f} s, median {statistics.median(ready):.2f} s, max {max(ready):.2f} s "
          f"(of which the server printing its URL: median {statistics.median(url):.2f} s)")

    with B.ServeProcess([*B.serve_argv(), *extra]) as srv:
        lat = e2e_latency(srv.url, n=args.n, slider=args.slider)
    ms = [x * 1000 for x in lat]
    print(f"e2e latency (key press → last chart redrawn), n={len(ms)}: "
          f"p50 {percentile(ms, 50):.0f} ms, p95 {percentile(ms, 95):.0f} ms, max {max(ms):.0f} ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())
