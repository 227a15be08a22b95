"""The sliders and dropdowns of one lesson's page, for one browser: when a value is taken (a drag
at once, a number typed into its box after a pause — the rules of app/ui/entry.py), a clamped
value written back and said once, a view's tuning action moving several at once. Every value
taken goes into the session's `values` and is posted (one computation; the newest wins).

One LessonControls lives as long as its lesson is on the page; `close()` (the lesson left)
cancels its timers and makes every late callback a no-op."""
from __future__ import annotations

import asyncio
import threading
from typing import Any, Callable

from app.lessons import Lesson, Slider
from app.ui.entry import Entry, Taken, box_decimals


class LessonControls:
    def __init__(self, client, lesson: Lesson, values: dict, post: Callable[[], None],
                 guarded: Callable[[Callable], Callable]):
        """values: the session's values of this lesson (SI; changed in place); post(): send them
        to be computed; guarded: the session's callback guard."""
        self.client, self.lesson, self.values = client, lesson, values
        self._post, self._guarded = post, guarded
        self.handles: dict[str, Any] = {}             # parameter name → its slider or dropdown
        self.entries: dict[str, Entry] = {}           # the typed-entry state of each slider
        self._lock = threading.Lock()                 # the event loop and set_values' callers
        self._timers: dict[str, asyncio.TimerHandle] = {}
        self.closed = False

    def add_slider(self, spec: Slider) -> None:
        lo, hi, step, v0 = (round(v / spec.scale, 12) for v in (spec.min, spec.max, spec.step,
                                                                 self.values.get(spec.name, spec.initial)))
        # no hint: its tooltip covered the row above, and the label (symbol, unit) and the marks
        # under the slider (its range, in the units shown) already say what it would
        handle = self.client.gui.add_slider(spec.label, min=lo, max=hi, step=step, initial_value=v0)
        decimals = box_decimals(lo, hi, step, v0)
        handle.precision = decimals                   # a point can be typed beside an integer step
        self.handles[spec.name] = handle
        self.entries[spec.name] = Entry(lo, hi, step, v0, decimals)

        @handle.on_update
        @self._guarded
        async def _(event) -> None:
            self.on_slider(spec, handle, from_browser=event.client is not None)

    def add_choice(self, choice) -> None:
        """A dropdown for a text-valued experiment field: it shows the options' labels."""
        handle = self.client.gui.add_dropdown(choice.label, options=choice.labels,
                                              initial_value=choice.label_of(self.values.get(choice.name, choice.initial)))
        self.handles[choice.name] = handle

        @handle.on_update
        @self._guarded
        async def _(event) -> None:
            option = choice.option_of(handle.value)      # the dropdown shows labels, the model takes options
            if self.closed or option is None:
                return
            if self.values.get(choice.name) != option:
                self.values[choice.name] = option
                self._post()

    def set_values(self, values: dict[str, float]) -> None:
        """Move several sliders at once (a view's tuning action; SI values, clamped to the
        sliders' ranges, to the digits their boxes hold) and post one computation."""
        if self.closed:
            return
        for name, value in values.items():
            spec = self.lesson.slider(name)
            # to the digits the box holds (a design's K_d = 0.00791666… shows and runs as 0.00792)
            shown = round(spec.clamp(value) / spec.scale, self.entries[name].decimals)
            value = spec.clamp(shown * spec.scale)
            self.values[name] = value
            shown = round(value / spec.scale, 12)
            with self._lock:                          # ends any typing in its box
                self.entries[name].moved(shown)
            self.handles[name].value = shown
        self._post()

    def on_slider(self, spec: Slider, handle, from_browser: bool = True) -> None:
        """A slider's value changed: a key in its box or a drag (from the browser), or the server
        set it. The typed-entry rules (app/ui/entry.py) say whether it is taken now or later."""
        if self.closed:
            return
        entry = self.entries[spec.name]
        with self._lock:
            taken = entry.receive(handle.value) if from_browser else entry.moved(handle.value)
        self._take(spec, handle, taken)
        self._schedule(spec, handle, entry)

    def _schedule(self, spec: Slider, handle, entry: Entry) -> None:
        """Poll the entry when its held value is due (on the event loop, where its values come)."""
        if (old := self._timers.pop(spec.name, None)) is not None:
            old.cancel()
        if entry.deadline is None or self.closed:
            return

        @self._guarded
        def due() -> None:
            if self.closed:                           # the lesson was left meanwhile
                return
            with self._lock:
                taken = entry.poll()
            self._take(spec, handle, taken)
            self._schedule(spec, handle, entry)       # a timer that fired early waits again

        delay = max(0.0, entry.deadline - entry.clock()) + 0.005
        self._timers[spec.name] = asyncio.get_running_loop().call_later(delay, due)

    def _take(self, spec: Slider, handle, taken: Taken | None) -> None:
        """Use a taken value: a clamped one is written back into the box and said, once."""
        if taken is None or self.closed:
            return
        if taken.clamped:
            handle.value = taken.value
            self.client.add_notification(
                title="Value clamped", color="yellow", auto_close_seconds=6.0,
                body=f"{spec.symbol} = {taken.typed:g} is outside {spec.min / spec.scale:g} … "
                     f"{spec.max / spec.scale:g} {spec.unit}: set to {taken.value:g}.")
        value = spec.clamp(taken.value * spec.scale)
        if self.values.get(spec.name) == value:
            return
        self.values[spec.name] = value
        self._post()

    def close(self) -> None:
        """The lesson left the page: a timer still due, or a late callback, finds it closed and
        does nothing (timers belong to the event loop: they are not cancelled from here)."""
        self.closed = True
