"""What replicas behind a proxy need of `armlab serve` (app.ui.gate): /healthz answers without a
join code; draining (SIGTERM) takes no new student — /healthz and a new websocket answer 503 — while
the connected ones go on working until they leave or the grace period ends."""
from __future__ import annotations

import http.client
import signal
import subprocess
import sys
import threading
import time

import pytest
from websockets.exceptions import InvalidStatus

from app import ROOT
from app.headless.wsclient import LabClient
from app.ui.server import LabServer

from .conftest import free_port, wait_until


def status(port: int, path: str = "/healthz", cookie: str | None = None) -> tuple[int, bytes]:
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    conn.request("GET", path, headers={} if cookie is None else {"Cookie": cookie})
    r = conn.getresponse()
    out = r.status, r.read()
    conn.close()
    return out


def test_health_answers_with_and_without_a_join_code(lab):
    assert status(lab.port)[0] == 200 and status(lab.port)[1].startswith(b"ok: ")
    gated = LabServer(sim_processes=0).start("geared-joint", host="127.0.0.1", port=free_port(), warm_up=False,
                                             join_code="ABCD23")
    try:
        assert status(gated.port) == (200, b"ok: 0 students connected\n")
        assert b"join code" in status(gated.port, "/")[1]             # the rest still asks for the code
    finally:
        gated.stop()


def test_draining_takes_no_new_student_and_lets_the_connected_one_work():
    lab = LabServer(sim_processes=0).start("geared-joint", host="127.0.0.1", port=free_port(), warm_up=False)
    try:
        client = LabClient(lab.url)
        client.wait_status(1, timeout=60)
        left = []
        drainer = threading.Thread(target=lambda: left.append(lab.drain(30.0)))
        drainer.start()
        wait_until(lambda: lab.gate.draining, what="draining")
        assert status(lab.port)[0] == 503
        with pytest.raises(InvalidStatus) as e:
            LabClient(lab.url)
        assert e.value.response.status_code == 503
        run = client.run()
        client.set_slider("K_p", 30.0)                                 # the connected student goes on
        client.wait_status(run + 1, timeout=60)
        assert drainer.is_alive()
        client.close()
        drainer.join(timeout=20)
        assert left == [0]
    finally:
        lab.stop()


def test_sigterm_drains_then_exits():
    port = free_port()
    proc = subprocess.Popen([sys.executable, "-m", "app.cli", "serve", "--port", str(port), "--grace", "20"],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and "serving" not in proc.stdout.readline():
            pass
        client = LabClient(f"http://127.0.0.1:{port}")
        client.wait_status(1, timeout=60)
        proc.send_signal(signal.SIGTERM)
        wait_until(lambda: status(port)[0] == 503, what="/healthz 503 while draining")
        assert proc.poll() is None                                     # still serving its student
        client.close()
        out, _ = proc.communicate(timeout=30)
        assert proc.returncode == 0
        assert "waiting up to 20 s for 1 connected" in out and "every student has left" in out, out
    finally:
        if proc.poll() is None:
            proc.kill()
