"""A banner at the top of the lesson's controls, shown while the replayed time is inside one of a
run's intervals (e.g. its singularity warnings, which enter and leave with hysteresis already).
changes(t) is what showing time t sends — nothing while the interval stays the same, so the
banner cannot flicker; the replay sends it in the same frame as the arm's pose."""
from __future__ import annotations

import math

Span = tuple[float, float | None, str]      # (t, t_end or None: to the end of the run, the text)


class Banner:
    def __init__(self, gui, order: float = -1.0):
        self.md = gui.add_markdown("", order=order, visible=False)
        self._text, self._visible = "", False       # as sent (changes() takes them as sent)

    @staticmethod
    def text_at(spans: list[Span], t: float) -> str | None:
        for t0, t1, text in spans:
            if t0 <= t < (math.inf if t1 is None else t1):
                return text
        return None

    def changes(self, spans: list[Span], t: float) -> list[tuple[object, str, object]]:
        text = self.text_at(spans, t)
        out: list[tuple[object, str, object]] = []
        if text is not None and self._text != text:
            self._text = text
            out.append((self.md, "content", text))
        if self._visible != (text is not None):
            self._visible = text is not None
            out.append((self.md, "visible", self._visible))
        return out

    @property
    def shown(self) -> str | None:
        """The text on the page (None: hidden)."""
        return self._text if self._visible else None

    def remove(self) -> None:
        try:
            self.md.remove()
        except Exception:  # the client may already be gone
            pass
