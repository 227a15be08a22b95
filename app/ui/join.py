"""The join code: a class served beyond loopback admits only the browsers that know it.

The teacher's server prints the code with the URL to give the class (`…/?code=K7Q2XD`). A
browser that brings the code (in the URL, or typed into the page that asks for it) gets a cookie
and is sent on to the lab; one without it gets only that small page: no viser page, no
websocket, so no session, no simulation, no CPU. A websocket handshake without the cookie (or
with a wrong one) is refused with 403 before viser sees it.

The gate is asked by app.ui.gate, which sits in front of viser's HTTP handler and handshake.
"""
from __future__ import annotations

import hmac
import http
import secrets
from http.cookies import SimpleCookie
from urllib.parse import parse_qs, urlsplit

ALPHABET = "ABCDEFGHJKLMNPQRSTUVWXYZ23456789"    # no 0/O, 1/I: read aloud or off a projector
LENGTH = 6
COOKIE = "armlab_join"
LOOPBACK = ("127.0.0.1", "::1", "localhost")


def new_code() -> str:
    return "".join(secrets.choice(ALPHABET) for _ in range(LENGTH))


def code_for(host: str, open_: bool = False, code: str | None = None) -> str | None:
    """The join code a server on `host` needs: none on loopback or with --open, else the given
    one (normalised) or a new one."""
    if open_:
        return None
    if code is not None:
        return normalise(code)
    return None if host in LOOPBACK else new_code()


def normalise(code: str) -> str:
    c = code.strip().upper()
    if not (4 <= len(c) <= 32) or any(ch not in ALPHABET for ch in c):
        raise ValueError(f"a join code is 4 to 32 of the characters {ALPHABET}, got {code!r}")
    return c


class JoinGate:
    """Decides a request on one port: admitted (None: viser serves it) or a response."""

    def __init__(self, code: str) -> None:
        self.code = code
        self.refused = 0                  # websocket handshakes refused (for tests and the log)

    def _matches(self, given: str | None) -> bool:
        return given is not None and hmac.compare_digest(given.strip().upper().encode(), self.code.encode())

    def _cookie(self, request) -> str | None:
        jar = SimpleCookie()
        try:
            jar.load(request.headers.get("Cookie", ""))
        except Exception:                 # a malformed Cookie header: as none
            return None
        return jar[COOKIE].value if COOKIE in jar else None

    def decide(self, connection, request):
        if self._matches(self._cookie(request)):
            return None
        if request.headers.get("Upgrade", "").lower() == "websocket":
            self.refused += 1
            return connection.respond(http.HTTPStatus.FORBIDDEN, "this class needs its join code\n")
        given = parse_qs(urlsplit(request.path).query).get("code", [None])[0]
        if self._matches(given):
            from websockets.datastructures import Headers
            from websockets.http11 import Response

            headers = Headers({"Location": "/", "Content-Length": "0",
                               "Set-Cookie": f"{COOKIE}={self.code}; Path=/; HttpOnly; SameSite=Lax"})
            return Response(http.HTTPStatus.SEE_OTHER, "See Other", headers, b"")
        return _ask(connection, wrong=given is not None)


def _ask(connection, wrong: bool):
    """The page that asks for the code (200, small, no script)."""
    from websockets.datastructures import Headers
    from websockets.http11 import Response

    note = "<p class=wrong>That is not this class's code.</p>" if wrong else ""
    body = f"""<!doctype html><html lang=en><head><meta charset=utf-8>
<meta name=viewport content="width=device-width, initial-scale=1"><title>armlab · join the class</title>
<style>body{{font:18px system-ui,sans-serif;max-width:26em;margin:4em auto;padding:0 1em}}
input{{font:inherit;letter-spacing:.2em;text-transform:uppercase;width:8em}}.wrong{{color:#c92a2a}}</style></head>
<body><h1>armlab</h1><p>This class needs its join code: your teacher shows it with the address.</p>{note}
<form method=get action="/"><label>Join code <input name=code autocomplete=off autofocus
maxlength=32 required></label> <button>Join</button></form></body></html>"""
    data = body.encode()
    headers = Headers({"Content-Type": "text/html; charset=utf-8", "Content-Length": str(len(data)),
                       "Cache-Control": "no-store"})
    return Response(http.HTTPStatus.OK, "OK", headers, data)
