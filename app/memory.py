"""Memory given back: a server that students join and leave all day must not keep what they
left behind.

Python frees a departed session's objects (a test checks that none survives), but glibc's malloc
keeps the freed pages: each thread that allocates gets an arena of its own (up to 8 per core),
and a session's threads (its worker, its replay) spread their allocations over many arenas that
then stay mapped. Measured here (`python bench/class.py soak`, 10 students of geared-joint at a
time: connect, move K_p, leave; the server's main process above idle after 100 / 300 cycles):
glibc's defaults +492 / +539 MB; two arenas per core and a trim after the students left +168 /
+216 (after 200); one arena per core +137 / +201, but its students' moves looked slower (p50
540 against 290 ms, on a noisy 2-core machine). So the server allows two arenas per core,
set before it starts its threads, and trims (malloc_trim: free pages back to the system) a
moment after students leave. Elsewhere than glibc both are no-ops.
"""
from __future__ import annotations

import ctypes
import ctypes.util
import os
import threading

M_ARENA_MAX = -8
# two per core (glibc's default is eight): 0 leaves glibc's own, for measuring
ARENAS = int(os.environ.get("ARMLAB_MALLOC_ARENAS", str(2 * (os.cpu_count() or 1))))
TRIM_AFTER_S = 1.0


def _libc():
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        return libc if hasattr(libc, "mallopt") and hasattr(libc, "malloc_trim") else None
    except OSError:
        return None


_LIBC = _libc()


def limit_arenas(n: int = ARENAS) -> bool:
    """At most n malloc arenas from now on (call before the threads start); whether it took."""
    return bool(n > 0 and _LIBC is not None and _LIBC.mallopt(M_ARENA_MAX, n) == 1)


def trim() -> None:
    if _LIBC is not None:
        _LIBC.malloc_trim(0)


class Trimmer:
    """trim() once, TRIM_AFTER_S after the last of a burst of departures (a class leaving at the
    bell trims once, off the server's threads)."""

    def __init__(self, delay: float = TRIM_AFTER_S) -> None:
        self.delay = delay
        self._lock = threading.Lock()
        self._timer: threading.Timer | None = None
        self.trims = 0

    def soon(self) -> None:
        with self._lock:
            if self._timer is not None:
                self._timer.cancel()
            self._timer = threading.Timer(self.delay, self._trim)
            self._timer.daemon = True
            self._timer.start()

    def _trim(self) -> None:
        trim()
        with self._lock:
            self.trims += 1
            self._timer = None

    def cancel(self) -> None:
        with self._lock:
            if self._timer is not None:
                self._timer.cancel()
                self._timer = None
