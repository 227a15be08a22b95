"""One LabServer on a free port for the module; LabClient = a headless browser over viser's
websocket protocol (app/ui/wsclient.py)."""
from __future__ import annotations

import socket
import time

import pytest

from app.ui.server import LabServer
from app.headless.wsclient import LabClient


def pytest_configure(config):
    # as in app/ui/session.py: the last frames of a student who just left go nowhere
    config.addinivalue_line("filterwarnings", r"ignore:Queued a \w+ on a closed connection:UserWarning")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def lab():
    running = LabServer().start("geared-joint", host="127.0.0.1", port=free_port())   # the tests use its K_p, K_d
    yield running
    running.stop()


def wait_until(predicate, timeout: float = 20.0, what: str = ""):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        out = predicate()
        if out:
            return out
        time.sleep(0.02)
    raise TimeoutError(f"waited {timeout:g} s for {what or predicate}")


@pytest.fixture
def connect(lab):
    """connect(storage=None) → (LabClient, its Session), waiting for the first computation."""
    clients = []

    def _connect(storage: dict | None = None, run: int = 1):
        before = set(lab.sessions)
        client = LabClient(lab.url, storage=storage)
        clients.append(client)
        (cid,) = wait_until(lambda: list(set(lab.sessions) - before), what="a new session")
        client.wait_status(run)
        return client, lab.sessions[cid]

    yield _connect
    for c in clients:
        c.close()
