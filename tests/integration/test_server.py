"""The class server, driven over its websocket like browsers would: sessions are independent,
stale work is dropped, failures stay with one student, a disconnect frees the session, the
port is ours or refused."""
from __future__ import annotations

import base64
import gc
import json
import socket
import subprocess
import sys
import time
import urllib.request
import weakref

import numpy as np
import pytest

from app import ROOT
from app.analysis import linear
from app.ui.server import LabServer, PortInUse
from app.ui.chrome import STORAGE_KEY
from app.ui.timeline import TIME_LABEL
from app.ui.views.base import CURSOR_NAME

from .conftest import free_port, wait_until


def plot(client, prefix: str) -> dict:
    return next(v for k, v in client.plots().items() if k.startswith(prefix))


def trace(fig: dict, name: str) -> tuple[np.ndarray, np.ndarray]:
    """x, y of the named trace of a plotly JSON figure (numpy arrays travel as base64)."""
    def arr(v):
        if isinstance(v, dict) and "bdata" in v:
            return np.frombuffer(base64.b64decode(v["bdata"]), dtype=v["dtype"])
        return np.asarray(v, dtype=float)
    t = next(t for t in fig["data"] if t.get("name") == name)
    return arr(t["x"]), arr(t["y"])


def without_cursor(plots: dict) -> dict:
    """The figures without the time cursor (it follows each page's own replay clock)."""
    out = {}
    for title, fig in plots.items():
        layout = dict(fig.get("layout", {}))
        if "shapes" in layout:
            layout["shapes"] = [s for s in layout["shapes"] if s.get("name") != CURSOR_NAME]
        out[title] = {**fig, "layout": layout}
    return out


def test_page_is_served_on_the_asked_port(lab):
    assert lab.host == "127.0.0.1"
    with urllib.request.urlopen(lab.url, timeout=10) as r:
        assert r.status == 200
        assert b"<html" in r.read(2000).lower()


def test_two_sessions_are_independent(connect):
    a, sa = connect()
    b, sb = connect()
    assert sa is not sb
    b_plots, b_run = json.dumps(without_cursor(b.plots()), sort_keys=True), b.run()

    a.set_slider("K_p", 35.0)
    a.wait_status(2)
    assert sa.values["Kp"] == 35.0
    assert "K_p = 35" in next(k for k in a.plots() if k.startswith("Root locus against K_d"))
    time.sleep(0.5)  # B would have had time to receive anything A caused
    assert sb.values["Kp"] == 20.0 and b.run() == b_run == 1
    assert json.dumps(without_cursor(b.plots()), sort_keys=True) == b_plots
    assert "K_p = 20" in next(k for k in b.plots() if k.startswith("Root locus against K_d"))


def test_marked_poles_follow_the_slider(connect):
    from app.experiments import joint_step

    a, sa = connect()
    a.set_slider("K_d", 0.2)
    a.wait_status(2)
    poles = linear.closed_loop_poles(joint_step.analyse(joint_step.from_lesson(sa.lesson, sa.values)).loop)
    x, y = trace(plot(a, "Root locus against K_p"), "current poles")
    np.testing.assert_allclose(np.sort_complex(x + 1j * y), poles, rtol=1e-9, atol=1e-9)


def test_figures_are_sent_only_when_they_change(connect):
    from app.ui.views.core import RootLocusView, StepResponseView

    a, sa = connect()
    loci = [v for v in sa.views if isinstance(v, RootLocusView)]
    step = next(v for v in sa.views if isinstance(v, StepResponseView))
    before = [v.sends for v in loci], step.sends
    a.set_slider("θ* step", 2.0)              # the step size does not change the loop
    a.wait_status(2)
    assert [v.sends for v in loci] == before[0] and step.sends > before[1]
    a.set_slider("K_d", 0.1)                  # the gains do
    a.wait_status(3)
    assert all(v.sends > n for v, n in zip(loci, before[0]))


def test_latest_value_wins(connect):
    a, sa = connect()
    values = [20.0 + 0.5 * i for i in range(1, 31)]
    for v in values:                      # a drag: 30 values, faster than one computation
        a.set_slider("K_p", v)
    wait_until(lambda: sa.shown_values.get("Kp") == values[-1], timeout=30, what="the last value shown")
    run = wait_until(lambda: a.run() == sa.run and sa.run, what="the browser up to date")
    assert sa.stats and run < 1 + len(values), "every stale value was computed"
    assert sa.inbox.dropped > 0
    # what is on screen is the last value, and nothing is left to do
    assert f"K_p = {values[-1]:g}" in next(k for k in a.plots() if k.startswith("Root locus against K_d"))
    time.sleep(0.5)
    assert a.run() == run


def test_a_raising_callback_is_contained(connect, lab):
    a, sa = connect()
    b, sb = connect()

    def boom(*args, **kw):
        raise RuntimeError("boom in the worker")

    sa.compute = boom                      # the worker's job raises
    a.set_slider("K_p", 40.0)
    note = a.wait(lambda s: next((n for n in s.notifications if n["title"] == "Error"), None), what="error")
    assert "boom in the worker" in note["body"] and note["color"] == "red"
    assert a.wait(lambda s: "error" in (a.status() or ""), what="error status")

    def boom_gui(*args, **kw):
        raise ValueError("boom in a GUI callback")

    sa.controls.on_slider = boom_gui        # the slider callback itself raises
    a.set_slider("K_p", 41.0)
    a.wait(lambda s: any("GUI callback" in n["body"] for n in s.notifications), what="second error")

    b.set_slider("K_p", 30.0)               # the other student never noticed
    b.wait_status(2)
    assert not any(n["title"] == "Error" for n in b.state.notifications)
    with urllib.request.urlopen(lab.url, timeout=10) as r:
        assert r.status == 200

    del sa.compute, sa.controls.on_slider   # A's session goes on
    run = sa.run
    a.set_slider("K_p", 45.0)
    a.wait_status(run + 1)
    assert sa.values["Kp"] == 45.0


def test_out_of_range_value_is_clamped_and_said(connect):
    a, sa = connect()
    a.set_slider("K_p", 500.0)              # a typed number beyond the slider
    note = a.wait(lambda s: next((n for n in s.notifications if n["title"] == "Value clamped"), None),
                  what="clamp note")
    assert "100" in note["body"]
    a.wait(lambda s: a.find("K_p", "Slider").value == 100.0, what="slider reset")
    a.wait_status(2)
    assert sa.values["Kp"] == 100.0


def test_unknown_lesson_from_the_browser_is_ignored(connect):
    a, sa = connect()
    a.set_value(a.find("Lesson", "Dropdown"), "../../etc/passwd")
    time.sleep(0.5)
    assert sa.lesson.id == "geared-joint" and sa.errors == 0
    a.set_slider("K_p", 22.0)
    a.wait_status(2)


def test_lesson_picker_previous_next_and_memory(connect, lab):
    ids = list(lab.lessons)
    i0 = ids.index(lab.default_lesson)
    ids = ids[i0:]                       # from the lab's default lesson on, in the course's order
    assert len(ids) >= 2
    a, sa = connect()
    assert sa.lesson.id == ids[0] == lab.default_lesson
    a.click("Next ▶")
    wait_until(lambda: sa.lesson.id == ids[1] and sa.run >= 2, what="next lesson")
    assert a.state.storage[STORAGE_KEY] == ids[1]
    assert a.find("Lesson", "Dropdown").value == lab.lessons[ids[1]].label
    labels = {e.props.get("label") for e in a.state.elements.values() if "Slider" in e.type}
    timeline = {TIME_LABEL} if "arm" in lab.lessons[ids[1]].views else set()   # the replay's time slider
    assert labels == {s.label for s in lab.lessons[ids[1]].sliders} | timeline
    a.click("◀ Previous")
    wait_until(lambda: sa.lesson.id == ids[0] and sa.run >= 3, what="previous lesson")
    run0 = sa.run
    a.set_value(a.find("Lesson", "Dropdown"), lab.lessons[ids[1]].label)
    wait_until(lambda: sa.lesson.id == ids[1], what="picked lesson")
    a.wait(lambda s: s.storage.get(STORAGE_KEY) == ids[1], what="stored lesson")
    wait_until(lambda: sa.run > run0, what="the picked lesson computed")
    storage = dict(a.state.storage)
    a.close()

    b, sb = connect(storage=storage)        # the same browser, reloaded: clean, same lesson
    assert sb is not sa and sb.lesson.id == ids[1] and sb.run == 1
    assert sb.values == lab.lessons[ids[1]].initial_values()


def test_disconnect_frees_the_session(connect, lab):
    a, sa = connect()
    threads = sa.threads()
    assert len(threads) == 2 and all(t.is_alive() for t in threads)   # worker + replay
    ref = weakref.ref(sa)
    cid = next(k for k, v in lab.sessions.items() if v is sa)
    del sa
    a.close()
    wait_until(lambda: cid not in lab.sessions, what="session dropped")
    wait_until(lambda: not any(t.is_alive() for t in threads), timeout=5, what="threads ended")
    for _ in range(20):
        gc.collect()
        if ref() is None:
            break
        time.sleep(0.1)
    assert ref() is None, "the session is still referenced"


def test_replay_sends_at_least_30_poses_a_second(connect):
    """While the arm moves, its links are posed at least 30 times a second (a link frame's local
    pose is re-sent only when it changed: app/ui/scene.py): count the best half second of the
    first replay."""
    a, sa = connect()
    a.set_slider("θ* step", 40.0)          # the biggest step: the forearm swings ~0.4 rad
    a.wait_status(2)
    time.sleep(2.5)
    times = sorted({t for t, name in a.state.poses if name.startswith("/armlab/arm/")})
    best = max(sum(1 for u in times if t <= u < t + 0.5) for t in times)
    assert best >= 15, f"{best} poses in the best half second"


def test_busy_port_is_refused_in_process():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        with pytest.raises(PortInUse, match=str(port)):
            LabServer().start(port=port, warm_up=False)


def test_busy_port_makes_serve_exit_with_a_message():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        proc = subprocess.run([sys.executable, "-m", "app.cli", "serve", "--port", str(port)], cwd=ROOT,
                              capture_output=True, text=True, timeout=120)
    assert proc.returncode != 0
    assert f"port {port}" in proc.stderr and "in use" in proc.stderr
    assert "serving" not in proc.stdout


def test_free_port_is_used_as_asked():
    port = free_port()
    lab = LabServer().start(port=port, warm_up=False)
    try:
        assert lab.port == port and lab.server.get_port() == port
    finally:
        lab.stop()


@pytest.mark.parametrize("lesson", ["geared-joint", "pid", "state-space", "accuracy", "pd-tacho"])
def test_simulations_in_worker_processes_give_the_same_page(lesson, monkeypatch):
    """The pool path (the default on two cores or more) against the in-thread one: the same
    figures, byte for byte. In-thread, no view simulates while drawing: every extra run a view
    draws (other structure, ramp, anti-windups, designs) was named in its variants() and
    simulated with the page's own."""
    from app.page import variants
    from app.headless.wsclient import LabClient

    undeclared = []
    real = variants.run

    def run(exp, loops=None):
        if getattr(variants._current, "batch", None) is not None:
            undeclared.append(exp.controller)
        return real(exp, loops)

    monkeypatch.setattr(variants, "run", run)
    out = {}
    for procs in (1, 0):
        variants.RESULTS.clear()
        lab = LabServer(sim_processes=procs).start(lesson, port=free_port(), warm_up=False)
        try:
            assert (lab.sims is not None) == (procs > 0)
            with LabClient(lab.url) as c:
                c.wait_status(1, timeout=60)
                (session,) = lab.sessions.values()
                spec = session.lesson.sliders[0]
                value = round(spec.clamp(spec.initial + 3 * spec.step) / spec.scale, 9)
                c.set_slider(spec.label, value)
                c.wait_status(2, timeout=60)
                out[procs] = without_cursor(c.plots())
                assert session.shown_values[spec.name] == pytest.approx(value * spec.scale)
                assert session.errors == 0
        finally:
            lab.stop()
    assert undeclared == []
    assert out[1].keys() == out[0].keys() and len(out[0]) >= 3
    for title in out[0]:
        assert out[1][title] == out[0][title], title


def test_a_dead_simulation_worker_is_replaced():
    """A worker process killed under the page: the computation still completes (its job done in
    the server's process), no error reaches the student, and the next one uses a new worker."""
    import os
    import signal

    from app.headless.wsclient import LabClient

    lab = LabServer(sim_processes=1).start("pid", port=free_port(), warm_up=False)
    try:
        with LabClient(lab.url) as c:
            c.wait_status(1, timeout=60)
            (session,) = lab.sessions.values()
            (pid,) = list(lab.sims._pool._processes)          # noqa: SLF001  (the one worker)
            os.kill(pid, signal.SIGKILL)
            wait_until(lambda: not lab.sims._pool._processes or pid not in lab.sims._pool._processes
                       or not lab.sims._pool._processes[pid].is_alive(), what="the worker to die")
            for run, kp in ((2, 21.0), (3, 22.0)):
                c.set_slider("K_p", kp)
                c.wait_status(run, timeout=60)
                assert session.shown_values["Kp"] == kp
            assert session.errors == 0
            assert pid not in lab.sims._pool._processes
    finally:
        lab.stop()


def _children(pid: int) -> set[int]:
    """Processes whose parent is pid (Linux /proc)."""
    import os

    out = set()
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as f:
                    ppid = int(f.read().rsplit(")", 1)[1].split()[1])
            except (OSError, ValueError, IndexError):
                continue
            if ppid == pid:
                out.add(int(entry))
    return out


def _alive(pid: int) -> bool:
    import os

    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.parametrize("how", ["terminate", "kill"])
def test_a_stopped_server_leaves_no_simulation_worker_behind(how):
    """`armlab serve` stopped by SIGTERM shuts its pool down and exits 0; killed outright
    (SIGKILL: nothing of it runs), its workers notice that their parent is gone and exit."""
    from app.headless import browser as B

    with B.ServeProcess([*B.serve_argv(), "--lesson", "pid"]) as srv:
        proc = srv.proc
        wait_until(lambda: any("armlab: serving" in line for line in srv.lines), timeout=60, what="serving")
        workers = wait_until(lambda: {c for c in _children(proc.pid) if _alive(c)}, timeout=60,
                             what="the simulation workers")
        getattr(proc, how)()
        code = proc.wait(timeout=30)
        if how == "terminate":
            assert code == 0
        wait_until(lambda: not any(_alive(w) for w in workers), timeout=20, what="the workers to exit")
