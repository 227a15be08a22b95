"""The latest-value-wins mailbox between a session's GUI callbacks and its worker thread."""
from __future__ import annotations

import threading
from typing import Any


class Inbox:
    """Latest-value-wins mailbox between the GUI callbacks and the worker: a lock, the newest
    pending job of each kind, and an Event. A lesson change drops pending slider values."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._event = threading.Event()
        self._lesson: str | None = None
        self._values: tuple[str, dict[str, float]] | None = None
        self._closed = False
        self.dropped = 0                    # slider values replaced before the worker took them

    def post_values(self, lesson_id: str, values: dict[str, float]) -> None:
        with self._lock:
            if self._values is not None:
                self.dropped += 1
            self._values = (lesson_id, dict(values))
            self._event.set()

    def post_lesson(self, lesson_id: str) -> None:
        with self._lock:
            self._lesson, self._values = lesson_id, None
            self._event.set()

    def pending(self) -> bool:
        """True if newer work waits (the running computation is stale)."""
        return self._event.is_set()

    def take(self) -> tuple[str, Any] | None:
        """Block until there is a job: ("lesson", id) first, else ("values", (id, values));
        None once closed."""
        while True:
            self._event.wait()
            with self._lock:
                if self._closed:
                    return None
                if self._lesson is not None:
                    job, self._lesson = ("lesson", self._lesson), None
                elif self._values is not None:
                    job, self._values = ("values", self._values), None
                else:
                    job = None
                if self._lesson is None and self._values is None:
                    self._event.clear()
            if job is not None:
                return job

    def close(self) -> None:
        with self._lock:
            self._closed = True
            self._event.set()
