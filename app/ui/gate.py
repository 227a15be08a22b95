"""In front of viser, on the port it serves: the health endpoint, draining, the join code.

viser has no hook for its HTTP requests or its websocket handshake, so the gate sits one level
down: every `websockets.asyncio.server.serve` call (the one viser makes when it starts) gets its
`process_request` wrapped, and the PortGate registered for the port being served decides first.
A port with no PortGate is served exactly as viser serves it.

    GET /healthz   200 "ok: N students connected" while the server takes students, 503
                   "draining" after SIGTERM (no join code needed: a proxy's or Kubernetes'
                   probe asks it; the count tells an operator where the class went)
    draining       a new websocket is refused (503): the connected students finish their work
    join code      app.ui.join.JoinGate: the page that asks for it, the cookie, 403 without it
"""
from __future__ import annotations

import http
import threading

from app.ui.join import JoinGate

HEALTH = "/healthz"


class PortGate:
    def __init__(self, join: JoinGate | None = None, students=lambda: 0) -> None:
        self.join = join
        self.draining = False
        self.students = students          # () → how many sessions are connected

    def decide(self, connection, request):
        """None: viser serves the request; else the response that takes its place."""
        path = request.path.partition("?")[0]
        if path == HEALTH:
            if self.draining:
                return connection.respond(http.HTTPStatus.SERVICE_UNAVAILABLE, "draining\n")
            return connection.respond(http.HTTPStatus.OK, f"ok: {self.students()} students connected\n")
        if self.draining and request.headers.get("Upgrade", "").lower() == "websocket":
            return connection.respond(http.HTTPStatus.SERVICE_UNAVAILABLE, "this server is stopping\n")
        return None if self.join is None else self.join.decide(connection, request)


_PENDING: dict[int, PortGate] = {}
_lock = threading.Lock()


def guard(port: int, gate: PortGate) -> None:
    """Put `gate` in front of the server about to start on `port` (until release: viser's
    serve() call takes it when the server starts)."""
    _install()
    with _lock:
        _PENDING[port] = gate


def release(port: int) -> None:
    with _lock:
        _PENDING.pop(port, None)


def _pending(port) -> PortGate | None:
    with _lock:
        return _PENDING.get(port)


def _install() -> None:
    import websockets.asyncio.server as wss

    if getattr(wss.serve, "_armlab_gate", False):
        return
    original = wss.serve

    def serve(handler, host=None, port=None, *args, process_request=None, **kwargs):
        gate = _pending(port) if port is not None else None
        if gate is not None:
            inner = process_request

            def process_request(connection, request):           # noqa: F811 (the gated one)
                decided = gate.decide(connection, request)
                if decided is not None:
                    return decided
                return inner(connection, request) if inner is not None else None
        return original(handler, host, port, *args, process_request=process_request, **kwargs)

    serve._armlab_gate = True
    wss.serve = serve
