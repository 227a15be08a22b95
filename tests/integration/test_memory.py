"""Memory given back (app/memory.py), in a fresh interpreter so that the arenas it limits are
its own: students come, move K_p and leave, ten at a time; after the first cycles the server's
resident memory stays within a bound, and no session object survives its student. A bounded soak:
`python bench/class.py soak` runs the long one."""
from __future__ import annotations

import json
import subprocess
import sys

from app import ROOT

SCRIPT = r"""
import gc, json, os, time
from app.ui.server import LabServer
from app.ui.session import Session
from app.headless.wsclient import LabClient

def rss():
    return int(open(f"/proc/{os.getpid()}/status").read().split("VmRSS:")[1].split()[0]) / 1024

lab = LabServer(sim_processes=0).start("geared-joint", port=0, warm_up=False)
time.sleep(0.5)
idle = rss()
out = []
for k in range(%(rounds)d):
    clients = [LabClient(lab.url) for _ in range(10)]
    for i, c in enumerate(clients):
        c.wait_status(1, timeout=120)
        run = c.run()
        c.set_slider("K_p", 30.0 + i)
        c.wait_status(run + 1, timeout=120)
    for c in clients:
        c.close()
    t = time.monotonic()
    while lab.sessions and time.monotonic() - t < 30:
        time.sleep(0.05)
    time.sleep(lab.trimmer.delay + 0.5)
    gc.collect()
    out.append(rss())
alive = sum(isinstance(o, Session) for o in gc.get_objects())
print(json.dumps({"idle": idle, "rss": out, "alive": alive, "sessions": len(lab.sessions), "trims": lab.trimmer.trims}))
lab.stop()
"""


def test_students_who_leave_take_their_memory_along():
    proc = subprocess.run([sys.executable, "-c", SCRIPT % {"rounds": 8}], cwd=ROOT, capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    r = json.loads(next(line for line in proc.stdout.splitlines() if line.startswith("{")))
    assert r["sessions"] == 0 and r["alive"] == 0, r
    assert r["trims"] >= 1
    rss, idle = r["rss"], r["idle"]
    mid = lambda xs: sorted(xs)[len(xs) // 2]                            # noqa: E731 (a round's own peak aside)
    # 80 students come and go: the server ends within 200 MB of idle (glibc's defaults, no trim:
    # +525 MB), and the last three rounds stand within 60 MB of the first three (defaults: +81)
    assert mid(rss[-3:]) - idle <= 200.0, (idle, rss)
    assert mid(rss[-3:]) - mid(rss[:3]) <= 60.0, (idle, rss)
