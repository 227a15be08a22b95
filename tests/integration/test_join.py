"""The join code (app.ui.join) on a real server: without it a browser gets only the page that asks
for it — no viser page, no websocket, no session; with it (in the URL, then as the cookie) it gets
the lab; a websocket with no code or a wrong one is refused. Which hosts ask one."""
from __future__ import annotations

import http.client
import subprocess
import sys
import time

import pytest
from websockets.exceptions import InvalidStatus

from app import ROOT
from app.headless.wsclient import LabClient
from app.ui import join
from app.ui.server import LabServer

from .conftest import free_port, wait_until

CODE = "K7Q2XD"


@pytest.fixture(scope="module")
def gated():
    running = LabServer(sim_processes=0).start("geared-joint", host="127.0.0.1", port=free_port(), warm_up=False,
                                               join_code=CODE)
    yield running
    running.stop()


def get(lab, path: str, cookie: str | None = None) -> http.client.HTTPResponse:
    conn = http.client.HTTPConnection("127.0.0.1", lab.port, timeout=10)
    conn.request("GET", path, headers={} if cookie is None else {"Cookie": cookie})
    r = conn.getresponse()
    r.body = r.read()
    conn.close()
    return r


def test_without_the_code_only_the_page_that_asks_for_it(gated):
    for path in ("/", "/index.html", "/assets/index.js"):
        r = get(gated, path)
        assert r.status == 200 and b"join code" in r.body and b"<script" not in r.body, path
    assert b"not this class" in get(gated, "/?code=WRONG1").body
    assert not gated.sessions


def test_the_code_in_the_url_gives_the_cookie_then_the_lab(gated):
    r = get(gated, f"/?code={CODE.lower()}")          # typed in lower case: the same code
    assert r.status == 303 and r.getheader("Location") == "/"
    cookie = r.getheader("Set-Cookie")
    assert cookie.startswith(f"{join.COOKIE}={CODE}") and "HttpOnly" in cookie
    page = get(gated, "/", cookie=f"{join.COOKIE}={CODE}")
    assert page.status == 200 and b"join code" not in page.body and b"<html" in page.body.lower()


def test_a_websocket_without_the_code_is_refused_and_costs_no_session(gated):
    before = gated.gate.join.refused
    for code in (None, "WRONG1"):
        with pytest.raises(InvalidStatus) as e:
            LabClient(gated.url, join_code=code)
        assert e.value.response.status_code == 403
    assert gated.gate.join.refused == before + 2
    time.sleep(0.3)
    assert not gated.sessions


def test_a_websocket_with_the_code_gets_its_session(gated):
    client = LabClient(gated.url, join_code=CODE)
    try:
        wait_until(lambda: gated.sessions, what="a session")
        client.wait_status(1, timeout=60)
    finally:
        client.close()
    wait_until(lambda: not gated.sessions, what="the session gone with its student")


def test_which_hosts_ask_a_code():
    assert join.code_for("127.0.0.1") is None and join.code_for("::1") is None
    code = join.code_for("0.0.0.0")
    assert len(code) == join.LENGTH and set(code) <= set(join.ALPHABET)
    assert len({join.code_for("0.0.0.0") for _ in range(20)}) > 1                  # a new one each time
    assert join.code_for("0.0.0.0", open_=True) is None
    assert join.code_for("0.0.0.0", code="abcd") == "ABCD"
    assert join.code_for("127.0.0.1", code="abcd") == "ABCD"           # asked for on loopback: kept
    with pytest.raises(ValueError, match="join code"):
        join.code_for("0.0.0.0", code="no!")


def test_serve_beyond_loopback_prints_the_code_and_gates_the_page():
    port = free_port()
    proc = subprocess.Popen([sys.executable, "-m", "app.cli", "serve", "--host", "0.0.0.0", "--port", str(port),
                             "--join-code", "CLASS7"], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)
    try:
        lines = []
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            line = proc.stdout.readline()
            lines.append(line)
            if "join code" in line:
                break
        assert "join code CLASS7" in lines[-1] and f":{port}/?code=CLASS7" in lines[-1], lines
        conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
        conn.request("GET", "/")
        body = conn.getresponse().read()
        assert b"join code" in body and b"<script" not in body
    finally:
        proc.terminate()
        proc.wait(timeout=30)
