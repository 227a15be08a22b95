"""Headless Chromium for armlab pages: one launch recipe and one meaning of "ready", shared by
the e2e tests, `armlab shoot` and bench/browser.py.

Readiness is read from the page itself, never from a sleep:
1. the viser client has connected ("Connecting..." is gone);
2. the session's status line says "Status: up to date · run N" (the server writes it after it
   has sent every figure of its N-th computation);
3. every plotly chart has finished drawing. An init script wraps the global `Plotly.react`
   (viser calls it for every figure update) to count calls in flight and finished renders per
   chart, which also gives bench/browser.py its "plot redrawn" event;
4. every 3D scene node the server sent has a mounted three.js object (labels, HTML overlays
   that re-mount as their text changes, aside). There is no environment map to wait for: the
   arm is lit by lights alone (app/ui/scene.py), which SwiftShader does not spend seconds on.
"""
from __future__ import annotations

import os
import re
import shutil
import socket
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field

import numpy as np

CHROMIUM = "/usr/bin/chromium"
# Playwright's own browser download does not work here; Debian's chromium does, with these flags.
CHROMIUM_ARGS = (
    "--no-sandbox",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
)
VIEWPORT = {"width": 1280, "height": 800}

# The first connection takes ~1 s; the first chart of a session brings plotly.min.js (~4.8 MB)
# and the first computation runs the simulation, so "ready" gets a generous default.
CONNECT_TIMEOUT_S = 20.0
READY_TIMEOUT_S = 90.0

STATUS_RE = re.compile(r"Status:\s*up to date\s*·\s*run\s*(\d+)")

# Console/page messages that are not errors of ours:
# - SwiftShader's notices;
# - viser draws a new chart once at width 0 before measuring its box: plotly then computes a
#   NaN axis line for a stacked subplot (seen: "M59.5,NaNVNaN" on the voltage axis of the step
#   response) and Chromium refuses that path. The next draw, at the real size, is clean, and
#   `wait_ready` waits for it.
BENIGN_MESSAGES = (
    re.compile(r"Software WebGL", re.I),
    re.compile(r"GL Driver Message"),
    re.compile(r"GPU stall due to ReadPixels"),
    re.compile(r'<path> attribute d: Expected number, "M-?[\d.]+,NaNVNaN"'),
)

_INSTRUMENT_JS = r"""
(() => {
  if (window.__armlab) return;
  const A = window.__armlab = {calls: 0, done: 0, failed: 0, lastDone: 0};
  let P;
  const wrap = (v) => {
    if (!v || typeof v.react !== "function" || v.__armlabWrapped) return;
    const orig = v.react;
    v.react = function (gd, ...rest) {
      A.calls++;
      let r;
      try { r = orig.call(this, gd, ...rest); } catch (e) { A.done++; A.failed++; throw e; }
      Promise.resolve(r).then(
        () => { A.done++; A.lastDone = performance.now(); if (gd) gd.__armlabRenders = (gd.__armlabRenders || 0) + 1; },
        () => { A.done++; A.failed++; });
      return r;
    };
    v.__armlabWrapped = true;
  };
  Object.defineProperty(window, "Plotly", {
    configurable: true, enumerable: true,
    get() { return P; },
    set(v) { P = v; wrap(v); },
  });
})();
"""

# Everything "ready" needs, in one snapshot; `minRun` is null for "any run".
_STATE_JS = r"""
({minRun}) => {
  const text = document.body ? document.body.innerText : "";
  const m = text.match(/Status:\s*up to date\s*·\s*run\s*(\d+)/);
  const run = m ? parseInt(m[1], 10) : null;
  const A = window.__armlab || {calls: 0, done: 0};
  const plots = Array.from(document.querySelectorAll(".js-plotly-plot"));
  // Labels are HTML overlays that re-mount as their text changes: only 3D nodes must be mounted.
  const tree = window.__viserSceneTree ? window.__viserSceneTree.getState() : {};
  const refs = (window.__viserMutable && window.__viserMutable.nodeRefFromName) || {};
  const unmounted = Object.keys(tree).filter((n) => n !== "" && !refs[n]
    && !/Label/.test(((tree[n] || {}).message || {}).type || ""));
  const s = {
    connecting: text.includes("Connecting..."),
    computing: text.includes("Status: computing"),
    run,
    plotsPending: A.calls - A.done,
    plots: plots.length,
    // viser first draws a chart at width 0 (before its box is measured), then at its size;
    // a chart in a hidden tab keeps width 0 until its tab is shown
    plotsUndrawn: plots.filter((gd) => !gd._fullLayout || !gd.__armlabRenders
      || (gd.getClientRects().length > 0 && !(gd.layout && gd.layout.width > 0))).length,
    sinceLastPlot: A.lastDone ? performance.now() - A.lastDone : null,
    unmounted,
    status: (text.match(/Status:[^\n]*/) || [null])[0],
  };
  s.environment = !!(window.__viserMutable && window.__viserMutable.scene && window.__viserMutable.scene.environment);
  s.ready = !s.connecting && run !== null && (minRun === null || run >= minRun)
    && s.plotsPending === 0 && s.plotsUndrawn === 0 && unmounted.length === 0;
  return s;
}
"""

# Every chart, in page order, with its traces' decoded arrays (plotly keeps numpy arrays as
# base64 `bdata` in gd.data; gd._fullData holds the decoded typed arrays).
_PLOTS_JS = r"""
() => Array.from(document.querySelectorAll(".js-plotly-plot")).map((gd) => {
  const arr = (a) => (a == null ? null : Array.from(a, (v) => (typeof v === "number" ? v : Number(v))));
  const L = gd._fullLayout || {};
  const title = L.title && L.title.text ? L.title.text : "";
  return {
    title,
    renders: gd.__armlabRenders || 0,
    // what is drawn besides traces (a block diagram is shapes and annotations only)
    shapes: gd.querySelectorAll(".shapelayer path").length,
    annotations: gd.querySelectorAll(".annotation").length,
    traces: (gd._fullData || []).map((t) => ({
      type: t.type, name: t.name || "", visible: t.visible,
      x: arr(t.x), y: arr(t.y), z: t.z ? Array.from(t.z, (row) => arr(row)) : null,
    })),
  };
})
"""

_SLIDER_ID_JS = r"""
(label) => {
  const norm = (s) => s.replace(/\s+/g, " ").trim();
  const labels = Array.from(document.querySelectorAll("label[for]"));
  const want = norm(label);
  const hit = labels.find((l) => norm(l.textContent) === want)
    || labels.find((l) => norm(l.textContent).startsWith(want));
  if (!hit) return null;
  const root = document.getElementById(hit.getAttribute("for"));
  return root && root.querySelector("[role=slider]") ? hit.getAttribute("for") : null;
}
"""


URL_RE = re.compile(r"http://(?:127\.0\.0\.1|localhost|0\.0\.0\.0):(\d+)")


def free_port() -> int:
    """A TCP port free right now on 127.0.0.1 (viser would silently move past a busy one)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def serve_argv(port: int | None = None) -> list[str]:
    """`python -m app.cli serve` on 127.0.0.1 and a free port (or `port`)."""
    return [sys.executable, "-m", "app.cli", "serve", "--host", "127.0.0.1", "--port", str(port or free_port())]


class ServeProcess:
    """A server command (by default `python -m app.cli serve` on a free port) in a subprocess.
    Blocks until it prints its URL; keeps its output for failure messages."""

    def __init__(self, argv: list[str] | None = None, timeout: float = 60.0, cwd: str | None = None):
        self.argv = argv or serve_argv()
        self.proc = subprocess.Popen(self.argv, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                     text=True, bufsize=1, env={**os.environ, "PYTHONUNBUFFERED": "1"})
        self.lines: list[str] = []
        self.url: str | None = None
        self._seen = threading.Event()
        threading.Thread(target=self._read, daemon=True).start()
        if not self._seen.wait(timeout) or self.url is None:
            self.stop()
            raise RuntimeError(f"{' '.join(self.argv)!r} printed no URL within {timeout:g} s:\n{self.log()}")

    def _read(self) -> None:
        for line in self.proc.stdout:
            self.lines.append(line.rstrip("\n"))
            m = URL_RE.search(line)
            if m and self.url is None:
                self.url = f"http://127.0.0.1:{m.group(1)}"
                self._seen.set()
        self._seen.set()  # the process ended

    def log(self, last: int = 60) -> str:
        return "\n".join(self.lines[-last:])

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(5)

    def __enter__(self) -> "ServeProcess":
        return self

    def __exit__(self, *exc) -> None:
        self.stop()


class ReadyTimeout(TimeoutError):
    """The page did not become ready in time; the message says what it was waiting for."""


def chromium_executable() -> str | None:
    """Debian's chromium (or $ARMLAB_CHROMIUM), or None when there is none."""
    for cand in (os.environ.get("ARMLAB_CHROMIUM"), CHROMIUM, shutil.which("chromium")):
        if cand and os.path.exists(cand):
            return cand
    return None


def launch(playwright, headless: bool = True):
    """Launch Debian's chromium through Playwright (its own download does not work here)."""
    exe = chromium_executable()
    if exe is None:
        raise FileNotFoundError(f"no chromium at {CHROMIUM} (install Debian's `chromium` package)")
    return playwright.chromium.launch(executable_path=exe, args=list(CHROMIUM_ARGS), headless=headless)


@dataclass
class PageErrors:
    """Uncaught page exceptions and console errors, minus the known-benign ones."""
    errors: list[str] = field(default_factory=list)

    def watch(self, page) -> "PageErrors":
        page.on("pageerror", lambda e: self._add(f"pageerror: {e}"))
        page.on("console", lambda m: m.type == "error" and self._add(f"console.error: {m.text}"))
        return self

    def _add(self, text: str) -> None:
        if not any(p.search(text) for p in BENIGN_MESSAGES):
            self.errors.append(text)


def new_page(browser, viewport: dict | None = None):
    """A page in its own browser context (one context = one student), instrumented for
    `wait_ready`, with its errors collected in `page.armlab_errors` (a PageErrors)."""
    ctx = browser.new_context(viewport=viewport or VIEWPORT)
    ctx.add_init_script(_INSTRUMENT_JS)
    page = ctx.new_page()
    page.armlab_errors = PageErrors().watch(page)
    return page


def page_state(page, min_run: int | None = None) -> dict:
    return page.evaluate(_STATE_JS, {"minRun": min_run})


def wait_ready(page, run: int | None = None, timeout: float = READY_TIMEOUT_S,
               connect_timeout: float = CONNECT_TIMEOUT_S) -> int:
    """Wait until the session is connected, its status says "up to date" at a run ≥ `run`, every
    chart is drawn and every scene node is mounted; return the run number shown."""
    t0 = time.monotonic()
    try:
        page.wait_for_function("() => document.body && !document.body.innerText.includes('Connecting...')",
                               timeout=connect_timeout * 1000)
    except Exception as e:
        raise ReadyTimeout(f"not connected after {connect_timeout:g} s: {page_state(page)}") from e
    arg = {"minRun": run}
    while True:
        left = max(0.1, timeout - (time.monotonic() - t0))
        try:
            page.wait_for_function(f"(arg) => ({_STATE_JS})(arg).ready", arg=arg, timeout=left * 1000, polling=50)
        except Exception as e:
            raise ReadyTimeout(f"not ready (run ≥ {run}) after {timeout:g} s: {page_state(page, run)}") from e
        # Let the last chart and the 3D view paint before anyone looks at the pixels.
        page.evaluate("() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)))")
        shown = page_state(page, run)["run"]
        if shown is not None:              # else a newer computation started meanwhile: wait for it
            return shown


def status_run(page) -> int | None:
    """The run number of the status line when it says "up to date", else None."""
    m = STATUS_RE.search(page.inner_text("body"))
    return int(m.group(1)) if m else None


def plots(page) -> list[dict]:
    """Every chart on the page: {title, renders, shapes, annotations (drawn SVG elements),
    traces: [{type, name, visible, x, y, z}]}."""
    return page.evaluate(_PLOTS_JS)


def scene_node_types(page) -> dict[str, str]:
    """The scene nodes the client holds (viser's scene tree): name → message type."""
    return page.evaluate("""() => Object.fromEntries(Object.entries(window.__viserSceneTree ? window.__viserSceneTree.getState() : {})
        .map(([k, v]) => [k, (v.message || {}).type || '']))""")


_MESHES_ON_SCREEN_JS = r"""
(prefix) => {
  const m = window.__viserMutable;
  if (!m || !m.camera || !m.canvas) return null;
  const cam = m.camera, rect = m.canvas.getBoundingClientRect();
  cam.updateMatrixWorld();
  const V = cam.position.constructor;
  const shown = (o) => { for (let e = o; e; e = e.parent) if (!e.visible) return false; return true; };
  let meshes = 0, front = 0, x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
  for (const [name, obj] of Object.entries(m.nodeRefFromName)) {
    if (!obj || !name.startsWith(prefix)) continue;
    obj.updateWorldMatrix(true, true);
    obj.traverse((c) => {
      if (!c.isMesh || !c.geometry || !shown(c)) return;
      if (!c.geometry.boundingBox) c.geometry.computeBoundingBox();
      const b = c.geometry.boundingBox;
      meshes++;
      for (const x of [b.min.x, b.max.x]) for (const y of [b.min.y, b.max.y]) for (const z of [b.min.z, b.max.z]) {
        const v = new V(x, y, z).applyMatrix4(c.matrixWorld).project(cam);
        if (v.z < -1 || v.z > 1) continue;
        front++;
        const sx = rect.left + (v.x + 1) / 2 * rect.width, sy = rect.top + (1 - v.y) / 2 * rect.height;
        x0 = Math.min(x0, sx); x1 = Math.max(x1, sx); y0 = Math.min(y0, sy); y1 = Math.max(y1, sy);
      }
    });
  }
  const canvas = {x: rect.left, y: rect.top, width: rect.width, height: rect.height};
  if (!front) return {meshes, canvas, box: null, visible: null};
  const box = {x: x0, y: y0, width: x1 - x0, height: y1 - y0};
  const cx0 = Math.max(x0, rect.left), cy0 = Math.max(y0, rect.top);
  const cx1 = Math.min(x1, rect.right), cy1 = Math.min(y1, rect.bottom);
  const visible = cx1 > cx0 && cy1 > cy0 ? {x: cx0, y: cy0, width: cx1 - cx0, height: cy1 - cy0} : null;
  return {meshes, canvas, box, visible};
}
"""


def meshes_on_screen(page, prefix: str) -> dict | None:
    """Where the visible meshes of the scene nodes named `prefix…` land on the page: {meshes,
    canvas, box (their projected bounding box, page pixels), visible (box ∩ canvas, or None)}."""
    return page.evaluate(_MESHES_ON_SCREEN_JS, prefix)


def watch_meshes(page, prefix: str, every_ms: int = 100) -> None:
    """Start sampling `meshes_on_screen` in the page every `every_ms`, keeping the sample with
    the least of its box in view (the arm moves while the test does other things)."""
    page.evaluate("""([fn, prefix, every]) => {
        const f = eval(fn), W = window.__armlabWatch = {t0: performance.now(), n: 0, worst: null, share: 2};
        const share = (w) => { if (!w || !w.box || !w.visible) return 0;
            const a = w.box.width * w.box.height; return a > 0 ? w.visible.width * w.visible.height / a : 0; };
        W.timer = setInterval(() => { const w = f(prefix); W.n++; const s = share(w);
            if (s < W.share) { W.share = s; W.worst = w; } }, every);
    }""", [_MESHES_ON_SCREEN_JS, prefix, every_ms])


def watched_meshes(page) -> dict:
    """{seconds, samples, share (least share of the box in view), worst (that sample)} since
    `watch_meshes`; the sampling goes on."""
    return page.evaluate("""() => { const W = window.__armlabWatch;
        return {seconds: (performance.now() - W.t0) / 1000, samples: W.n, share: W.share, worst: W.worst}; }""")


def slider(page, label: str):
    """The thumb (role=slider) of the slider whose label text is `label` (or starts with it)."""
    sid = page.evaluate(_SLIDER_ID_JS, label)
    if sid is None:
        raise LookupError(f"no slider labelled {label!r}; labels: {slider_labels(page)}")
    return page.locator(f"[id='{sid}'] [role=slider]")


def slider_box(page, label: str):
    """The number box beside the slider labelled `label` (viser puts it next to the track)."""
    slider(page, label)                                   # the same lookup, the same error
    sid = page.evaluate(_SLIDER_ID_JS, label)
    return page.locator(f"[id='{sid}']").locator("xpath=..").locator("input:not([type=hidden])")


def slider_labels(page) -> list[str]:
    return page.evaluate(r"""() => Array.from(document.querySelectorAll("label[for]"))
        .filter((l) => { const r = document.getElementById(l.getAttribute("for")); return r && r.querySelector("[role=slider]"); })
        .map((l) => l.textContent.replace(/\s+/g, " ").trim())""")


def dismiss_notifications(page, timeout: float = 5.0) -> list[str]:
    """Close viser's toasts (e.g. "Software WebGL rendering detected") so that they hide nothing
    on a screenshot; returns the texts of the toasts seen. Toasts that keep coming back (or do
    not close) within `timeout` are left on the page."""
    seen: list[str] = []
    t_end = time.monotonic() + timeout
    while True:
        texts = page.evaluate(r"""() => Array.from(document.querySelectorAll(".mantine-Notification-root")).map((n) => {
            n.querySelectorAll(".mantine-Notification-closeButton").forEach((b) => b.click());
            return n.innerText.replace(/\s+/g, " ").trim(); })""")
        seen += [t for t in texts if t not in seen]
        if not texts or time.monotonic() > t_end:
            return seen
        time.sleep(0.1)


def screenshot_array(page, clip: dict | None = None) -> np.ndarray:
    """A screenshot as an H×W×3 uint8 array (RGB)."""
    import imageio.v3 as iio

    png = page.screenshot(clip=clip) if clip else page.screenshot()
    return np.asarray(iio.imread(png))[..., :3]


def background(img: np.ndarray) -> np.ndarray:
    """The image's dominant colour (RGB)."""
    colours, counts = np.unique(img.reshape(-1, img.shape[-1]), axis=0, return_counts=True)
    return colours[counts.argmax()]


def drawn_fraction(img: np.ndarray, bg: np.ndarray | None = None, tol: int = 24) -> float:
    """Fraction of pixels that differ from the background colour `bg` (default: the image's
    dominant colour) by more than `tol` in some channel."""
    bg = background(img) if bg is None else bg
    return float((np.abs(img.astype(np.int16) - np.asarray(bg, np.int16)).max(axis=-1) > tol).mean())
